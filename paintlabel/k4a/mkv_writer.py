"""A writer for Matroska files in the k4arecorder layout.

FFmpeg cannot write the ``b16g`` depth tracks of Azure Kinect recordings, so paintlabel
writes them itself: EBML header, a Segment whose SeekHead, Info and Tags live in space
reserved up front and are filled in on ``close()`` (as the SDK's recorder does, since the
start offset is only known after the first frame), Tracks with BITMAPINFOHEADERs, the
calibration attachment, clusters (one per capture, or k4arecorder's time windows), and
Cues. Output is deterministic: UIDs
come from ``uid_seed`` and no wall-clock date is written.
"""

from __future__ import annotations

import os
import random
import struct
from pathlib import Path

import numpy as np

from paintlabel import __version__
from paintlabel.k4a import color_formats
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
from paintlabel.k4a.mkv_layout import (
    RecordingLayout,
    TrackSpec,
    crc32_element,
    make_tracks,
    tags_element,
    track_entry,
)

__all__ = ["K4ARecordingWriter", "RecordingLayout"]

SEEK_HEAD_RESERVE = 256
INFO_RESERVE = 256
CUE_GAP_US = 1_000_000
IMU_SAMPLE = struct.Struct("<Q3fQ3f")  # acc timestamp ns, acc xyz, gyro timestamp ns, gyro xyz


class K4ARecordingWriter:
    """Write captures into a new k4arecorder-style ``.mkv``; use as a context manager."""

    def __init__(self, path: str | Path, layout: RecordingLayout):
        layout.validate()
        self.path = Path(path)
        self.layout = layout
        self._rng = random.Random(layout.uid_seed)
        self._tracks = make_tracks(layout, self._new_uid)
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

    def _payload(self, track: TrackSpec, image: np.ndarray | bytes) -> bytes:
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

    def _tags_element(self) -> bytes:
        return tags_element(self.layout, self._tracks, self._attachment_uid,
                            self._start_offset_ns)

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
        out.write(element(ids.TRACKS, b"".join(track_entry(t, self.layout.fps)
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
        self._tags_reserve = len(self._tags_element()) + 256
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
            parts.insert(0, crc32_element(parts))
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
        self._fill(self._tags_pos, self._tags_reserve, self._tags_element())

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
