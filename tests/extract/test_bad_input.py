"""Every way a user gets the input wrong: one clear line, exit 2, nothing written."""

import numpy as np
import pyarrow.parquet as pq
import pytest

from paintlabel.extract import ExtractConfig, extract
from paintlabel.k4a.mkv_writer import K4ARecordingWriter, RecordingLayout
from tests.helpers import assert_clean_error, assert_nothing_written, run_cli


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


def block_ends(path):
    """{device timestamp: [(start, end) byte span of each image block]}, read with FFmpeg's
    Matroska demuxer (PyAV) rather than paintlabel's reader. A packet's ``pos`` is where its
    (Simple)Block body starts and ``size`` excludes the body's 4-byte header (track number,
    timecode, flags; no lacing on image blocks), so the block ends at pos + 4 + size."""
    av = pytest.importorskip("av")
    spans = {}
    with av.open(str(path)) as container:
        for packet in container.demux():
            if packet.pos is not None and packet.size:
                spans.setdefault(packet.pts, []).append(
                    (packet.pos, packet.pos + 4 + packet.size))
    ordered = sorted(span for capture in spans.values() for span in capture)
    # the arithmetic above, checked: blocks never overlap the next one in the file
    assert all(end <= following[0] for (_, end), following in zip(ordered, ordered[1:],
                                                                  strict=False))
    return [spans[pts] for pts in sorted(spans)]


def test_truncated_recording_keeps_complete_captures(make_recording, tmp_path):
    path = make_recording(captures=6)
    data = path.read_bytes()
    captures = block_ends(path)
    assert len(captures) == 6 and all(len(blocks) == 3 for blocks in captures)  # color depth ir

    def whole_before(cut):
        """Captures every one of whose images (IR too, though extract skips it by default)
        lies entirely before the cut: a capture missing any of them is dropped."""
        return sum(all(end <= cut for _, end in blocks) for blocks in captures)

    cut = int(len(data) * 0.6)
    expected = whole_before(cut)
    assert expected == 3  # the cut lands in capture 3's IR block: its color and depth are whole
    (tmp_path / "cut.mkv").write_bytes(data[:cut])
    result = run_cli("extract", tmp_path / "cut.mkv", "--out", tmp_path / "out")
    assert result.returncode == 0, result.stderr
    assert "bytes cut" in result.stderr and "Traceback" not in result.stderr
    assert f"kept the {expected} complete captures" in result.stderr
    rows = pq.read_table(sorted((tmp_path / "out").glob("*.parquet"))).to_pylist()
    assert [row["capture_index"] for row in rows] == list(range(expected))
    assert all(row["color"] is not None and row["depth"] is not None for row in rows)

    # at the byte: cut exactly where capture 2's last block ends it is whole, one byte
    # earlier it is not; cut inside capture 4's depth block, its color alone does not count
    last_end = max(end for _, end in captures[2])
    depth_start = sorted(captures[4])[1][0]
    for cut, expected in ((last_end, 3), (last_end - 1, 2), (depth_start + 100, 4)):
        assert whole_before(cut) == expected
        (tmp_path / "cut.mkv").write_bytes(data[:cut])
        out = tmp_path / f"out{cut}"
        summary = extract(ExtractConfig(recording=tmp_path / "cut.mkv", out=out,
                                        progress=False))
        assert summary.bytes_lost == len(data) - cut
        rows = pq.read_table(sorted(out.glob("*.parquet")), columns=["capture_index"])
        assert rows.column("capture_index").to_pylist() == list(range(expected)), cut


def test_a_recording_cut_before_its_first_frame_is_one_plain_line(make_recording, tmp_path):
    """Issue 23: this said "no frames (recording is truncated (shorter than ...))"."""
    data = make_recording(captures=2).read_bytes()
    cut = tmp_path / "cut.mkv"
    cut.write_bytes(data[:data.find(bytes.fromhex("1f43b675"))])  # before the first Cluster
    out = tmp_path / "out"
    line = assert_clean_error(run_cli("extract", cut, "--out", out), "cut.mkv",
                              "recording holds no frames: ", "truncated")
    assert "((" not in line and "))" not in line
    message = line.split(": ", 2)[2]
    depth = max_depth = 0
    for char in message:
        depth += {"(": 1, ")": -1}.get(char, 0)
        max_depth = max(max_depth, depth)
    assert max_depth <= 1, line
    assert_nothing_written(out)


def test_what_is_not_a_recording_is_told_what_one_is_and_what_makes_it(tmp_path):
    for name, body in (("photo.jpg", b"\xff\xd8\xff\xe0 not a recording"), ("empty.mkv", b""),
                       ("cut.mkv", bytes.fromhex("1a45dfa3"))):
        path = tmp_path / name
        path.write_bytes(body)
        out = tmp_path / f"out-{name}"
        assert_clean_error(run_cli("extract", path, "--out", out), name,
                           "an Azure Kinect recording is a .mkv from k4arecorder or "
                           "paintlabel simulate")
        assert_nothing_written(out)
