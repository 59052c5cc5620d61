"""``paintlabel label`` end to end on real frames folders: the dataset, its splits, its card."""

import hashlib
import json
import re
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

import paintlabel.label
from paintlabel.io.png import decode_png
from paintlabel.label import LabelConfig, SplitRule, label
from schemas import LABELS_V1
from tests.helpers import RecordingBar, run_cli

BLOCK = 0.1  # seconds: three captures at 30 fps, so a 2 s recording has 20 blocks


def run(frames, out, **options):
    options.setdefault("split", SplitRule(block_seconds=BLOCK, guard_seconds=0.0))
    return label(LabelConfig(frames=list(frames), out=out, progress=False, **options))


def shard_bytes(out):
    return {p.name: p.read_bytes() for p in sorted((out / "data").glob("*.parquet"))}


def test_hugging_face_loads_three_splits_in_four_one_one(make_frames, tmp_path):
    datasets = pytest.importorskip("datasets")
    a, b = make_frames("a", captures=60, seed=1), make_frames("b", captures=60, seed=2)
    out = tmp_path / "labels"
    summary = run([a, b], out)
    assert summary.stats.written == 120 and not summary.warnings
    loaded = datasets.load_dataset("parquet", data_dir=str(out))
    counts = {split: loaded[split].num_rows for split in ("train", "validation", "test")}
    assert sum(counts.values()) == 120
    blocks_per_recording = 60 / (BLOCK * 30)
    for split, share in (("train", 4 / 6), ("validation", 1 / 6), ("test", 1 / 6)):
        # exact up to one block (3 captures) per recording
        assert abs(counts[split] - 120 * share) <= 2 * 3, counts
    assert blocks_per_recording == 20
    frames = {(r["recording"], r["capture_index"]): r for r in pq.read_table(
        [*a.glob("*.parquet"), *b.glob("*.parquet")]).to_pylist()}
    for split in ("train", "validation", "test"):
        for row in loaded[split].select(range(3)):
            assert row["depth"].mode == "I;16" and row["depth"].size == (320, 288)
            assert row["color"].mode == "RGB" and row["color"].size == (320, 288)
            assert row["mask"].mode == "RGB" and row["mask"].size == (320, 288)
            assert set(np.unique(np.asarray(row["mask"]))) <= {0, 255}
            source = frames[(row["recording"], row["capture_index"])]
            assert row["timestamp_us"] == source["depth_timestamp_us"]
            depth = np.asarray(row["depth"]).astype(np.uint16)
            assert np.array_equal(depth, decode_png(source["depth"]["bytes"]))
    # the card's YAML configs give the same splits
    assert datasets.load_dataset(str(out))["validation"].num_rows == counts["validation"]


def test_masks_find_the_paint_and_the_metadata_says_how(make_frames, tmp_path):
    frames = make_frames("rec", captures=30)
    out = tmp_path / "labels"
    summary = run([frames], out, paint="sim")
    rows = [r for p in sorted((out / "data").glob("*.parquet"))
            for r in pq.read_table(p).to_pylist()]
    masks = np.stack([decode_png(r["mask"]["bytes"]) for r in rows]) > 0
    assert masks.shape == (30, 288, 320, 3) and all(masks[..., c].any() for c in range(3))
    schema = pq.read_schema(next((out / "data").glob("train-*.parquet")))
    metadata = LABELS_V1.validate(schema)
    assert metadata["recordings"]["rec"]["calibration"] and metadata["paint"] == "sim"
    info = json.loads((out / "meta" / "info.json").read_text())
    assert info["schema"] == "labels/1" and info["paint"]["source"] == "sim"
    assert "min_component_px = 20" in info["paint"]["toml"]
    assert sum(info["splits"][s]["rows"] for s in info["splits"]) == 30
    assert 0 < info["positive_fraction"]["outer_edge"] < 0.2
    [source] = info["sources"]
    for shard in source["shards"]:
        expected = hashlib.sha256((frames / shard["name"]).read_bytes()).hexdigest()
        assert shard["sha256"] == expected
    assert source["calibration"] == metadata["recordings"]["rec"]["calibration"]
    card = (out / "README.md").read_text()
    assert card.startswith("---\nconfigs:") and "path: data/train-*" in card
    assert summary.line().startswith("labelled 30 captures")


def test_same_seed_same_bytes_for_any_worker_count(make_frames, tmp_path):
    frames = make_frames("rec", captures=40)
    one = tmp_path / "one"
    run([frames], one, split=SplitRule(BLOCK, 0.04, seed=5))
    again = tmp_path / "again"
    run([frames], again, split=SplitRule(BLOCK, 0.04, seed=5))
    two = tmp_path / "two"
    run([frames], two, split=SplitRule(BLOCK, 0.04, seed=5), workers=2)
    assert shard_bytes(one) == shard_bytes(again) == shard_bytes(two)
    other = tmp_path / "other"
    run([frames], other, split=SplitRule(BLOCK, 0.04, seed=6))
    assert shard_bytes(other) != shard_bytes(one)


@pytest.mark.slow  # a local Ray's start and its tasks: 40-80 s on 2 cores (CI runs it)
def test_ray_data_pipeline_writes_the_same_dataset(make_frames, tmp_path, capfd, monkeypatch):
    """Same bytes as the local engine; the work streams in tasks of a few captures, so the
    bar counts captures as they arrive (issue 23: one block for the whole input, so the bar
    sat at "1/50 [00:09<07:56]" and jumped to the end), its clock starting at the first
    result, not at Ray's start; and none of Ray's INFO or WARNING lines reach the user."""
    ray = pytest.importorskip("ray")
    from paintlabel.label import ray_engine
    from paintlabel.label.sources import open_sources

    frames = make_frames("rec", captures=24)
    local = tmp_path / "local"
    run([frames], local)
    ray_out = tmp_path / "ray"
    monkeypatch.setattr(paintlabel.label.stage, "tqdm", RecordingBar)
    RecordingBar.bars = []
    capfd.readouterr()
    summary = run([frames], ray_out, engine="ray", workers=2)
    err = capfd.readouterr().err
    assert summary.stats.written == 24
    assert shard_bytes(ray_out) == shard_bytes(local)
    ray_lines = [line for line in err.splitlines()
                 if re.search(r"\b(INFO|WARNING)\b", line) or "ray" in line.lower()]
    assert not ray_lines, ray_lines
    [bar] = RecordingBar.bars
    assert bar.total == 24 and bar.n == 24
    updates = [i for i, (kind, _) in enumerate(bar.events) if kind == "update"]
    assert len(updates) == 24 and all(bar.events[i][1] == 1 for i in updates)
    assert ("reset", 24) in bar.events[:updates[0]]  # the clock starts at the first result
    # the input is cut into tasks of ROWS_PER_TASK captures, so results stream
    assert ray_engine.ROWS_PER_TASK < 24
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             configure_logging=False)
    try:
        dataset = ray_engine.labelled_dataset(ray, open_sources([frames]), SplitRule(BLOCK, 0))
        assert dataset.materialize().num_blocks() == -(-24 // ray_engine.ROWS_PER_TASK)
    finally:
        ray.shutdown()


def test_guard_gaps_and_skips_are_counted(make_frames, tmp_path):
    frames = make_frames("rec", captures=30, drop_color=(4, 5), drop_depth=(9,))
    summary = run([frames], tmp_path / "labels", split=SplitRule(BLOCK, 0.04))
    skipped = summary.stats.skipped
    assert skipped["no color"] == 2 and skipped["no depth"] == 1
    assert skipped.get("split guard", 0) > 0
    assert summary.stats.written + sum(skipped.values()) == 30


def test_cli_default_output_is_the_workspace_labels_folder(make_frames, tmp_path):
    frames = make_frames("rec", captures=12)
    result = run_cli("label", frames.parent, "--block-seconds", "0.1", "--guard-seconds", "0")
    assert result.returncode == 0, result.stderr
    assert (frames.parent.parent / "labels" / "meta" / "info.json").is_file()
    assert "labelled 12 captures" in result.stdout


def test_rerun_recording_holds_labels_over_color_and_depth(make_frames, tmp_path):
    from paintlabel.label.rerun_labels import label_layout
    from paintlabel.overlay import PALETTE
    from tests.rerun_helpers import Recording, assert_views_have_data, packed_rgb

    frames = make_frames("rec", captures=6)
    rrd = tmp_path / "label.rrd"
    labels = tmp_path / "labels"
    run([frames], labels, rrd=rrd, split=SplitRule(block_seconds=0.25, guard_seconds=0.2))
    recording = Recording(rrd)
    # one palette: background transparent (no tint), the classes in the overlay's colors
    colors = recording.annotation_colors()
    assert colors[0][3] == 0
    assert {i: c[:3] for i, c in colors.items() if i} == PALETTE
    # the three images share the depth camera's pixels: same size, one pinhole
    assert recording.image_size("rec/camera/depth", "DepthImage") == (320, 288)
    assert recording.image_size("rec/camera/labels", "SegmentationImage") == (320, 288)
    (resolution,) = recording.values("rec/camera", "Pinhole:resolution")
    assert resolution == [[320.0, 288.0]]
    # each plotted class in its own color, and the counts are the dataset's
    (style,) = recording.values("counts/rec/outer_edge", "SeriesLines:colors")
    assert packed_rgb(style[0]) == PALETTE[2]
    rows = _labelled_rows(labels)
    first = rows[0]
    assert recording.at("counts/rec/corner", "Scalars:scalars", "capture",
                        first["capture_index"]) == [float(first["corner_px"])]
    # every capture says its split, or why it is in none (the guard gaps)
    texts = recording.values("rec/split", "TextDocument:text")
    assert len(texts) == 6
    guards = sum("guard gap" in text[0] for text in texts)
    assert guards == 6 - len(rows) > 0
    for row in rows:
        text = recording.at("rec/split", "TextDocument:text", "capture", row["capture_index"])
        assert f"**{row['split']}** split" in text[0]
    # the labelled 3-D points carry class ids, coloured through the same context
    ids = recording.values("rec/cloud", "Points3D:class_ids")
    assert ids and set(np.concatenate(ids).tolist()) <= {1, 2, 3, 4}
    assert_views_have_data(label_layout(["rec"]), recording)


def _labelled_rows(labels) -> list[dict]:
    """(capture_index, split, corner pixel count) of every row of a labels dataset."""
    out = []
    for shard in sorted((labels / "data").glob("*.parquet")):
        split = shard.name.split("-")[0]
        for row in pq.read_table(shard).to_pylist():
            mask = decode_png(row["mask"]["bytes"])
            out.append({"capture_index": row["capture_index"], "split": split,
                        "corner_px": int((mask[:, :, 0] > 0).sum())})
    return sorted(out, key=lambda row: row["capture_index"])


def test_preview_writes_overlays_and_counts(make_frames, tmp_path):
    frames = make_frames("rec", captures=20)
    out = tmp_path / "preview"
    result = run_cli("label", frames, "--preview", "4", "--paint", "sim", "--out", out)
    assert result.returncode == 0, result.stderr
    overlays = sorted(out.glob("rec-*.png"))
    assert len(overlays) == 4
    image = decode_png(overlays[0].read_bytes())
    assert image.shape == (288, 2 * 320 + 8, 3)
    lines = (out / "counts.csv").read_text().splitlines()
    assert lines[0].startswith("recording,capture_index,labelled_px,corner") and len(lines) == 5
    assert "rec\t" in result.stdout and not (out / "data").exists()
    # the tuning loop: run again with other thresholds, the preview is replaced in place
    again = run_cli("label", frames, "--preview", "2", "--paint", "authors", "--out", out)
    assert again.returncode == 0, again.stderr
    assert len(sorted(out.glob("rec-*.png"))) == 2
    authors = Path(paintlabel.label.__file__).with_name("paint_authors.toml").read_text()
    assert (out / "paint.toml").read_text() == authors
    # a folder that is not a preview is never replaced without --overwrite
    other = tmp_path / "other"
    other.mkdir()
    (other / "keep.txt").write_text("x")
    refused = run_cli("label", frames, "--preview", "2", "--out", other)
    assert refused.returncode == 2 and (other / "keep.txt").is_file()


def _card_snippet(card: str) -> str:
    """The Python block under the card's "Loading" heading."""
    loading = card.split("## Loading", 1)[1]
    return loading.split("```python\n", 1)[1].split("```", 1)[0]


@pytest.mark.parametrize("name", [None, "my sim"])
def test_the_cards_loading_snippet_runs_as_printed(make_frames, tmp_path, monkeypatch, name):
    """Issue 23: with ``--name "my sim"`` the card said ``data_dir="my sim"`` (no such folder)
    and without it ``data_dir="labels"``, right only from the workspace. The snippet names the
    folder as ``paintlabel label`` wrote it, so it runs from where the command ran."""
    pytest.importorskip("datasets")
    make_frames("rec", captures=30)
    monkeypatch.chdir(tmp_path)
    summary = label(LabelConfig(frames=[Path("ws/frames/rec")], name=name, progress=False,
                                split=SplitRule(block_seconds=BLOCK, guard_seconds=0.0)))
    assert summary.out == Path("ws/labels")
    card = (tmp_path / "ws" / "labels" / "README.md").read_text()
    assert card.startswith("---\n") and f"\n# {name or 'labels'}\n" in card
    snippet = _card_snippet(card)
    scope: dict = {}
    exec(compile(snippet, "README.md", "exec"), scope)  # noqa: S102 - our own card's code
    assert sum(scope["ds"][split].num_rows for split in ("train", "validation", "test")) == 30
