"""``paintlabel import authors``: a folder in the authors' layout becomes a labels/1 dataset
with their split, their depth in millimetres and their labels as the mask."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pyarrow.parquet as pq
import pytest

from paintlabel.io.png import decode_png
from paintlabel.label.authors import ImportAuthorsConfig, import_authors
from paintlabel.label.authors.layout import SPLITS_FILE, rule_counts, splits_file_text
from schemas.labels import SPLITS, split_shards
from tests.label.authors.folders import capture_arrays, write_authors_folder, write_capture


def rows_of(dataset) -> dict[str, list[dict]]:
    shards, _ = split_shards(dataset)
    return {split: pq.read_table(shards[split]).to_pylist() for split in SPLITS}


def test_a_good_folder_becomes_a_labels_dataset(tmp_path):
    folder = tmp_path / "camera_3"
    written = write_authors_folder(folder, ids=range(12))
    (folder / "3_variance.npy").write_bytes(b"not ours")  # their extra files are ignored
    (folder / "metadata").mkdir()
    summary = import_authors(ImportAuthorsConfig(folder=folder, out=tmp_path / "labels"))
    assert summary.rows == {"train": 8, "validation": 2, "test": 2}
    rows = rows_of(tmp_path / "labels")
    # their 4:1:1 as consecutive ids, sorted as numbers (10 and 11 after 9)
    assert {split: [r["capture_index"] for r in rows[split]] for split in SPLITS} == {
        "train": list(range(8)), "validation": [8, 9], "test": [10, 11]}
    for row in (r for split in SPLITS for r in rows[split]):
        arrays = written[row["capture_index"]]
        assert row["recording"] == "camera_3" and row["timestamp_us"] == 0
        depth = decode_png(row["depth"]["bytes"])
        assert depth.dtype == np.uint16
        expected = np.where(np.isnan(arrays["metres"]), 0,
                            np.rint(np.nan_to_num(arrays["metres"]) * 1000)).astype(np.uint16)
        assert np.array_equal(depth, expected) and (depth == 0).any()  # NaN -> 0
        mask = decode_png(row["mask"]["bytes"])
        for channel, colour in enumerate(("red", "yellow", "green")):
            assert np.array_equal(mask[:, :, channel], arrays[colour])
        color = decode_png(row["color"]["bytes"])
        assert np.array_equal(color, arrays["bgr"][:, :, ::-1])  # RGB, as labels/1 holds it
        # an 8-bit RGB PNG is kept as its own bytes
        path = folder / f"rgb_{row['capture_index']}.png"
        assert row["color"]["bytes"] == path.read_bytes()


def test_the_metadata_records_what_is_known_and_nothing_else(tmp_path):
    folder = tmp_path / "towels"
    write_authors_folder(folder, ids=range(6))
    import_authors(ImportAuthorsConfig(folder=folder, out=tmp_path / "labels", name="take"))
    _, metadata = split_shards(tmp_path / "labels")
    assert metadata["schema"] == "labels/1"
    assert metadata["recordings"] == {"take": {}}  # no calibration, modes, fps or pose
    assert metadata["split_rule"]["kind"] == "consecutive ids (the authors' 4:1:1)"
    info = json.loads((tmp_path / "labels" / "meta" / "info.json").read_text())
    assert info["sources"][0]["layout"] == "authors" and info["sources"][0]["ids"] == [0, 5]
    assert info["splits"]["train"]["rows"] == 4 and info["captures_read"] == 6
    card = (tmp_path / "labels" / "README.md").read_text()
    assert "path: data/train-*" in card and "not** in a depth camera's pixel frame" in card


@pytest.mark.parametrize(("total", "counts"), [
    (12, (8, 2, 2)), (13, (8, 2, 3)), (14, (8, 2, 4)), (17, (8, 2, 7)), (18, (12, 3, 3)),
    (6, (4, 1, 1)), (8, (4, 1, 3)), (5, (5, 0, 0)), (1, (1, 0, 0))])
def test_the_split_rule_matches_the_authors_validation_and_test(total, counts):
    assert rule_counts(total) == counts
    # their loader: validation from position 4v, test from 5v, v = int(n / 6) each
    per_sixth = int(total / 6)
    train, validation, test = counts
    if per_sixth:
        assert train == 4 * per_sixth and validation == per_sixth
        assert test - per_sixth == total % 6  # plus the ids their loader reads in no phase


def test_ids_need_not_start_at_zero_or_be_consecutive(tmp_path):
    folder = tmp_path / "gaps"
    write_authors_folder(folder, ids=[3, 7, 100, 20, 21, 9])
    import_authors(ImportAuthorsConfig(folder=folder, out=tmp_path / "labels"))
    rows = rows_of(tmp_path / "labels")
    assert [r["capture_index"] for r in rows["train"]] == [3, 7, 9, 20]
    assert [r["capture_index"] for r in rows["validation"]] == [21]
    assert [r["capture_index"] for r in rows["test"]] == [100]


def test_every_kind_of_no_return_becomes_zero_and_depth_rounds_to_millimetres(tmp_path):
    folder = tmp_path / "f"
    arrays = capture_arrays(0)
    metres = np.full((24, 32), 0.6, np.float64)  # a float64 depth is read as well
    metres[0, :6] = [np.nan, np.inf, -np.inf, 0.0, -0.5, 0.0004]
    metres[1, :3] = [0.6004, 0.6006, 1.2345678]
    folder.mkdir()
    write_capture(folder, 0, {**arrays, "metres": metres})
    import_authors(ImportAuthorsConfig(folder=folder, out=tmp_path / "labels"))
    depth = decode_png(rows_of(tmp_path / "labels")["train"][0]["depth"]["bytes"])
    assert depth[0, :7].tolist() == [0, 0, 0, 0, 0, 0, 600]
    assert depth[1, :3].tolist() == [600, 601, 1235]


def test_labels_are_on_above_127_and_other_color_pngs_become_rgb(tmp_path):
    folder = tmp_path / "f"
    arrays = capture_arrays(0)
    red = np.zeros((24, 32), np.uint8)
    red[0, :4] = [1, 127, 128, 254]  # their loader trains on value / 255: nearer 0 or 1
    bgra = np.dstack([arrays["bgr"], np.full((24, 32), 200, np.uint8)])
    folder.mkdir()
    write_capture(folder, 0, {**arrays, "red": red, "bgr": bgra})
    import_authors(ImportAuthorsConfig(folder=folder, out=tmp_path / "labels"))
    row = rows_of(tmp_path / "labels")["train"][0]
    assert decode_png(row["mask"]["bytes"])[0, :4, 0].tolist() == [0, 0, 255, 255]
    color = decode_png(row["color"]["bytes"])
    assert color.shape == (24, 32, 3)  # alpha dropped: labels/1 color is RGB
    assert np.array_equal(color, arrays["bgr"][:, :, ::-1])


def test_a_gray_rgb_png_is_spread_to_three_channels(tmp_path):
    folder = tmp_path / "f"
    arrays = capture_arrays(0)
    folder.mkdir()
    write_capture(folder, 0, {**arrays, "bgr": arrays["bgr"][:, :, 0]})
    import_authors(ImportAuthorsConfig(folder=folder, out=tmp_path / "labels"))
    color = decode_png(rows_of(tmp_path / "labels")["train"][0]["color"]["bytes"])
    assert np.array_equal(color, np.repeat(arrays["bgr"][:, :, :1], 3, axis=2))


def test_a_split_file_gives_the_split(tmp_path):
    folder = tmp_path / "f"
    write_authors_folder(folder, ids=range(7))
    splits = {"train": [0, 1, 2], "validation": [3, 4], "test": [5, 6]}
    (folder / SPLITS_FILE).write_text(splits_file_text(splits))
    summary = import_authors(ImportAuthorsConfig(folder=folder, out=tmp_path / "labels"))
    assert summary.rows == {"train": 3, "validation": 2, "test": 2}
    assert SPLITS_FILE in summary.line()
    rows = rows_of(tmp_path / "labels")
    assert {s: [r["capture_index"] for r in rows[s]] for s in SPLITS} == splits
    _, metadata = split_shards(tmp_path / "labels")
    assert metadata["split_rule"]["file"] == SPLITS_FILE


def test_the_same_folder_gives_the_same_bytes(tmp_path):
    folder = tmp_path / "f"
    write_authors_folder(folder, ids=range(8))
    for out in ("a", "b"):
        import_authors(ImportAuthorsConfig(folder=folder, out=tmp_path / out / "labels"))
    for part in ("data/train-00000-of-00001.parquet", "data/validation-00000-of-00001.parquet",
                 "data/test-00000-of-00001.parquet", "meta/info.json"):
        first = (tmp_path / "a" / "labels" / part).read_bytes()
        assert first == (tmp_path / "b" / "labels" / part).read_bytes(), part


def test_the_label_pngs_it_reads_are_what_opencv_writes(tmp_path):
    # the fixture writes labels as the authors' preprocessing does; a check that they are
    # single-channel 8-bit, so the tests exercise the layout's real encoding
    folder = tmp_path / "f"
    write_authors_folder(folder, ids=[0])
    image = cv2.imread(str(folder / "0_labels_red.png"), cv2.IMREAD_UNCHANGED)
    assert image.dtype == np.uint8 and image.ndim == 2


def test_hugging_face_loads_the_imported_splits_through_the_card(tmp_path, monkeypatch):
    datasets = pytest.importorskip("datasets")
    write_authors_folder(tmp_path / "theirs", ids=range(12))
    monkeypatch.chdir(tmp_path)
    import_authors(ImportAuthorsConfig(folder=tmp_path / "theirs", out=tmp_path / "labels"))
    loaded = datasets.load_dataset(str(tmp_path / "labels"), cache_dir=str(tmp_path / "cache"))
    assert {split: loaded[split].num_rows for split in SPLITS} == {
        "train": 8, "validation": 2, "test": 2}
    row = loaded["test"][0]
    assert row["depth"].mode == "I;16" and row["depth"].size == (32, 24)
    assert row["color"].mode == "RGB" and row["mask"].mode == "RGB"
