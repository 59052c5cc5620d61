"""Every way a user gets the input wrong: one clear line, exit != 0, nothing written."""

import numpy as np
import pytest

from paintlabel.k4a.mkv_writer import K4ARecordingWriter, RecordingLayout
from tests.extract.helpers import assert_clean_error, run_cli


def assert_nothing_written(out):
    assert not out.exists()
    assert not [p for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.")]


def test_not_a_matroska_file(tmp_path):
    path = tmp_path / "notes.mkv"
    path.write_text("these are my notes, not a video\n")
    out = tmp_path / "out"
    assert_clean_error(run_cli("extract", path, "--out", out), "notes.mkv", "not a Matroska")
    assert_nothing_written(out)


def test_empty_and_missing_files(tmp_path):
    empty = tmp_path / "empty.mkv"
    empty.write_bytes(b"")
    assert_clean_error(run_cli("extract", empty, "--out", tmp_path / "o"), "empty.mkv", "empty")
    assert_clean_error(run_cli("extract", tmp_path / "nope.mkv", "--out", tmp_path / "o"),
                       "nope.mkv", "no such file")
    assert_clean_error(run_cli("extract", tmp_path, "--out", tmp_path / "o"), "directory")


def test_a_matroska_video_that_is_not_an_azure_kinect_recording(tmp_path):
    av = pytest.importorskip("av")
    path = tmp_path / "holiday.mkv"
    with av.open(str(path), "w") as container:
        stream = container.add_stream("ffv1", rate=30)
        stream.width, stream.height, stream.pix_fmt = 64, 48, "yuv420p"
        for _ in range(3):
            frame = av.VideoFrame.from_ndarray(np.zeros((48, 64, 3), np.uint8), format="rgb24")
            for packet in stream.encode(frame):
                container.mux(packet)
        for packet in stream.encode():
            container.mux(packet)
    out = tmp_path / "out"
    assert_clean_error(run_cli("extract", path, "--out", out), "holiday.mkv",
                       "not an Azure Kinect recording")
    assert_nothing_written(out)


def write_one_capture(path, **layout):
    layout.setdefault("depth_mode", "NFOV_2X2BINNED")
    with K4ARecordingWriter(path, RecordingLayout(**layout)) as writer:
        writer.write_capture(0, color=np.zeros((720, 1280, 3), np.uint8),
                             depth=np.zeros((288, 320), np.uint16))


def test_missing_calibration(tmp_path):
    path = tmp_path / "nocal.mkv"
    write_one_capture(path, calibration=None)
    out = tmp_path / "out"
    assert_clean_error(run_cli("extract", path, "--out", out), "nocal.mkv", "calibration")
    assert_nothing_written(out)


def test_unparsable_calibration(tmp_path):
    path = tmp_path / "badcal.mkv"
    write_one_capture(path, calibration='{"CalibrationInformation": [1, 2')
    out = tmp_path / "out"
    assert_clean_error(run_cli("extract", path, "--out", out), "badcal.mkv", "calibration")
    assert_nothing_written(out)


def test_recording_without_frames(tmp_path):
    path = tmp_path / "noframes.mkv"
    with K4ARecordingWriter(path, RecordingLayout(calibration="{}")):
        pass
    assert_clean_error(run_cli("extract", path, "--out", tmp_path / "o"), "noframes.mkv",
                       "empty")


def test_unwritable_output_and_existing_output(make_recording, tmp_path):
    path = make_recording(captures=2)
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    assert_clean_error(run_cli("extract", path, "--out", blocker / "sub"), "a_file")
    assert_clean_error(run_cli("extract", path, "--out", blocker), "not a folder")
    existing = tmp_path / "existing"
    existing.mkdir()
    (existing / "keep.txt").write_text("mine")
    assert_clean_error(run_cli("extract", path, "--out", existing), "--overwrite")
    assert (existing / "keep.txt").read_text() == "mine"
    assert run_cli("extract", path, "--out", existing, "--overwrite").returncode == 0
    assert not (existing / "keep.txt").exists()


def test_nonsense_options(make_recording, tmp_path):
    path = make_recording(captures=2)
    assert_clean_error(run_cli("extract", path, "--every", "0"), "--every")
    assert_clean_error(run_cli("extract", path, "--start", "3", "--end", "1"), "--end")
    assert_clean_error(run_cli("extract", path, "--workers", "0"), "--workers")


def test_truncated_recording_keeps_complete_captures(make_recording, tmp_path):
    path = make_recording(captures=6)
    data = path.read_bytes()
    cut = tmp_path / "cut.mkv"
    cut.write_bytes(data[: int(len(data) * 0.6)])
    result = run_cli("extract", cut, "--out", tmp_path / "out")
    assert result.returncode == 0, result.stderr
    assert "bytes cut" in result.stderr and "Traceback" not in result.stderr
    import pyarrow.parquet as pq

    rows = pq.read_table(sorted((tmp_path / "out").glob("*.parquet"))).to_pylist()
    assert 1 <= len(rows) < 6
    assert all(row["color"] is not None and row["depth"] is not None for row in rows)
