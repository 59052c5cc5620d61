"""Bad input to ``paintlabel label``: one clear line, exit 2, nothing half-written; corrupt
images inside a good shard are skipped, counted and named."""

import json

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from tests.helpers import assert_clean_error, assert_nothing_written, run_cli


def rewrite(frames, change_table=None, change_metadata=None, change_rows=None):
    """Rewrite a frames folder's only shard in place."""
    [shard] = sorted(frames.glob("*.parquet"))
    table = pq.read_table(shard)
    metadata = dict(table.schema.metadata)
    if change_rows is not None:
        rows = table.to_pylist()
        change_rows(rows)
        table = pa.Table.from_pylist(rows, schema=table.schema)
    if change_table is not None:
        table = change_table(table)
    if change_metadata is not None:
        body = json.loads(metadata[b"paintlabel"])
        change_metadata(body)
        metadata[b"paintlabel"] = json.dumps(body).encode()
    pq.write_table(table.replace_schema_metadata(metadata), shard)
    return shard


def label(frames, out, *extra):
    return run_cli("label", frames, "--out", out, "--block-seconds", "0.1",
                   "--guard-seconds", "0", *extra)


@pytest.mark.parametrize("damage, message", [
    (dict(change_table=lambda t: t.drop_columns(["color"])), "missing column 'color'"),
    (dict(change_table=lambda t: t.set_column(t.schema.get_field_index("depth"), "depth",
                                              pa.array([b"x"] * t.num_rows))),
     "column 'depth' has type binary"),
    (dict(change_metadata=lambda m: m.update(schema="frames/3")),
     "schema version frames/3, this paintlabel reads frames/2"),
    (dict(change_metadata=lambda m: m.update(schema="truth/1")), "not a frames/2 table"),
    (dict(change_metadata=lambda m: m.update(calibration=None)), "no calibration"),
    (dict(change_metadata=lambda m: m.update(calibration="{}")), "calibration in the frames"),
])
def test_a_folder_that_is_not_frames(make_frames, tmp_path, damage, message):
    frames = make_frames("rec", captures=3)
    shard = rewrite(frames, **damage)
    out = tmp_path / "labels"
    line = assert_clean_error(label(frames, out), message)
    assert shard.name in line or frames.name in line
    assert_nothing_written(out)


def test_other_folders_and_files(tmp_path, make_frames):
    out = tmp_path / "labels"
    assert_clean_error(label(tmp_path / "nowhere", out), "no such folder")
    plain = tmp_path / "plain"
    plain.mkdir()
    pq.write_table(pa.table({"x": [1, 2]}), plain / "x.parquet")
    assert_clean_error(label(plain, out), "no 'paintlabel' schema metadata")
    assert_clean_error(label(tmp_path / "plain" / "x.parquet", out), "not a frames/2 folder")
    assert_nothing_written(out)
    frames = make_frames("rec", captures=3)
    assert_clean_error(label(frames, out, "--block-seconds", "0"), "--block-seconds")
    assert_clean_error(label(frames, out, "--engine", "spark"), "--engine")
    assert_nothing_written(out)


def test_a_bad_paint_file(make_frames, tmp_path):
    frames = make_frames("rec", captures=3)
    paint = tmp_path / "paint.toml"
    paint.write_text("[cleanup]\nkernal = 5\n")
    out = tmp_path / "labels"
    assert_clean_error(label(frames, out, "--paint", paint), "paint.toml", "unknown key "
                       "cleanup.kernal")
    paint.write_text((tmp_path / "x").as_posix())  # not TOML at all
    assert_clean_error(label(frames, out, "--paint", paint), "not a valid TOML")
    assert_nothing_written(out)


def test_an_existing_output_is_kept(make_frames, tmp_path):
    frames = make_frames("rec", captures=3)
    out = tmp_path / "labels"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    assert_clean_error(label(frames, out), "exists and is not empty (use --overwrite)")
    assert (out / "keep.txt").read_text() == "mine"
    result = label(frames, out, "--overwrite")
    assert result.returncode == 0 and not (out / "keep.txt").exists()


def test_corrupt_images_are_skipped_counted_and_named(make_frames, tmp_path):
    frames = make_frames("rec", captures=12)

    def damage(rows):
        rows[3]["color"]["bytes"] = b"\xff\xd8 not really a jpeg"
        rows[7]["depth"]["bytes"] = rows[7]["depth"]["bytes"][:100]

    rewrite(frames, change_rows=damage)
    out = tmp_path / "labels"
    result = label(frames, out)
    assert result.returncode == 0, result.stderr
    assert "skipped 2 captures with corrupt images: rec:3 (corrupt color), rec:7 (corrupt " \
           "depth)" in result.stderr
    assert "labelled 10 captures" in result.stdout
    info = json.loads((out / "meta" / "info.json").read_text())
    assert info["skipped"] == {"corrupt color": 1, "corrupt depth": 1}
    assert info["corrupt_captures"] == ["rec:3 (corrupt color)", "rec:7 (corrupt depth)"]


def test_no_labellable_capture_is_an_error(make_frames, tmp_path):
    frames = make_frames("rec", captures=3, color_format=None)
    out = tmp_path / "labels"
    assert_clean_error(label(frames, out), "no color camera")
    assert_nothing_written(out)


def test_inputs_that_are_not_frames_folders_say_what_is_and_what_makes_one(make_recording,
                                                                           tmp_path):
    """Issue 23: ``label s2.mkv`` said "not a frames/2 folder (no such folder)"."""
    out = tmp_path / "labels"
    recording = make_recording("s2", captures=2)
    assert_clean_error(label(recording, out), "s2.mkv", "a recording, not a frames/2 folder",
                       f"run `paintlabel extract {recording}` first")
    assert_clean_error(label(tmp_path / "nowhere", out), "nowhere", "no such folder",
                       "`paintlabel extract REC.mkv`")
    empty = tmp_path / "empty"
    empty.mkdir()
    assert_clean_error(label(empty, out), "empty", "not a frames/2 folder",
                       "`paintlabel extract REC.mkv`")
    assert_nothing_written(out)


def test_a_paint_that_is_neither_built_in_nor_a_file_names_the_choices(make_frames, tmp_path):
    """Issue 23: ``--paint sum`` said only "sum: cannot read the paint file"."""
    frames = make_frames("rec", captures=3)
    out = tmp_path / "labels"
    assert_clean_error(label(frames, out, "--paint", "sum"), "sum", "cannot read",
                       "built-in", "authors", "sim", "TOML file")
    assert_nothing_written(out)
