"""Recordings written by paintlabel's writer, read back by paintlabel's reader (and PyAV)."""

import numpy as np
import pytest

from paintlabel.k4a import color_formats
from paintlabel.k4a.mkv_writer import K4ARecordingWriter, RecordingLayout
from paintlabel.k4a.recording import open_recording
from paintlabel.simulate.synthetic import default_calibration_text

PERIOD_US = 33_333


def images(rng, color_shape=(720, 1280), depth_shape=(288, 320)):
    color = rng.integers(0, 256, (*color_shape, 3), dtype=np.uint8)
    depth = rng.integers(0, 5000, depth_shape, dtype=np.uint16)
    return color, depth


def write(path, layout, captures):
    with K4ARecordingWriter(path, layout) as writer:
        for capture in captures:
            writer.write_capture(**capture)
    return path


def read_all(path):
    with open_recording(path) as recording:
        result = []
        for capture in recording.captures():
            result.append({key: (image.device_timestamp_us, recording.read(image))
                           for key, image in capture.images.items()})
        return recording.info, result


def layout(**options):
    options.setdefault("calibration", default_calibration_text())
    options.setdefault("depth_mode", "NFOV_2X2BINNED")
    return RecordingLayout(**options)


@pytest.mark.parametrize("fourcc", ["MJPG", "NV12", "YUY2", "BGRA"])
def test_every_color_format_round_trips(tmp_path, fourcc):
    rng = np.random.default_rng(1)
    frames = [images(rng) for _ in range(3)]
    captures = [dict(timestamp_us=100_000 + i * PERIOD_US, color=c, depth=d, ir=d)
                for i, (c, d) in enumerate(frames)]
    info, read = read_all(write(tmp_path / "r.mkv", layout(color_format=fourcc), captures))
    assert info.color_format == fourcc and info.color_mode == f"{fourcc}_720P"
    assert info.depth_mode == "NFOV_2X2BINNED" and info.fps == 30
    assert len(read) == 3
    for (color, depth), capture in zip(frames, read, strict=True):
        assert capture["color"][1] == color_formats.encode_color(color, fourcc)
        decoded = color_formats.decode_color(capture["color"][1], fourcc, 1280, 720)
        if fourcc == "BGRA":
            np.testing.assert_array_equal(decoded, color)
        assert decoded.shape == color.shape
        np.testing.assert_array_equal(
            color_formats.decode_depth(capture["depth"][1], "b16g", 320, 288), depth)
        # in the file, depth is big-endian
        assert capture["depth"][1] == depth.astype(">u2").tobytes()


def test_device_timestamps_and_start_offset(tmp_path):
    rng = np.random.default_rng(2)
    c, d = images(rng)
    captures = [dict(timestamp_us=250_000 + i * PERIOD_US, color=c, depth=d) for i in range(4)]
    info, read = read_all(write(tmp_path / "r.mkv", layout(ir=False), captures))
    assert info.start_offset_ns == 250_000_000
    assert [cap["depth"][0] for cap in read] == [250_000 + i * PERIOD_US for i in range(4)]
    assert [cap["color"][0] for cap in read] == [250_000 + i * PERIOD_US for i in range(4)]
    assert "ir" not in info.tracks


def test_dropped_color_frame_and_dropped_depth_frame(tmp_path):
    rng = np.random.default_rng(3)
    c, d = images(rng)
    captures = [dict(timestamp_us=i * PERIOD_US + 1000, color=None if i == 1 else c,
                     depth=None if i == 3 else d, ir=None if i == 3 else d) for i in range(5)]
    _, read = read_all(write(tmp_path / "r.mkv", layout(), captures))
    assert [sorted(cap) for cap in read] == [["color", "depth", "ir"], ["depth", "ir"],
                                              ["color", "depth", "ir"], ["color"],
                                              ["color", "depth", "ir"]]


@pytest.mark.parametrize("delay_us", [12_000, -12_000])
def test_depth_delay_pairs_color_with_its_depth(tmp_path, delay_us):
    rng = np.random.default_rng(4)
    frames = [images(rng) for _ in range(4)]
    captures = [dict(timestamp_us=100_000 + i * PERIOD_US, color=c, depth=d)
                for i, (c, d) in enumerate(frames)]
    path = write(tmp_path / "r.mkv", layout(ir=False, depth_delay_ns=delay_us * 1000), captures)
    info, read = read_all(path)
    assert info.depth_delay_ns == delay_us * 1000
    assert len(read) == 4
    for i, ((color, depth), capture) in enumerate(zip(frames, read, strict=True)):
        # device timestamps are the raw ones: color taken `delay` before depth
        assert capture["depth"][0] == 100_000 + i * PERIOD_US
        assert capture["color"][0] == 100_000 + i * PERIOD_US - delay_us
        assert capture["depth"][1] == depth.astype(">u2").tobytes()
        assert capture["color"][1] == color_formats.encode_color(color, "MJPG")


def test_color_only_depth_only_and_passive_ir(tmp_path):
    rng = np.random.default_rng(5)
    c, d = images(rng, depth_shape=(1024, 1024))
    info, read = read_all(write(tmp_path / "c.mkv", layout(depth_mode=None),
                                [dict(timestamp_us=0, color=c)]))
    assert list(info.tracks) == ["color"] and info.depth_mode is None and sorted(read[0]) == [
        "color"]
    info, read = read_all(write(tmp_path / "d.mkv", layout(color_format=None, ir=False),
                                [dict(timestamp_us=0, depth=d[:288, :320])]))
    assert list(info.tracks) == ["depth"] and info.color_format is None
    info, read = read_all(write(tmp_path / "p.mkv", layout(depth_mode="PASSIVE_IR"),
                                [dict(timestamp_us=0, color=c, ir=d)]))
    assert sorted(info.tracks) == ["color", "ir"] and info.ir_mode == "PASSIVE"
    assert info.depth_mode == "PASSIVE_IR" and sorted(read[0]) == ["color", "ir"]


def test_legacy_little_endian_depth_and_tracks_found_by_name(tmp_path):
    rng = np.random.default_rng(6)
    c, d = images(rng)
    path = write(tmp_path / "r.mkv", layout(depth_fourcc="YUY2", track_uid_tags=False,
                                           ir=False), [dict(timestamp_us=0, color=c, depth=d)])
    info, read = read_all(path)
    assert info.tracks["depth"].fourcc == "YUY2" and "K4A_DEPTH_TRACK" not in str(info.track_tags)
    np.testing.assert_array_equal(
        color_formats.decode_depth(read[0]["depth"][1], "YUY2", 320, 288), d)


def test_block_groups_and_imu_track(tmp_path):
    rng = np.random.default_rng(7)
    c, d = images(rng)
    captures = [dict(timestamp_us=i * PERIOD_US, color=c, depth=d,
                     imu=[(i * PERIOD_US + 5, (0.0, 0.0, 9.8), (0.1, 0.2, 0.3))])
                for i in range(3)]
    path = write(tmp_path / "r.mkv", layout(ir=False, imu=True, image_block_groups=True),
                 captures)
    info, read = read_all(path)
    assert sorted(info.tracks) == ["color", "depth"]  # IMU is not an image track
    assert len(read) == 3 and all(sorted(cap) == ["color", "depth"] for cap in read)
    assert read[2]["depth"] == (2 * PERIOD_US, d.astype(">u2").tobytes())


def test_tags_and_calibration_are_read_unchanged(tmp_path):
    rng = np.random.default_rng(8)
    c, d = images(rng)
    calibration = default_calibration_text() + "\n"
    path = write(tmp_path / "r.mkv",
                 layout(calibration=calibration, device_serial="001514394512",
                        extra_tags={"K4A_COLOR_FIRMWARE_VERSION": "1.6.110"}),
                 [dict(timestamp_us=0, color=c, depth=d, ir=d)])
    info, _ = read_all(path)
    assert info.calibration_raw == calibration
    assert info.device_serial == "001514394512"
    assert info.file_tags["K4A_COLOR_FIRMWARE_VERSION"] == "1.6.110"
    assert info.track_tags["DEPTH"]["K4A_DEPTH_MODE"] == "NFOV_2X2BINNED"
    assert info.attachment_tags == {"K4A_CALIBRATION_FILE": "calibration.json"}


def test_same_input_same_bytes(tmp_path):
    a = write(tmp_path / "a.mkv", layout(uid_seed=3),
              [dict(timestamp_us=0, depth=np.ones((288, 320), np.uint16))])
    b = write(tmp_path / "b.mkv", layout(uid_seed=3),
              [dict(timestamp_us=0, depth=np.ones((288, 320), np.uint16))])
    assert a.read_bytes() == b.read_bytes()


def test_pyav_reads_the_same_packets(tmp_path):
    """FFmpeg's Matroska demuxer, an independent parser, agrees with ours on every packet."""
    av = pytest.importorskip("av")
    rng = np.random.default_rng(9)
    frames = [images(rng) for _ in range(3)]
    path = write(tmp_path / "r.mkv", layout(),
                 [dict(timestamp_us=1000 + i * PERIOD_US, color=c, depth=d, ir=d)
                  for i, (c, d) in enumerate(frames)])
    _, read = read_all(path)
    with av.open(str(path)) as container:
        titles = [stream.metadata.get("title") for stream in container.streams.video]
        assert titles == ["COLOR", "DEPTH", "IR"]
        assert container.streams.video[1].metadata["K4A_DEPTH_MODE"] == "NFOV_2X2BINNED"
        assert container.metadata["K4A_START_OFFSET_NS"] == "1000000"
        packets = {title: [] for title in titles}
        for packet in container.demux():
            if packet.size:
                packets[packet.stream.metadata["title"]].append(bytes(packet))
    for title, key in (("COLOR", "color"), ("DEPTH", "depth"), ("IR", "ir")):
        assert packets[title] == [capture[key][1] for capture in read]


def test_k4arecorder_file_structure_reads_the_same(tmp_path):
    """Time-window clusters with several captures, CRC-32 elements and laced IMU groups."""
    rng = np.random.default_rng(10)
    frames = [images(rng) for _ in range(5)]

    def captures():
        return [dict(timestamp_us=5000 + i * PERIOD_US, color=c, depth=d,
                     imu=[(5000 + i * PERIOD_US + k * 8000, (0.0, 0.0, 9.8), (0.0, 0.0, 0.0))
                          for k in range(4)])
                for i, (c, d) in enumerate(frames)]

    plain = read_all(write(tmp_path / "a.mkv", layout(ir=False, imu=True), captures()))[1]
    shaped = read_all(write(tmp_path / "b.mkv", layout(ir=False, imu=True, crc32=True,
                                                       cluster_ns=100_000_000), captures()))[1]
    assert shaped == plain


def test_millisecond_timecodes(tmp_path):
    rng = np.random.default_rng(11)
    c, d = images(rng)
    path = write(tmp_path / "r.mkv", layout(ir=False, timecode_scale_ns=1_000_000),
                 [dict(timestamp_us=7_000 + i * PERIOD_US, color=c, depth=d) for i in range(3)])
    info, read = read_all(path)
    assert info.timecode_scale == 1_000_000
    # block times are whole milliseconds after the start offset
    assert [cap["depth"][0] for cap in read] == [7_000, 40_000, 73_000]
