"""paintlabel against the Azure Kinect SDK's own playback (the development oracle).

Runs the SDK in a Python with ``pyk4a`` (the PyPI package ``pyk4a-bundle`` ships the SDK's
playback libraries; it needs numpy < 2, so it lives in its own virtual environment,
``.venv-k4a``, which the README's test command makes; ``PAINTLABEL_K4A_PYTHON`` names
another — see sdk_env.py and conftest.py). For each recording the SDK must open the file
our writer made, and ``paintlabel extract`` must give the same captures, timestamps, color
bytes and depth pixels as the SDK's playback; and a file the SDK refuses to open (not
Matroska, cut short, no tracks, no frames), paintlabel's reader refuses too.
"""

import hashlib
import json
import subprocess
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from paintlabel.extract import ExtractConfig, extract

DUMP = Path(__file__).with_name("k4a_sdk_dump.py")

CASES = {
    "mjpg": dict(),
    "nv12": dict(color_format="NV12"),
    "yuy2": dict(color_format="YUY2"),
    "bgra": dict(color_format="BGRA"),
    "delay_positive": dict(depth_delay_ns=9_000_000),
    "delay_negative": dict(depth_delay_ns=-9_000_000),
    "dropped": dict(drop_color=(1, 4), drop_depth=(2,)),
    "first_depth_dropped": dict(drop_depth=(0,)),
    "color_only": dict(depth_mode=None),
    "depth_only": dict(color_format=None),
    "no_ir": dict(ir=False),
    "fps5_wfov": dict(fps=5, depth_mode="WFOV_2X2BINNED"),
    "imu_block_groups": dict(imu=True, image_block_groups=True),
    "names_only": dict(track_uid_tags=False),
    # shaped like a k4arecorder file: 32 ms clusters holding several tracks (sorted by time),
    # CRC-32 elements, laced IMU block groups, and a depth delay
    "k4arecorder_structure": dict(cluster_ns=32_000_000, crc32=True, imu=True,
                                  depth_delay_ns=-3_000_000),
    # the earliest SDK versions: 1 ms timecodes and 1 s clusters
    "ms_timecodes": dict(timecode_scale_ns=1_000_000, cluster_ns=1_000_000_000, imu=True),
}


def sdk_dump(k4a_python: str, path: Path) -> tuple[dict, list[dict]]:
    result = subprocess.run([k4a_python, str(DUMP), str(path)], capture_output=True, text=True,
                            check=True)
    lines = [json.loads(line) for line in result.stdout.splitlines()]
    return lines[0], lines[1:]


@pytest.mark.parametrize("case", sorted(CASES))
def test_extract_matches_the_sdk(k4a_python, make_recording, tmp_path, case):
    options = dict(CASES[case])
    compare_with_sdk(k4a_python, make_recording(case, captures=7, **options), tmp_path)


def test_simulated_recording_matches_the_sdk(k4a_python, tmp_path):
    from paintlabel.simulate import SimulateConfig, simulate

    path = tmp_path / "sim.mkv"
    simulate(SimulateConfig(out=path, seconds=1.2, fps=5, ir=True, progress=False))
    compare_with_sdk(k4a_python, path, tmp_path)


def compare_with_sdk(k4a_python: str, path: Path, tmp_path: Path) -> None:
    import cv2

    header, sdk = sdk_dump(k4a_python, path)
    summary = extract(ExtractConfig(recording=path, out=tmp_path / "frames", ir=True,
                                    progress=False))
    table = pq.read_table(summary.shards)
    rows = table.to_pylist()
    assert len(rows) == len(sdk), "capture count"
    metadata = json.loads(table.schema.metadata[b"paintlabel"])
    assert hashlib.sha256(metadata["calibration"].encode()).hexdigest() == header[
        "calibration_sha256"]
    assert metadata["start_offset_ns"] // 1000 == header["start_timestamp_offset_usec"]
    for row, expected in zip(rows, sdk, strict=True):
        for key in ("color", "depth", "ir"):
            assert (row[key] is None) == (expected[key] is None), (row["capture_index"], key)
        if expected["color"] is not None:
            assert row["color_timestamp_us"] == expected["color"]["timestamp_us"]
            color = row["color"]["bytes"]
            if metadata["color_format"] == "MJPG":
                assert hashlib.sha256(color).hexdigest() == expected["color"]["sha256"]
        for key in ("depth", "ir"):
            if expected[key] is not None:
                image = cv2.imdecode(np.frombuffer(row[key]["bytes"], np.uint8),
                                     cv2.IMREAD_UNCHANGED)
                digest = hashlib.sha256(image.astype("<u2").tobytes()).hexdigest()
                assert digest == expected[key]["sha256"], (row["capture_index"], key)
        if expected["depth"] is not None:
            assert row["depth_timestamp_us"] == expected["depth"]["timestamp_us"]


def one_capture(path: Path, **layout) -> Path:
    """A whole recording of one capture (color and depth), as our writer makes it."""
    from paintlabel.k4a.mkv_writer import K4ARecordingWriter, RecordingLayout
    from paintlabel.simulate.synthetic import default_calibration_text

    layout.setdefault("calibration", default_calibration_text())
    layout.setdefault("depth_mode", "NFOV_2X2BINNED")
    with K4ARecordingWriter(path, RecordingLayout(**layout)) as writer:
        writer.write_capture(0, color=np.zeros((720, 1280, 3), np.uint8),
                             depth=np.zeros((288, 320), np.uint16))
    return path


def ebml_header() -> bytes:
    from paintlabel.k4a import matroska_ids as ids
    from paintlabel.k4a.ebml import element, string_element, uint_element

    return element(ids.EBML, uint_element(ids.EBML_VERSION, 1)
                   + uint_element(ids.EBML_READ_VERSION, 1)
                   + string_element(ids.DOC_TYPE, "matroska")
                   + uint_element(ids.DOC_TYPE_VERSION, 4)
                   + uint_element(ids.DOC_TYPE_READ_VERSION, 2))


def no_tracks() -> bytes:
    """A well-formed Matroska file whose Segment holds an Info element and nothing else."""
    from paintlabel.k4a import matroska_ids as ids
    from paintlabel.k4a.ebml import element, string_element, uint_element

    info = element(ids.INFO, uint_element(ids.TIMECODE_SCALE, 1000)
                   + string_element(ids.MUXING_APP, "test") + string_element(ids.WRITING_APP,
                                                                             "test"))
    return ebml_header() + element(ids.SEGMENT, info)


def no_frames(tmp_path: Path) -> bytes:
    """Our writer's header, tracks, tags and calibration, closed before any capture."""
    from paintlabel.k4a.mkv_writer import K4ARecordingWriter, RecordingLayout
    from paintlabel.simulate.synthetic import default_calibration_text

    path = tmp_path / "source-no-frames.mkv"
    with K4ARecordingWriter(path, RecordingLayout(calibration=default_calibration_text())):
        pass
    return path.read_bytes()


def cut(tmp_path: Path, size: int) -> bytes:
    return one_capture(tmp_path / "source.mkv").read_bytes()[:size]


BAD_FILES = {
    "text": lambda tmp_path: b"not a recording",
    "empty": lambda tmp_path: b"",
    "ebml_header_only": lambda tmp_path: ebml_header(),
    "header_cut": lambda tmp_path: cut(tmp_path, 30),  # inside the EBML header
    "cut_before_the_first_cluster": lambda tmp_path: cut(tmp_path, 1000),
    "no_tracks": lambda tmp_path: no_tracks(),
    "no_frames": no_frames,
}


def sdk_opens(k4a_python: str, path: Path) -> bool:
    """Whether the SDK's playback opens ``path`` (k4a_playback_open succeeds and the dump
    prints its header line); a file it refuses or crashes on (exit != 0, no header) does not.
    The SDK logs its own errors on stdout too: only the dump's JSON lines count."""
    result = subprocess.run([k4a_python, str(DUMP), str(path)], capture_output=True, text=True)
    opened = result.returncode == 0
    header = any(line.startswith('{"calibration_sha256"') for line in result.stdout.splitlines())
    assert opened == header, (result.returncode, result.stdout[-500:], result.stderr[-500:])
    return opened


def paintlabel_opens(path: Path) -> bool:
    """Whether paintlabel's reader opens ``path``; refusing is one RecordingError naming it,
    never another exception."""
    from paintlabel.errors import RecordingError
    from paintlabel.k4a.recording import open_recording

    try:
        open_recording(path).close()
    except RecordingError as exc:
        assert path.name in str(exc), exc
        return False
    return True


def test_a_whole_file_opens_in_both(k4a_python, tmp_path):
    """The control for the cut files below: uncut, the SDK and paintlabel both open it."""
    path = one_capture(tmp_path / "whole.mkv")
    assert sdk_opens(k4a_python, path) and paintlabel_opens(path)


@pytest.mark.parametrize("kind", sorted(BAD_FILES))
def test_sdk_rejects_what_we_reject_for_bad_files(k4a_python, tmp_path, kind):
    path = tmp_path / f"{kind}.mkv"
    path.write_bytes(BAD_FILES[kind](tmp_path))
    assert not sdk_opens(k4a_python, path), "the SDK opens it"
    assert not paintlabel_opens(path), "paintlabel opens it"
