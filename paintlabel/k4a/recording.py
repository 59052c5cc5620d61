"""Azure Kinect recordings (k4arecorder .mkv) read the way the SDK's playback reads them.

``open_recording(path)`` validates the file like ``k4a_playback_open`` (tracks found by tag
or name, modes, frame period, depth delay, start offset, calibration attachment) and
``K4ARecording.captures()`` yields captures in the SDK's order with the SDK's device
timestamps. Payloads are read on demand, so a recording of any length streams in constant
memory. Where the SDK would refuse a file that is still usable (no Info element, no depth
mode tag after a crash), paintlabel reads it and says so in ``info.warnings``.
"""

from __future__ import annotations

import struct
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from paintlabel.errors import RecordingError
from paintlabel.k4a import matroska_ids as ids
from paintlabel.k4a import modes
from paintlabel.k4a.mkv_metadata import Tag, TrackInfo
from paintlabel.k4a.mkv_reader import (
    RECORDING_HINT,
    BlockRef,
    Damage,
    MatroskaFile,
    open_matroska,
)
from paintlabel.k4a.pairing import pair_captures, sync_delays_ns

IMAGE_TRACKS = ("color", "depth", "ir")
# track key -> (track name, tag holding its uid); the SDK also accepts the legacy "DEPTH_IR"
_TRACK_LOOKUP = {
    "color": ("COLOR", "K4A_COLOR_TRACK"),
    "depth": ("DEPTH", "K4A_DEPTH_TRACK"),
    "ir": ("IR", "K4A_IR_TRACK"),
}
BITMAPINFOHEADER_SIZE = 40
NS_PER_S = 1_000_000_000


@dataclass(frozen=True)
class ImageTrack:
    key: str  # "color", "depth" or "ir"
    track: TrackInfo
    fourcc: str  # MJPG, NV12, YUY2, BGRA or b16g
    width: int
    height: int

    @property
    def frame_bytes(self) -> int | None:
        return modes.image_bytes(self.fourcc, self.width, self.height)


@dataclass(frozen=True)
class RecordingInfo:
    path: Path
    tracks: dict[str, ImageTrack]  # present image tracks by key
    color_format: str | None
    color_resolution: str | None
    color_mode: str
    depth_mode: str | None
    ir_mode: str | None
    fps: int
    frame_period_ns: int
    depth_delay_ns: int
    start_offset_ns: int
    wired_sync_mode: str
    device_serial: str | None
    file_tags: dict[str, str]
    track_tags: dict[str, dict[str, str]]
    attachment_tags: dict[str, str]
    calibration_raw: str | None
    timecode_scale: int
    warnings: list[str] = field(default_factory=list)

    @property
    def start_offset_us(self) -> int:
        # The SDK keeps the offset in a uint32 of microseconds (record_config).
        return (self.start_offset_ns // 1000) & 0xFFFFFFFF


@dataclass(frozen=True)
class ImageRef:
    key: str
    device_timestamp_us: int
    block: BlockRef


@dataclass(frozen=True)
class CaptureRef:
    index: int
    images: dict[str, ImageRef]

    @property
    def device_timestamp_us(self) -> int:
        """The earliest device timestamp of the capture's images."""
        return min(image.device_timestamp_us for image in self.images.values())


class K4ARecording:
    """An open recording. Use as a context manager; iterate ``captures()``."""

    def __init__(self, mkv: MatroskaFile, info: RecordingInfo):
        self._mkv = mkv
        self.info = info

    def __enter__(self) -> K4ARecording:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._mkv.close()

    @property
    def damage(self) -> Damage | None:
        """Set once iteration reaches damaged data (a truncated or corrupt recording)."""
        return self._mkv.damage

    def estimated_duration_s(self) -> float | None:
        """Seconds from the first to the last cluster (for progress bars; None if unknown)."""
        mkv = self._mkv
        if not mkv.clusters:
            return None
        first, last = mkv.cluster_timecode(0), mkv.cluster_timecode(len(mkv.clusters) - 1)
        if first is None or last is None or last < first:
            return None
        return (last - first) * mkv.timecode_scale / 1e9

    def read(self, image: ImageRef) -> bytes:
        return self._mkv.read(image.block.offset, image.block.size)

    def captures(self) -> Iterator[CaptureRef]:
        info = self.info
        by_number = {track.track.number: track for track in info.tracks.values()}
        keys = [key for key in IMAGE_TRACKS if key in info.tracks]
        delays = sync_delays_ns(info.depth_delay_ns, keys)
        offset_us = info.start_offset_us

        def triples():
            for block in self._mkv.iter_blocks():
                track = by_number.get(block.track_number)
                if track is None:
                    continue  # IMU and custom tracks are not part of captures
                if block.frame_count != 1:
                    raise RecordingError(
                        f"laced block in the {track.track.name} track at byte {block.offset} "
                        "(image tracks hold one frame per block)", info.path)
                ref = ImageRef(track.key, block.timestamp_ns // 1000 + offset_us, block)
                yield track.key, block.timestamp_ns + delays[track.key], ref

        for index, images in enumerate(pair_captures(triples(), keys, info.frame_period_ns)):
            yield CaptureRef(index, images)


def open_recording(path: str | Path) -> K4ARecording:
    mkv = open_matroska(path)
    try:
        info = _recording_info(mkv)
    except RecordingError:
        mkv.close()
        raise
    return K4ARecording(mkv, info)


def _recording_info(mkv: MatroskaFile) -> RecordingInfo:
    path = mkv.path
    warnings: list[str] = []
    if mkv.damage is not None and not mkv.clusters:
        raise RecordingError(f"recording holds no frames: {mkv.damage.reason}", path)
    if not mkv.tracks:
        raise RecordingError("Matroska file without tracks, not an Azure Kinect recording", path)
    if not mkv.has_info:
        warnings.append("no Info element (recording was not closed); assuming 1 µs timecodes")

    tags = {tag.name: tag for tag in reversed(mkv.tags)}  # first tag of a name wins, as the SDK
    tracks = {key: _find_track(mkv, tags, key) for key in IMAGE_TRACKS}
    if tracks["ir"] is None:
        tracks["ir"] = _track_by_name(mkv, "DEPTH_IR")
    if all(track is None for track in tracks.values()):
        raise RecordingError(f"no COLOR, DEPTH or IR track: not an Azure Kinect recording "
                             f"({RECORDING_HINT})", path)
    image_tracks = {key: _image_track(path, key, track)
                    for key, track in tracks.items() if track is not None}
    if not mkv.clusters:
        raise RecordingError("recording is empty (no clusters, no frames)", path)

    color = image_tracks.get("color")
    color_resolution = None
    if color is not None:
        color_resolution = modes.color_resolution_for_size(color.width, color.height)
        if color_resolution is None:
            warnings.append(f"color resolution {color.width}x{color.height} is not an Azure "
                            "Kinect mode; no color calibration")

    depth_mode = _depth_mode(path, tags, image_tracks, warnings)
    frame_period_ns = _frame_period(path, image_tracks)
    fps = NS_PER_S // frame_period_ns
    depth_delay_ns = _int_tag(path, tags, "K4A_DEPTH_DELAY_NS", 0)
    start_offset_ns = _int_tag(path, tags, "K4A_START_OFFSET_NS", 0)
    if start_offset_ns < 0:
        raise RecordingError(f"tag K4A_START_OFFSET_NS is negative ({start_offset_ns})", path)

    file_tags: dict[str, str] = {}
    track_tags: dict[str, dict[str, str]] = {}
    attachment_tags: dict[str, str] = {}
    names_by_uid = {track.uid: track.name for track in mkv.tracks}
    for tag in mkv.tags:
        if tag.target_type == "TRACK" and tag.track_uid:
            name = names_by_uid.get(tag.track_uid, str(tag.track_uid))
            track_tags.setdefault(name, {}).setdefault(tag.name, tag.value)
        elif tag.target_type == "ATTACHMENT":
            attachment_tags.setdefault(tag.name, tag.value)
        else:
            file_tags.setdefault(tag.name, tag.value)

    color_mode = "OFF"
    if color is not None:
        color_mode = _tag_value(tags, "K4A_COLOR_MODE") or (
            f"{color.fourcc}_{color_resolution}" if color_resolution else color.fourcc)
    ir_mode = None
    if "ir" in image_tracks:
        ir_mode = _tag_value(tags, "K4A_IR_MODE") or (
            "PASSIVE" if depth_mode == "PASSIVE_IR" else "ACTIVE")
    return RecordingInfo(
        path=path,
        tracks=image_tracks,
        color_format=color.fourcc if color else None,
        color_resolution=color_resolution,
        color_mode=color_mode,
        depth_mode=depth_mode,
        ir_mode=ir_mode,
        fps=fps,
        frame_period_ns=frame_period_ns,
        depth_delay_ns=depth_delay_ns,
        start_offset_ns=start_offset_ns,
        wired_sync_mode=_tag_value(tags, "K4A_WIRED_SYNC_MODE") or "STANDALONE",
        device_serial=_tag_value(tags, "K4A_DEVICE_SERIAL_NUMBER"),
        file_tags=file_tags,
        track_tags=track_tags,
        attachment_tags=attachment_tags,
        calibration_raw=_calibration_text(mkv, tags),
        timecode_scale=mkv.timecode_scale,
        warnings=warnings,
    )


def _tag_value(tags: dict[str, Tag], name: str) -> str | None:
    tag = tags.get(name)
    return None if tag is None else tag.value


def _int_tag(path: Path, tags: dict[str, Tag], name: str, default: int) -> int:
    value = _tag_value(tags, name)
    if value is None:
        return default
    try:
        return int(value.strip())
    except ValueError:
        raise RecordingError(f"tag {name} holds {value!r}, not an integer", path) from None


def _track_by_name(mkv: MatroskaFile, name: str) -> TrackInfo | None:
    # The SDK keeps tracks in a map keyed by name: the first track of a name wins.
    return next((track for track in mkv.tracks if track.name == name), None)


def _find_track(mkv: MatroskaFile, tags: dict[str, Tag], key: str) -> TrackInfo | None:
    name, tag_name = _TRACK_LOOKUP[key]
    uid = 0
    tag = tags.get(tag_name)
    if tag is not None:
        if tag.target_type == "TRACK":
            uid = tag.track_uid
        if uid == 0:
            try:
                uid = int(tag.value)
            except ValueError:
                uid = 0
    if uid:
        by_uid = next((track for track in mkv.tracks if track.uid == uid), None)
        if by_uid is not None:
            return by_uid
    return _track_by_name(mkv, name)


def _image_track(path: Path, key: str, track: TrackInfo) -> ImageTrack:
    label = track.name or key.upper()
    if track.track_type != ids.TRACK_TYPE_VIDEO:
        raise RecordingError(f"{label} track is not a video track", path)
    if track.codec_id != "V_MS/VFW/FOURCC":
        raise RecordingError(f"{label} track has codec {track.codec_id!r}, expected "
                             "V_MS/VFW/FOURCC", path)
    if len(track.codec_private) != BITMAPINFOHEADER_SIZE:
        raise RecordingError(f"{label} track has no 40-byte BITMAPINFOHEADER", path)
    _, width, height, _, _, compression = struct.unpack_from("<IiiHHI", track.codec_private)
    fourcc = modes.FOURCC_CODES.get(compression)
    if fourcc is None:
        code = compression.to_bytes(4, "little").decode("latin-1")
        raise RecordingError(f"{label} track has unsupported FOURCC {code!r}", path)
    if track.width <= 0 or track.height <= 0:
        raise RecordingError(f"{label} track has no pixel size", path)
    if key == "color" and fourcc == "b16g":
        raise RecordingError("COLOR track holds 16-bit depth data (b16g)", path)
    if key != "color" and fourcc not in ("b16g", "YUY2"):
        # YUY2 is how very old recordings labelled little-endian 16-bit depth
        raise RecordingError(f"{label} track has FOURCC {fourcc}, expected b16g", path)
    return ImageTrack(key, track, fourcc, track.width, track.height)


def _depth_mode(path: Path, tags: dict[str, Tag], tracks: dict[str, ImageTrack],
                warnings: list[str]) -> str | None:
    depth_like = tracks.get("depth") or tracks.get("ir")
    value = _tag_value(tags, "K4A_DEPTH_MODE")
    if value is None:
        if depth_like is None:
            return None
        size = (depth_like.width, depth_like.height)
        guesses = [mode for mode, info in modes.DEPTH_MODES.items() if info.output_size == size]
        if "depth" not in tracks and "PASSIVE_IR" in guesses:
            guesses = ["PASSIVE_IR"]
        if not guesses:
            raise RecordingError(f"no K4A_DEPTH_MODE tag and {size[0]}x{size[1]} is no depth "
                                 "mode", path)
        warnings.append(f"no K4A_DEPTH_MODE tag; {guesses[0]} inferred from the image size")
        return guesses[0]
    mode = modes.normalise_depth_mode(value)
    if mode is None:
        raise RecordingError(f"unsupported depth mode {value!r}", path)
    expected = modes.DEPTH_MODES[mode].output_size
    for key in ("depth", "ir"):
        track = tracks.get(key)
        if track is not None and (track.width, track.height) != expected:
            raise RecordingError(f"{track.track.name} track is {track.width}x{track.height}, "
                                 f"but depth mode {mode} is {expected[0]}x{expected[1]}", path)
    if mode == "PASSIVE_IR" and "depth" in tracks:
        raise RecordingError("depth mode PASSIVE_IR but the recording has a DEPTH track", path)
    return mode


def _frame_period(path: Path, tracks: dict[str, ImageTrack]) -> int:
    periods = {track.track.default_duration_ns for track in tracks.values()}
    if len(periods) != 1:
        detail = ", ".join(f"{t.track.name} {t.track.default_duration_ns} ns"
                           for t in tracks.values())
        raise RecordingError(f"track frame durations differ ({detail})", path)
    period = periods.pop()
    if period <= 0:
        raise RecordingError("video tracks have no DefaultDuration (frame rate unknown)", path)
    fps = NS_PER_S // period
    if fps not in modes.SUPPORTED_FPS:
        raise RecordingError(f"unsupported frame period {period} ns ({fps} fps); Azure Kinect "
                             "records at 5, 15 or 30 fps", path)
    return period


def _calibration_text(mkv: MatroskaFile, tags: dict[str, Tag]) -> str | None:
    attachment = None
    tag = tags.get("K4A_CALIBRATION_FILE")
    if tag is not None and tag.target_type == "ATTACHMENT":
        attachment = next((a for a in mkv.attachments if a.uid == tag.attachment_uid), None)
    if attachment is None:
        attachment = next((a for a in mkv.attachments if a.name == "calibration.json"), None)
    if attachment is None:
        return None
    # kept byte for byte; a trailing NUL (some firmware) is part of the text the SDK returns
    return attachment.data.decode("utf-8", errors="surrogateescape")
