"""A writer for Matroska files in the k4arecorder layout.

FFmpeg cannot write the ``b16g`` depth tracks of Azure Kinect recordings, so paintlabel
writes them itself: EBML header, a Segment whose SeekHead, Info and Tags live in space
reserved up front and are filled in on ``close()`` (as the SDK's recorder does, since the
start offset is only known after the first frame), Tracks with BITMAPINFOHEADERs, the
calibration attachment, one cluster per capture, and Cues. Output is deterministic: UIDs
come from ``uid_seed`` and no wall-clock date is written.
"""

from __future__ import annotations

import os
import random
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from paintlabel import __version__
from paintlabel.k4a import color_formats, modes
from paintlabel.k4a import matroska_ids as ids
from paintlabel.k4a.ebml import (
    element,
    encode_id,
    encode_size,
    float_element,
    string_element,
    uint_element,
    void_element,
)

TIMECODE_SCALE_NS = 1000  # k4arecorder's: timecodes in microseconds
SEEK_HEAD_RESERVE = 256
INFO_RESERVE = 256
CUE_GAP_US = 1_000_000
IMU_SAMPLE = struct.Struct("<Q3fQ3f")  # acc timestamp ns, acc xyz, gyro timestamp ns, gyro xyz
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
class _Track:
    key: str
    number: int
    uid: int
    name: str
    fourcc: str | None
    width: int = 0
    height: int = 0


class K4ARecordingWriter:
    """Write captures into a new k4arecorder-style ``.mkv``; use as a context manager."""

    def __init__(self, path: str | Path, layout: RecordingLayout):
        layout.validate()
        self.path = Path(path)
        self.layout = layout
        self._rng = random.Random(layout.uid_seed)
        self._tracks = self._make_tracks()
        self._file = open(self.path, "wb")  # noqa: SIM115 - closed in close()
        self._start_offset_ns: int | None = None
        self._last_timestamp_ns = 0
        self._pending: list[tuple[int, int, bytes]] = []  # blocks of the open time window
        self._cues: list[tuple[int, int, int]] = []  # (time, track number, cluster position)
        self._last_cue: int | None = None
        self._attachment_uid = self._new_uid()
        self._write_header()

    # -- public --------------------------------------------------------------------------
    def has_track(self, key: str) -> bool:
        """Whether the layout gave this recording a ``color``/``depth``/``ir``/``imu`` track."""
        return key in self._tracks

    def write_capture(
        self,
        timestamp_us: int,
        color: np.ndarray | bytes | None = None,
        depth: np.ndarray | bytes | None = None,
        ir: np.ndarray | bytes | None = None,
        color_timestamp_us: int | None = None,
        imu: list[tuple[int, tuple[float, float, float], tuple[float, float, float]]] = (),
    ) -> None:
        """One capture at device time ``timestamp_us`` (the depth/IR exposure).

        Images are numpy arrays (BGR color, uint16 depth/IR) or payload bytes exactly as
        they should be stored. Color defaults to ``timestamp_us`` minus the depth delay, as
        the device timestamps it. Pass None to leave an image out (a dropped frame).
        """
        if color_timestamp_us is None:
            color_timestamp_us = timestamp_us - self.layout.depth_delay_ns // 1000
        blocks: list[tuple[int, int, bytes]] = []  # (device time ns, track number, payload)
        for key, image, ts_us in (("color", color, color_timestamp_us),
                                  ("depth", depth, timestamp_us), ("ir", ir, timestamp_us)):
            if image is None:
                continue
            track = self._tracks.get(key)
            if track is None:
                raise ValueError(f"this recording has no {key} track")
            blocks.append((ts_us * 1000, track.number, self._payload(track, image)))
        imu_track = self._tracks.get("imu")
        for sample_ts_us, acc, gyro in imu:
            if imu_track is None:
                raise ValueError("this recording has no IMU track")
            payload = IMU_SAMPLE.pack(sample_ts_us * 1000, *acc, sample_ts_us * 1000, *gyro)
            blocks.append((sample_ts_us * 1000, -imu_track.number, payload))  # < 0: IMU
        blocks.sort(key=lambda block: block[0])
        if self.layout.cluster_ns is None:
            if blocks:
                self._write_cluster(blocks)
            return
        for block in blocks:
            if self._pending and block[0] >= self._pending[0][0] + self.layout.cluster_ns:
                self._write_cluster(sorted(self._pending, key=lambda b: b[0]))
                self._pending = []
            self._pending.append(block)

    def close(self) -> None:
        if self._file.closed:
            return
        try:
            if self._pending:
                self._write_cluster(sorted(self._pending, key=lambda b: b[0]))
                self._pending = []
            self._finish()
        finally:
            self._file.close()

    def __enter__(self) -> K4ARecordingWriter:
        return self

    def __exit__(self, exc_type, *exc) -> None:
        self.close()
        if exc_type is not None:
            self.path.unlink(missing_ok=True)

    # -- layout --------------------------------------------------------------------------
    def _new_uid(self) -> int:
        return self._rng.getrandbits(60) | 1  # non-zero, like the SDK's 60-bit UIDs

    def _make_tracks(self) -> dict[str, _Track]:
        layout = self.layout
        tracks: dict[str, _Track] = {}

        def add(key: str, name: str, fourcc: str | None, size: tuple[int, int] = (0, 0)):
            tracks[key] = _Track(key, len(tracks) + 1, self._new_uid(), name, fourcc, *size)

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

    def _payload(self, track: _Track, image: np.ndarray | bytes) -> bytes:
        if isinstance(image, bytes | bytearray | memoryview):
            return bytes(image)
        image = np.asarray(image)
        if track.key == "color":
            if image.shape[:2] != (track.height, track.width):
                raise ValueError(f"color image is {image.shape[1]}x{image.shape[0]}, track is "
                                 f"{track.width}x{track.height}")
            return color_formats.encode_color(image, track.fourcc)
        if image.shape != (track.height, track.width):
            raise ValueError(f"{track.key} image shape {image.shape} != track "
                             f"{(track.height, track.width)}")
        return color_formats.encode_depth(image, track.fourcc)

    def _track_entry(self, track: _Track) -> bytes:
        period_ns = NS_PER_S // self.layout.fps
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

    def _tags(self) -> bytes:
        layout = self.layout
        entries: list[tuple[str, str, str, int]] = []  # name, value, target type, uid

        def tag(name: str, value: str, target: str = "", uid: int = 0) -> None:
            entries.append((name, value, target, uid))

        color = self._tracks.get("color")
        if color is not None:
            height = modes.COLOR_RESOLUTIONS[layout.color_resolution].output_size[1]
            if layout.track_uid_tags:
                tag("K4A_COLOR_TRACK", str(color.uid), "TRACK", color.uid)
            tag("K4A_COLOR_MODE", f"{layout.color_format}_{height}P", "TRACK", color.uid)
        depth, ir = self._tracks.get("depth"), self._tracks.get("ir")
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
        imu = self._tracks.get("imu")
        if imu is not None:
            tag("K4A_IMU_TRACK", str(imu.uid), "TRACK", imu.uid)
            tag("K4A_IMU_MODE", "ON")
        if color is not None and layout.depth_mode is not None:
            tag("K4A_DEPTH_DELAY_NS", str(layout.depth_delay_ns))
        tag("K4A_WIRED_SYNC_MODE", layout.wired_sync_mode)
        if layout.device_serial is not None:
            tag("K4A_DEVICE_SERIAL_NUMBER", layout.device_serial)
        if layout.calibration is not None:
            tag("K4A_CALIBRATION_FILE", "calibration.json", "ATTACHMENT", self._attachment_uid)
        if self._start_offset_ns is not None:
            tag("K4A_START_OFFSET_NS", str(self._start_offset_ns))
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
        if self.layout.crc32:
            body = _crc32_element([body]) + body
        return element(ids.TAGS, body)

    # -- writing -------------------------------------------------------------------------
    def _segment_position(self) -> int:
        return self._file.tell() - self._segment_data_start

    def _write_header(self) -> None:
        ebml_header = element(ids.EBML, b"".join([
            uint_element(ids.EBML_VERSION, 1), uint_element(ids.EBML_READ_VERSION, 1),
            uint_element(ids.EBML_MAX_ID_LENGTH, 4), uint_element(ids.EBML_MAX_SIZE_LENGTH, 8),
            string_element(ids.DOC_TYPE, "matroska"), uint_element(ids.DOC_TYPE_VERSION, 2),
            uint_element(ids.DOC_TYPE_READ_VERSION, 2),
        ]))
        out = self._file
        out.write(ebml_header)
        self._segment_size_pos = out.tell() + 4
        # 8-byte size field, patched on close: recordings are large
        out.write(encode_id(ids.SEGMENT) + bytes([0x01]) + b"\xff" * 7)
        self._segment_data_start = out.tell()
        self._seek_head_pos = out.tell()
        out.write(void_element(SEEK_HEAD_RESERVE))
        self._info_pos = out.tell()
        out.write(void_element(INFO_RESERVE))
        self._tracks_pos = out.tell()
        out.write(element(ids.TRACKS, b"".join(self._track_entry(t)
                                               for t in self._tracks.values())))
        self._attachments_pos = None
        if self.layout.calibration is not None:
            self._attachments_pos = out.tell()
            attached = (string_element(ids.FILE_NAME, "calibration.json")
                        + string_element(ids.FILE_MIME_TYPE, "application/octet-stream")
                        + element(ids.FILE_DATA, self.layout.calibration.encode("utf-8"))
                        + uint_element(ids.FILE_UID, self._attachment_uid))
            out.write(element(ids.ATTACHMENTS, element(ids.ATTACHED_FILE, attached)))
        self._tags_pos = out.tell()
        # the start-offset tag is added on close; leave room for it and its 20 digits
        self._start_offset_ns = 10**19
        self._tags_reserve = len(self._tags()) + 256
        self._start_offset_ns = None
        out.write(void_element(self._tags_reserve))

    def _write_cluster(self, blocks: list[tuple[int, int, bytes]]) -> None:
        if self._start_offset_ns is None:
            self._start_offset_ns = blocks[0][0]
        first_ns = blocks[0][0]
        if first_ns < self._start_offset_ns:
            raise ValueError("capture is older than the start of the recording")
        if first_ns < self._last_timestamp_ns:
            raise ValueError("captures must be written in time order")
        # a block's timecode is an int16 offset from its cluster's; split when it overflows
        scale = self.layout.timecode_scale_ns
        groups: list[list[tuple[int, int, bytes]]] = [[]]
        for block in blocks:
            if groups[-1] and (block[0] - groups[-1][0][0]) // scale > 32767:
                groups.append([])
            groups[-1].append(block)
        for group in groups:
            self._write_one_cluster(group)
        self._last_timestamp_ns = blocks[-1][0]

    def _timecode(self, time_ns: int) -> int:
        return (time_ns - self._start_offset_ns) // self.layout.timecode_scale_ns

    def _write_one_cluster(self, blocks: list[tuple[int, int, bytes]]) -> None:
        cluster_tc = self._timecode(blocks[0][0])
        position = self._segment_position()
        parts = [uint_element(ids.CLUSTER_TIMECODE, cluster_tc)]
        index = 0
        while index < len(blocks):
            time_ns, number, payload = blocks[index]
            header = encode_size(abs(number)) + struct.pack(">h", self._timecode(time_ns)
                                                            - cluster_tc)
            if number > 0 and not self.layout.image_block_groups:  # SimpleBlock, key frame
                parts.append(encode_id(ids.SIMPLE_BLOCK) + encode_size(len(header) + 1
                             + len(payload)) + header + b"\x80" + payload)
                index += 1
                continue
            # a BlockGroup; consecutive IMU samples share one, with fixed-size lacing, as
            # k4arecorder writes them
            frames = [payload]
            index += 1
            while number < 0 and index < len(blocks) and blocks[index][1] == number:
                frames.append(blocks[index][2])
                index += 1
            if len(frames) > 1:
                body = header + b"\x04" + bytes([len(frames) - 1]) + b"".join(frames)
            else:
                body = header + b"\x00" + payload
            duration = self._timecode(blocks[index - 1][0]) - self._timecode(time_ns) + 1
            parts.append(element(ids.BLOCK_GROUP, element(ids.BLOCK, body)
                                 + uint_element(ids.BLOCK_DURATION, duration)))
        if self.layout.crc32:
            parts.insert(0, _crc32_element(parts))
        body_size = sum(len(part) for part in parts)
        self._file.write(encode_id(ids.CLUSTER) + encode_size(body_size))
        for part in parts:
            self._file.write(part)
        cue_gap = CUE_GAP_US * 1000 // self.layout.timecode_scale_ns
        if self._last_cue is None or cluster_tc >= self._last_cue + cue_gap:
            self._last_cue = cluster_tc
            self._cues.append((cluster_tc, abs(blocks[0][1]), position))

    def _finish(self) -> None:
        out = self._file
        cues_pos = None
        if self._cues:
            cues_pos = out.tell()
            points = b"".join(
                element(ids.CUE_POINT, uint_element(ids.CUE_TIME, time)
                        + element(ids.CUE_TRACK_POSITIONS, uint_element(ids.CUE_TRACK, track)
                                  + uint_element(ids.CUE_CLUSTER_POSITION, position)))
                for time, track, position in self._cues)
            out.write(element(ids.CUES, points))
        end = out.tell()

        duration = 0
        if self._start_offset_ns is not None:
            duration = self._timecode(self._last_timestamp_ns)
        info = element(ids.INFO, uint_element(ids.TIMECODE_SCALE, self.layout.timecode_scale_ns)
                       + string_element(ids.MUXING_APP, f"paintlabel-{__version__}")
                       + string_element(ids.WRITING_APP, f"paintlabel-{__version__}")
                       + float_element(ids.DURATION, float(duration))
                       + string_element(ids.TITLE, "Azure Kinect"))
        self._fill(self._info_pos, INFO_RESERVE, info)
        self._fill(self._tags_pos, self._tags_reserve, self._tags())

        seeks = [(ids.INFO, self._info_pos), (ids.TRACKS, self._tracks_pos)]
        if self._attachments_pos is not None:
            seeks.append((ids.ATTACHMENTS, self._attachments_pos))
        seeks.append((ids.TAGS, self._tags_pos))
        if cues_pos is not None:
            seeks.append((ids.CUES, cues_pos))
        seek_head = element(ids.SEEK_HEAD, b"".join(
            element(ids.SEEK, element(ids.SEEK_ID, encode_id(element_id))
                    + uint_element(ids.SEEK_POSITION, pos - self._segment_data_start))
            for element_id, pos in seeks))
        self._fill(self._seek_head_pos, SEEK_HEAD_RESERVE, seek_head)

        out.seek(self._segment_size_pos)
        out.write(encode_size(end - self._segment_data_start, 8))
        out.seek(end)
        out.flush()
        os.fsync(out.fileno())

    def _fill(self, position: int, reserved: int, content: bytes) -> None:
        """Write ``content`` into reserved space, padding the rest with a Void element."""
        gap = reserved - len(content)
        if gap != 0 and gap < 2:
            raise ValueError("reserved space too small")  # never: reserves carry slack
        end = self._file.tell()
        self._file.seek(position)
        self._file.write(content + (void_element(gap) if gap else b""))
        self._file.seek(end)


def _crc32_element(parts: list[bytes]) -> bytes:
    """EBML CRC-32 over the rest of the parent's data (IEEE CRC, stored little-endian)."""
    crc = 0
    for part in parts:
        crc = zlib.crc32(part, crc)
    return element(ids.CRC32, struct.pack("<I", crc))
