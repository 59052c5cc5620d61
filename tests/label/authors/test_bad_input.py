"""A folder that is not in the authors' layout, or a dataset that cannot be exported, is one
line naming the file and what is wrong, exit code 2, no traceback and nothing written."""

from __future__ import annotations

import cv2
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from paintlabel.label.authors import ImportAuthorsConfig, import_authors
from paintlabel.label.authors.layout import SPLITS_FILE
from tests.helpers import assert_clean_error, assert_nothing_written, run_cli, run_cli_here
from tests.label.authors.folders import write_authors_folder


def _remove(*names):
    return lambda folder: [(folder / name).unlink() for name in names]


def _write(name, data):
    return lambda folder: (folder / name).write_bytes(data)


def _save(name, array):
    return lambda folder: np.save(folder / name, array)


def _image(name, array):
    return lambda folder: cv2.imwrite(str(folder / name), array)


def _corrupt(name, at=-20):
    def change(folder):
        data = bytearray((folder / name).read_bytes())
        data[at] ^= 0xFF
        (folder / name).write_bytes(bytes(data))
    return change


# (how the good folder is spoiled, the file the line names, what it says)
CASES = {
    "rgb missing": (_remove("rgb_3.png"), "rgb_3.png",
                    "missing (id 3 has 3_depth.npy, 3_labels_red.png"),
    "depth but no labels": (_remove("3_labels_red.png", "3_labels_yellow.png",
                                    "3_labels_green.png"), "3_labels_red.png", "missing"),
    "depth missing": (_remove("5_depth.npy"), "5_depth.npy", "missing"),
    "one label missing": (_remove("2_labels_green.png"), "2_labels_green.png", "missing"),
    "depth shape": (_save("2_depth.npy", np.ones((24, 31), np.float32)), "2_depth.npy",
                    "24x31 pixels, but the rgb image is 24x32"),
    "label shape": (_image("2_labels_yellow.png", np.zeros((20, 32), np.uint8)),
                    "2_labels_yellow.png", "20x32 pixels"),
    "rgb not a png": (_write("rgb_1.png", b"GIF89a not a png"), "rgb_1.png",
                      "unreadable image: not a PNG file"),
    "label truncated": (lambda f: (f / "1_labels_red.png").write_bytes(
        (f / "1_labels_red.png").read_bytes()[:60]), "1_labels_red.png", "truncated PNG"),
    "rgb corrupt": (_corrupt("rgb_4.png"), "rgb_4.png", "corrupt PNG"),
    "depth not npy": (_write("0_depth.npy", b"\x00" * 40), "0_depth.npy", "unreadable .npy"),
    "depth truncated": (lambda f: (f / "0_depth.npy").write_bytes(
        (f / "0_depth.npy").read_bytes()[:200]), "0_depth.npy", "unreadable .npy"),
    "depth 3-d": (_save("1_depth.npy", np.ones((24, 32, 1), np.float32)), "1_depth.npy",
                  "2-D float array of metres (this is a 3-D float32 array)"),
    "depth integer": (_save("1_depth.npy", np.ones((24, 32), np.uint16)), "1_depth.npy",
                      "uint16"),
    "depth too far": (_save("1_depth.npy", np.full((24, 32), 70.0, np.float32)), "1_depth.npy",
                      "beyond 16-bit millimetres"),
    "label in color": (_image("0_labels_green.png", np.zeros((24, 32, 3), np.uint8)),
                       "0_labels_green.png", "8-bit single-channel"),
    "16-bit color": (_image("rgb_0.png", np.zeros((24, 32, 3), np.uint16)), "rgb_0.png",
                     "16-bit"),
    "id not a number": (_image("rgb_x1.png", np.zeros((24, 32, 3), np.uint8)), "rgb_x1.png",
                        "id 'x1' is not a whole number"),
    "id with leading zeros": (_image("rgb_007.png", np.zeros((24, 32, 3), np.uint8)),
                              "rgb_007.png", "leading zeros"),
    "split file overlaps": (_write(SPLITS_FILE, b'{"train": [0, 1, 2, 3], "validation": [3],'
                                                b' "test": [4, 5]}'), SPLITS_FILE,
                            "id 3 is in both train and validation"),
    "split file misses an id": (_write(SPLITS_FILE, b'{"train": [0, 1, 2, 3], "validation": [4]'
                                                    b', "test": []}'), SPLITS_FILE,
                                "id 5 of the folder is in no split"),
    "split file not json": (_write(SPLITS_FILE, b"train: 0-3"), SPLITS_FILE, "not JSON"),
}


@pytest.mark.parametrize("case", CASES)
def test_a_folder_not_in_the_layout_is_one_line_and_writes_nothing(case, tmp_path, capsys):
    spoil, name, fragment = CASES[case]
    folder = tmp_path / "theirs"
    write_authors_folder(folder, ids=range(6))
    spoil(folder)
    out = tmp_path / "labels"
    result = run_cli_here(capsys, "import", "authors", folder, "--out", out)
    assert_clean_error(result, f"{folder / name}: ", fragment)
    assert_nothing_written(out)


def test_a_corrupt_png_is_one_line_in_a_real_process_too(tmp_path):
    # libpng prints its own complaint on stderr when it decodes a corrupt file: the check
    # before decoding keeps that second line away
    folder = tmp_path / "theirs"
    write_authors_folder(folder, ids=range(6))
    _corrupt("2_labels_red.png")(folder)
    out = tmp_path / "labels"
    result = run_cli("import", "authors", folder, "--out", out)
    assert_clean_error(result, str(folder / "2_labels_red.png"), "corrupt PNG")
    assert_nothing_written(out)


@pytest.mark.parametrize(("make", "fragment"), [
    (lambda path: path.mkdir(), "no rgb_<id>.png, <id>_depth.npy or <id>_labels_*.png files"),
    (lambda path: path.write_text("x"), "not a folder"),
    (lambda path: None, "no such folder"),
])
def test_an_empty_folder_a_file_or_nothing_is_one_line(make, fragment, tmp_path, capsys):
    folder = tmp_path / "theirs"
    make(folder)
    out = tmp_path / "labels"
    assert_clean_error(run_cli_here(capsys, "import", "authors", folder, "--out", out),
                       str(folder), fragment)
    assert_nothing_written(out)


def test_an_error_half_way_leaves_nothing_behind(tmp_path):
    # the last id is broken: every earlier one was already read and written to the staging
    # folder, which goes with the error
    folder = tmp_path / "theirs"
    write_authors_folder(folder, ids=range(12))
    (folder / "11_labels_green.png").write_bytes(b"broken")
    out = tmp_path / "labels"
    with pytest.raises(Exception, match="11_labels_green.png: unreadable image"):
        import_authors(ImportAuthorsConfig(folder=folder, out=out))
    assert_nothing_written(out)


def test_an_existing_output_is_refused_unless_overwrite(tmp_path, capsys):
    folder = tmp_path / "theirs"
    write_authors_folder(folder, ids=range(6))
    out = tmp_path / "labels"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    assert_clean_error(run_cli_here(capsys, "import", "authors", folder, "--out", out),
                       "not empty (use --overwrite)")
    assert (out / "keep.txt").read_text() == "mine"
    result = run_cli_here(capsys, "import", "authors", folder, "--out", out, "--overwrite")
    assert result.returncode == 0 and not (out / "keep.txt").exists()


def test_missing_arguments_are_one_line(tmp_path, capsys):
    assert_clean_error(run_cli_here(capsys, "import", "authors", "--out", tmp_path / "o"),
                       "no folder given")
    assert_clean_error(run_cli_here(capsys, "import", "authors", tmp_path), "no output folder")
    assert_clean_error(run_cli_here(capsys, "export-dataset", "--out", tmp_path / "o"),
                       "no dataset given")
    assert_clean_error(run_cli_here(capsys, "export-dataset", tmp_path, "--layout", "coco"),
                       "'coco' is not one of 'authors'")


def test_exporting_what_is_not_a_labels_dataset_is_one_line(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    out = tmp_path / "out"
    assert_clean_error(run_cli_here(capsys, "export-dataset", tmp_path / "empty", "--out", out),
                       "not a labels/1 folder")
    assert_nothing_written(out)


def test_a_row_that_does_not_decode_is_named_and_nothing_is_written(tmp_path, capsys):
    write_authors_folder(tmp_path / "theirs", ids=range(6))
    dataset = tmp_path / "labels"
    import_authors(ImportAuthorsConfig(folder=tmp_path / "theirs", out=dataset))
    shard = dataset / "data" / "test-00000-of-00001.parquet"
    table = pq.read_table(shard)
    rows = table.to_pylist()
    rows[0]["mask"] = {"bytes": b"\x89PNG\r\n\x1a\n broken", "path": None}
    pq.write_table(pa.Table.from_pylist(rows, schema=table.schema), shard)
    out = tmp_path / "out"
    assert_clean_error(run_cli_here(capsys, "export-dataset", dataset, "--out", out),
                       str(shard), "capture theirs:5: mask is truncated PNG")
    assert_nothing_written(out)
