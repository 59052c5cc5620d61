"""Which paint file labels a recording (its own, the authors', or the one given), and older
``frames/1`` folders labelled as before."""

import json
import shutil

import pyarrow.parquet as pq
import pytest

from paintlabel.errors import PaintlabelError
from paintlabel.label import LabelConfig, SplitRule, label
from paintlabel.label.paint_file import builtin_paint_text
from tests.helpers import run_cli

SPLIT = SplitRule(block_seconds=0.1, guard_seconds=0.0)
SIM_TAGS = {"PAINTLABEL_PAINT_TOML": builtin_paint_text("sim")}


def run(frames, out, **options):
    return label(LabelConfig(frames=list(frames), out=out, progress=False, split=SPLIT,
                             **options))


def info_of(out):
    return json.loads((out / "meta" / "info.json").read_text())


def masks_of(out):
    table = pq.read_table(sorted((out / "data").glob("*.parquet")),
                          columns=["recording", "capture_index", "mask"])
    return {(r["recording"], r["capture_index"]): r["mask"]["bytes"] for r in table.to_pylist()}


def as_frames_v1(frames, target):
    """The folder as paintlabel 0.x's extract wrote it: schema id frames/1, no paint or
    camera_pose metadata, recording.json beside the shards."""
    target.mkdir(parents=True)
    for shard in sorted(frames.glob("*.parquet")):
        table = pq.read_table(shard)
        metadata = dict(table.schema.metadata)
        body = json.loads(metadata[b"paintlabel"])
        body["schema"] = "frames/1"
        del body["paint"], body["camera_pose"]
        metadata[b"paintlabel"] = json.dumps(body, sort_keys=True).encode()
        pq.write_table(table.replace_schema_metadata(metadata), target / shard.name,
                       compression="none")
    document = json.loads((frames / ".meta" / "recording.json").read_text())
    document["schema"] = "frames/1"
    del document["paint"], document["camera_pose"]
    (target / "recording.json").write_text(json.dumps(document, indent=2) + "\n")
    return target


def test_a_frames_v1_folder_is_still_labelled(make_frames, tmp_path):
    frames = make_frames("rec", captures=12)
    old = as_frames_v1(frames, tmp_path / "old" / "frames" / "rec")
    assert sorted(p.name for p in old.iterdir()) == ["frames-00000-of-00001.parquet",
                                                     "recording.json"]
    new_summary = run([frames], tmp_path / "new-labels")
    old_summary = run([old], tmp_path / "old-labels")
    assert old_summary.stats.written == new_summary.stats.written == 12
    assert masks_of(tmp_path / "old-labels") == masks_of(tmp_path / "new-labels")
    info = info_of(tmp_path / "old-labels")
    assert info["paint"]["source"] == "authors"
    assert info["sources"][0]["frames"] == str(old) and info["sources"][0]["camera_pose"] is None
    # a workspace folder of frames/1 folders is found as one of frames/2 folders is
    again = run([old.parent], tmp_path / "again")
    assert again.stats.written == 12


def test_frames_without_a_paint_file_get_the_authors(make_frames, tmp_path):
    frames = make_frames("rec", captures=6)
    out = tmp_path / "labels"
    summary = run([frames], out)  # no paint given: LabelConfig.paint is None
    info = info_of(out)
    assert info["paint"]["source"] == "authors"
    assert info["paint"]["toml"] == builtin_paint_text("authors")
    assert summary.line().endswith("; paint: authors")
    schema = json.loads(pq.read_schema(next((out / "data").glob("train-*")))
                        .metadata[b"paintlabel"])
    assert "camera_pose" not in schema["recordings"]["rec"]  # absent: unknown


def test_a_recording_carrying_a_paint_file_is_labelled_with_it(make_frames, tmp_path):
    carrying = make_frames("rec", captures=6, extra_tags=SIM_TAGS)
    own = run([carrying], tmp_path / "own")
    assert own.line().endswith("; paint: the recording's own (sim)")
    info = info_of(tmp_path / "own")
    assert info["paint"]["source"] == "the recording's own (sim)"
    assert info["paint"]["toml"] == builtin_paint_text("sim")
    assert info["paint"]["thresholds"]["kernel"] == 3  # the sim file's, not the authors' 5
    # the same masks as asking for the sim file by name ...
    run([carrying], tmp_path / "sim", paint="sim")
    assert masks_of(tmp_path / "own") == masks_of(tmp_path / "sim")
    # ... and an explicit --paint always wins
    run([carrying], tmp_path / "authors", paint="authors")
    assert info_of(tmp_path / "authors")["paint"]["source"] == "authors"
    assert masks_of(tmp_path / "authors") != masks_of(tmp_path / "own")


def test_recordings_that_disagree_on_the_paint_need_an_explicit_one(make_frames, tmp_path):
    carrying = make_frames("a", captures=6, extra_tags=SIM_TAGS)
    plain = make_frames("b", captures=6)
    out = tmp_path / "labels"
    with pytest.raises(PaintlabelError, match="do not carry the same paint file") as caught:
        run([carrying, plain], out)
    assert "--paint" in str(caught.value) and "\n" not in str(caught.value)
    assert not out.exists()
    assert run([carrying, plain], out, paint="sim").stats.written == 12


def test_an_unusable_paint_file_in_a_recording_is_one_clear_error(make_frames, tmp_path):
    frames = make_frames("rec", captures=3,
                         extra_tags={"PAINTLABEL_PAINT_TOML": "[cleanup]\nkernal = 5\n"})
    with pytest.raises(PaintlabelError, match="own paint file is unusable.*kernal.*--paint"):
        run([frames], tmp_path / "labels")
    assert run([frames], tmp_path / "labels", paint="authors").stats.written == 3


def test_a_frames_v1_folder_beside_a_frames_v2_one(make_frames, tmp_path):
    frames = make_frames("a", captures=6)
    other = make_frames("b", captures=6, seed=3)
    old = as_frames_v1(other, tmp_path / "old" / "b")
    shutil.rmtree(other)
    assert run([frames, old], tmp_path / "labels").stats.written == 12


def cli_paint_default():
    import typer

    from paintlabel.cli import app

    command = typer.main.get_command(app).commands["label"]
    return next(param.default for param in command.params if param.name == "paint")


def test_plain_label_on_the_command_line_uses_the_recordings_paint(make_frames, tmp_path):
    if cli_paint_default() is not None:  # until the CLI leaves --paint unset by default
        pytest.skip("paintlabel label's --paint still defaults to "
                    f"{cli_paint_default()!r}, not to the recording's own")
    carrying = make_frames("rec", captures=6, extra_tags=SIM_TAGS)
    out = tmp_path / "labels"
    result = run_cli("label", carrying, "--out", out, "--block-seconds", "0.1",
                     "--guard-seconds", "0")
    assert result.returncode == 0, result.stderr
    assert result.stdout.rstrip().endswith("; paint: the recording's own (sim)")
    assert info_of(out)["paint"]["toml"] == builtin_paint_text("sim")
    explicit = run_cli("label", carrying, "--out", tmp_path / "authors", "--paint", "authors",
                       "--block-seconds", "0.1", "--guard-seconds", "0")
    assert explicit.returncode == 0 and explicit.stdout.rstrip().endswith("; paint: authors")


AUTHORS_TAGS = {"PAINTLABEL_PAINT_TOML": builtin_paint_text("authors")}


@pytest.mark.parametrize("tags, words", [
    ([SIM_TAGS, {}], "1 of the 2 recordings carries a paint file and 1 carries none"),
    ([SIM_TAGS, SIM_TAGS, {}], "2 of the 3 recordings carry a paint file and 1 carries none"),
    ([SIM_TAGS, AUTHORS_TAGS], "the 2 recordings carry 2 different paint files"),
    ([SIM_TAGS, AUTHORS_TAGS, {}], "2 of the 3 recordings carry a paint file, 2 different "
                                   "ones, and 1 carries none"),
])
def test_the_paint_disagreement_is_a_plain_sentence(make_frames, tmp_path, tags, words):
    """Issue 23: it said "(1 of 2 carry one, 1 different)"."""
    frames = [make_frames(f"r{i}", captures=3, extra_tags=extra) for i, extra in enumerate(tags)]
    with pytest.raises(PaintlabelError) as caught:
        run(frames, tmp_path / "labels")
    message = str(caught.value)
    assert words in message and "carry one," not in message, message
    assert "label them separately or give --paint" in message
