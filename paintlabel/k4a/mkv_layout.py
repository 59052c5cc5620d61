"""What a k4arecorder-layout file contains, as Matroska elements: the layout dataclass, its
tracks, their TrackEntries and the Tags. The writer (``mkv_writer``) puts them in a file."""

from __future__ import annotations

import struct
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field

from paintlabel.k4a import matroska_ids as ids
from paintlabel.k4a import modes
from paintlabel.k4a.ebml import element, string_element, uint_element

TIMECODE_SCALE_NS = 1000  # k4arecorder's: timecodes in microseconds
NS_PER_S = 1_000_000_000


@dataclass
class RecordingLayout:
    """What a recording contains: the k4arecorder device configuration, more or less."""

    color_format: str | None = "MJPG"  # MJPG, NV12, YUY2, BGRA; None = no color track
    color_resolution: str = "720P"
    depth_mode: str | None = "NFOV_UNBINNED"  # None = no depth; PASSIVE_IR = IR only
    ir: bool = True  # k4arecorder always records IR with depth
    fps: int = 30
    depth_delay_ns: int = 0  # K4A_DEPTH_DELAY_NS: depth captured this long after color
    calibration: str | None = None  # calibration.json text for the attachment
    device_serial: str | None = "000000000000"
    wired_sync_mode: str = "STANDALONE"
    imu: bool = False
    depth_fourcc: str = "b16g"  # "YUY2" writes the legacy little-endian variant
    track_uid_tags: bool = True  # K4A_COLOR_TRACK & co. (newer SDKs find tracks by these)
    image_block_groups: bool = False  # BlockGroups instead of SimpleBlocks (as remuxers write)
    # k4arecorder's own file structure, for tests that want a file shaped like the device's:
    # clusters spanning a time window (it uses 32 ms) instead of one per capture, CRC-32
    # elements in clusters and tags, and the 1 ms timecodes of its earliest versions
    cluster_ns: int | None = None
    crc32: bool = False
    timecode_scale_ns: int = TIMECODE_SCALE_NS
    extra_tags: dict[str, str] = field(default_factory=dict)
    uid_seed: int = 0

    def validate(self) -> None:
        if self.color_format is not None and self.color_format not in modes.COLOR_FORMATS:
            raise ValueError(f"unknown color format {self.color_format!r}")
        if self.color_format is not None and self.color_resolution not in modes.COLOR_RESOLUTIONS:
            raise ValueError(f"unknown color resolution {self.color_resolution!r}")
        if self.depth_mode is not None and self.depth_mode not in modes.DEPTH_MODES:
            raise ValueError(f"unknown depth mode {self.depth_mode!r}")
        if self.fps not in modes.SUPPORTED_FPS:
            raise ValueError(f"fps must be one of {modes.SUPPORTED_FPS}")
        if self.color_format is None and self.depth_mode is None:
            raise ValueError("a recording needs a color or a depth camera")
        if self.timecode_scale_ns not in (1000, 1_000_000):
            raise ValueError("timecode scale must be 1 µs or 1 ms")


@dataclass
class TrackSpec:
    key: str
    number: int
    uid: int
    name: str
    fourcc: str | None
    width: int = 0
    height: int = 0


def make_tracks(layout: RecordingLayout, new_uid: Callable[[], int]) -> dict[str, TrackSpec]:
    """Tracks in k4arecorder's order and numbering: COLOR, DEPTH, IR, IMU from 1."""
    tracks: dict[str, TrackSpec] = {}

    def add(key: str, name: str, fourcc: str | None, size: tuple[int, int] = (0, 0)):
        tracks[key] = TrackSpec(key, len(tracks) + 1, new_uid(), name, fourcc, *size)

    if layout.color_format is not None:
        add("color", "COLOR", layout.color_format,
            modes.COLOR_RESOLUTIONS[layout.color_resolution].output_size)
    if layout.depth_mode is not None:
        size = modes.DEPTH_MODES[layout.depth_mode].output_size
        if layout.depth_mode != "PASSIVE_IR":
            add("depth", "DEPTH", layout.depth_fourcc, size)
        if layout.ir or layout.depth_mode == "PASSIVE_IR":
            add("ir", "IR", layout.depth_fourcc, size)
    if layout.imu:
        add("imu", "IMU", None)
    return tracks


def track_entry(track: TrackSpec, fps: int) -> bytes:
    """A TrackEntry; video tracks carry the 40-byte BITMAPINFOHEADER k4arecorder writes."""
    period_ns = NS_PER_S // fps
    body = (uint_element(ids.TRACK_NUMBER, track.number)
            + uint_element(ids.TRACK_UID, track.uid))
    if track.key == "imu":
        body += (uint_element(ids.TRACK_TYPE, ids.TRACK_TYPE_SUBTITLE)
                 + string_element(ids.TRACK_NAME, track.name)
                 + string_element(ids.CODEC_ID, "S_K4A/IMU"))
        return element(ids.TRACK_ENTRY, body)
    bit_count = modes.BIT_COUNTS[track.fourcc]
    size_image = modes.image_bytes(track.fourcc, track.width, track.height) or 0
    bitmap = struct.pack("<IiiHHIIiiII", 40, track.width, track.height, 1, bit_count,
                         modes.FOURCC_BY_NAME[track.fourcc], size_image, 0, 0, 0, 0)
    video = (uint_element(ids.PIXEL_WIDTH, track.width)
             + uint_element(ids.PIXEL_HEIGHT, track.height))
    body += (uint_element(ids.TRACK_TYPE, ids.TRACK_TYPE_VIDEO)
             + string_element(ids.TRACK_NAME, track.name)
             + string_element(ids.CODEC_ID, "V_MS/VFW/FOURCC")
             + element(ids.CODEC_PRIVATE, bitmap)
             + uint_element(ids.DEFAULT_DURATION, period_ns)
             + element(ids.VIDEO, video))
    return element(ids.TRACK_ENTRY, body)


def tags_element(layout: RecordingLayout, tracks: dict[str, TrackSpec], attachment_uid: int,
                 start_offset_ns: int | None) -> bytes:
    """The Tags element with every tag k4arecorder writes (track tags target their UIDs)."""
    entries: list[tuple[str, str, str, int]] = []  # name, value, target type, uid

    def tag(name: str, value: str, target: str = "", uid: int = 0) -> None:
        entries.append((name, value, target, uid))

    color = tracks.get("color")
    if color is not None:
        height = modes.COLOR_RESOLUTIONS[layout.color_resolution].output_size[1]
        if layout.track_uid_tags:
            tag("K4A_COLOR_TRACK", str(color.uid), "TRACK", color.uid)
        tag("K4A_COLOR_MODE", f"{layout.color_format}_{height}P", "TRACK", color.uid)
    depth, ir = tracks.get("depth"), tracks.get("ir")
    if layout.depth_mode == "PASSIVE_IR":
        tag("K4A_DEPTH_MODE", layout.depth_mode)
    elif depth is not None:
        if layout.track_uid_tags:
            tag("K4A_DEPTH_TRACK", str(depth.uid), "TRACK", depth.uid)
        tag("K4A_DEPTH_MODE", layout.depth_mode, "TRACK", depth.uid)
    if ir is not None:
        if layout.track_uid_tags:
            tag("K4A_IR_TRACK", str(ir.uid), "TRACK", ir.uid)
        mode = "PASSIVE" if layout.depth_mode == "PASSIVE_IR" else "ACTIVE"
        tag("K4A_IR_MODE", mode, "TRACK", ir.uid)
    imu = tracks.get("imu")
    if imu is not None:
        tag("K4A_IMU_TRACK", str(imu.uid), "TRACK", imu.uid)
        tag("K4A_IMU_MODE", "ON")
    if color is not None and layout.depth_mode is not None:
        tag("K4A_DEPTH_DELAY_NS", str(layout.depth_delay_ns))
    tag("K4A_WIRED_SYNC_MODE", layout.wired_sync_mode)
    if layout.device_serial is not None:
        tag("K4A_DEVICE_SERIAL_NUMBER", layout.device_serial)
    if layout.calibration is not None:
        tag("K4A_CALIBRATION_FILE", "calibration.json", "ATTACHMENT", attachment_uid)
    if start_offset_ns is not None:
        tag("K4A_START_OFFSET_NS", str(start_offset_ns))
    for name, value in layout.extra_tags.items():
        tag(name, value)

    body = b""
    for name, value, target, uid in entries:
        targets = b""
        if target:
            uid_id = ids.TAG_TRACK_UID if target == "TRACK" else ids.TAG_ATTACHMENT_UID
            targets = (uint_element(ids.TARGET_TYPE_VALUE, 30 if target == "TRACK" else 50)
                       + string_element(ids.TARGET_TYPE, target) + uint_element(uid_id, uid))
        simple = (string_element(ids.TAG_NAME, name) + string_element(ids.TAG_STRING, value))
        body += element(ids.TAG, element(ids.TARGETS, targets)
                        + element(ids.SIMPLE_TAG, simple))
    if layout.crc32:
        body = crc32_element([body]) + body
    return element(ids.TAGS, body)


def crc32_element(parts: list[bytes]) -> bytes:
    """EBML CRC-32 over the rest of the parent's data (IEEE CRC, stored little-endian)."""
    crc = 0
    for part in parts:
        crc = zlib.crc32(part, crc)
    return element(ids.CRC32, struct.pack("<I", crc))
