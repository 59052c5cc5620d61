"""The extract stage: read captures in the SDK's order, encode them, write ``frames/2``."""

from __future__ import annotations

import json
import time
from collections import deque
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from tqdm import tqdm

from paintlabel import __version__
from paintlabel.calibration import DeviceCalibration, parse_calibration
from paintlabel.errors import CalibrationError, PaintlabelError, RecordingError
from paintlabel.extract.config import ExtractConfig
from paintlabel.extract.encode import EncodedCapture, RawCapture, TrackFormat, encode_capture
from paintlabel.io.atomic import atomic_output_dir, check_output_dir
from paintlabel.io.hashing import BackgroundSha256
from paintlabel.k4a.recording import CaptureRef, K4ARecording, RecordingInfo, open_recording
from schemas.frames import (
    CAMERA_POSE_TAG,
    FRAMES,
    PAINT_TAG,
    RECORDING_JSON,
    FrameMetadata,
    parse_camera_pose,
)
from schemas.parquet import ShardWriter


@dataclass
class ExtractSummary:
    out: Path
    recording: str
    captures_seen: int = 0
    captures_written: int = 0
    missing: dict[str, int] = field(default_factory=dict)  # track -> captures without it
    corrupt: dict[str, int] = field(default_factory=dict)  # track -> malformed payloads
    bytes_lost: int = 0  # truncated / corrupt tail of the recording
    seconds: float = 0.0
    shards: list[Path] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    def line(self) -> str:
        rate = self.captures_written / self.seconds if self.seconds > 0 else 0.0
        missing = ", ".join(f"{count} without {key}" for key, count in self.missing.items()
                            if count) or "none dropped"
        return (f"extracted {self.captures_written} captures of {self.recording} to {self.out} "
                f"({missing}) in {self.seconds:.1f} s ({rate:.0f} captures/s)")


class _FileHash:
    """SHA-256 of the source, computed alongside the extraction."""

    def __init__(self, path: Path):
        self._path = Path(path)
        self._hash = BackgroundSha256([self._path])

    def hexdigest(self) -> str:
        digest = self._hash.result()[self._path]
        if isinstance(digest, OSError):
            raise PaintlabelError(f"cannot read the recording ({digest.strerror})")
        return digest


def extract(config: ExtractConfig) -> ExtractSummary:
    """Run the stage; raises PaintlabelError (one line) for bad input or output."""
    config.validate()
    name = config.recording_name
    out = config.out_dir
    check_output_dir(out, config.overwrite)
    started = time.perf_counter()
    with open_recording(config.recording) as recording:
        keys = _selected_tracks(recording, config)
        calibration = _check_calibration(recording.info)
        source_hash = _FileHash(Path(config.recording))
        summary = ExtractSummary(out=out, recording=name,
                                 missing=dict.fromkeys(keys, 0), corrupt=dict.fromkeys(keys, 0))
        summary.warnings.extend(f"{config.recording}: {w}" for w in recording.info.warnings)
        paint, camera_pose = _carried(recording.info, summary, config.recording)
        metadata = _metadata(recording, config, name, source_hash, paint, camera_pose)
        with atomic_output_dir(out, config.overwrite) as staging:
            writer = ShardWriter(
                staging, "frames", lambda: FRAMES.schema(metadata().to_dict()),
                max_shard_bytes=config.max_shard_bytes, row_group_rows=config.row_group_rows,
                statistics_columns=["recording", "capture_index", "color_timestamp_us",
                                    "depth_timestamp_us"])
            _run(recording, config, keys, name, writer, summary, (calibration, camera_pose))
            summary.shards = [out / path.name for path in writer.close()]
            document = {**metadata().to_dict(), "schema": FRAMES.id,
                        "captures": summary.captures_written,
                        "captures_in_recording": summary.captures_seen,
                        "missing": summary.missing, "corrupt": summary.corrupt,
                        "bytes_lost": summary.bytes_lost,
                        "shards": [path.name for path in summary.shards]}
            # in a dot folder: readers of the folder's Parquet (pyarrow, datasets) skip it
            (staging / RECORDING_JSON).parent.mkdir()
            (staging / RECORDING_JSON).write_text(json.dumps(document, indent=2) + "\n")
    summary.seconds = time.perf_counter() - started
    return summary


def _check_calibration(info: RecordingInfo) -> DeviceCalibration:
    """Every later stage needs the calibration: refuse a recording whose is missing or broken
    now, not after an hour of labelling."""
    if info.calibration_raw is None:
        raise RecordingError("recording has no calibration.json attachment", info.path)
    try:
        return parse_calibration(info.calibration_raw, info.depth_mode or "NFOV_UNBINNED",
                                 info.color_resolution)
    except CalibrationError as exc:
        raise RecordingError(f"calibration.json attachment is unusable: {exc}",
                             info.path) from None


def _selected_tracks(recording: K4ARecording, config: ExtractConfig) -> list[str]:
    present = recording.info.tracks
    keys = [key for key in ("color", "depth") if key in present]
    if config.ir and "ir" in present:
        keys.append("ir")
    if not keys:
        hint = " (it has an IR track: pass --ir)" if "ir" in present else ""
        raise RecordingError(f"no COLOR or DEPTH track to extract{hint}", config.recording)
    return keys


def _metadata(recording: K4ARecording, config: ExtractConfig, name: str,
              source_hash: _FileHash, paint: str | None, camera_pose: list | None):
    info = recording.info
    cached: list[FrameMetadata] = []

    def build() -> FrameMetadata:
        if not cached:
            cached.append(FrameMetadata(
                recording=name, calibration=info.calibration_raw, depth_mode=info.depth_mode,
                color_mode=info.color_mode, color_format=info.color_format,
                ir_mode=info.ir_mode, fps=info.fps, start_offset_ns=info.start_offset_ns,
                depth_delay_ns=info.depth_delay_ns, device_serial=info.device_serial,
                source_sha256=source_hash.hexdigest(), source_name=Path(config.recording).name,
                paintlabel_version=__version__, tags=info.file_tags,
                track_tags=info.track_tags, attachment_tags=info.attachment_tags,
                extract={"every": config.every, "start_s": config.start_s,
                         "end_s": config.end_s, "ir": config.ir},
                paint=paint, camera_pose=camera_pose))
        return cached[0]

    return build


def _carried(info: RecordingInfo, summary: ExtractSummary, path) -> tuple[str | None, list | None]:
    """What a recording carries for the later stages in its file-level tags: the paint file
    that labels it and the depth camera's pose in the world. A malformed pose is left out with
    a warning (the frames are still good); the paint text is checked when it is used."""
    paint = info.file_tags.get(PAINT_TAG) or None
    try:
        pose = parse_camera_pose(info.file_tags.get(CAMERA_POSE_TAG))
    except ValueError as exc:
        summary.warnings.append(f"{path}: tag {CAMERA_POSE_TAG} is unusable ({exc}): the "
                                "camera pose is left out")
        pose = None
    return paint, pose


def _selected_captures(recording: K4ARecording, config: ExtractConfig,
                       summary: ExtractSummary) -> Iterator[CaptureRef]:
    """Captures inside --start/--end, every N-th; a capture cut by truncation is dropped."""
    offset_us = recording.info.start_offset_us
    kept = 0
    for capture in _complete_at_damage(recording):
        summary.captures_seen += 1
        seconds = (capture.device_timestamp_us - offset_us) / 1e6
        if config.start_s is not None and seconds < config.start_s:
            continue
        if config.end_s is not None and seconds >= config.end_s:
            break
        if kept % config.every == 0:
            yield capture
        kept += 1


def _complete_at_damage(recording: K4ARecording) -> Iterator[CaptureRef]:
    """Hold one capture back: at a truncation the last one may lack the image that was cut."""
    present = set(recording.info.tracks)
    held: CaptureRef | None = None
    for capture in recording.captures():
        if held is not None:
            yield held
        held = capture
    if held is not None:
        if recording.damage is not None and set(held.images) != present:
            return
        yield held


def _run(recording: K4ARecording, config: ExtractConfig, keys: list[str], name: str,
         writer: ShardWriter, summary: ExtractSummary, cameras: tuple) -> None:
    """``cameras``: (calibration, depth camera pose or None), for the Rerun recording."""
    info = recording.info
    formats = {key: TrackFormat(track.fourcc, track.width, track.height)
               for key, track in info.tracks.items()}
    rerun = None
    if config.rrd is not None:
        from paintlabel.extract.rerun_frames import FramesRerun

        rerun = FramesRerun(config.rrd, name, *cameras)

    def raw_captures() -> Iterator[RawCapture]:
        for capture in _selected_captures(recording, config, summary):
            images = {key: (image.device_timestamp_us, recording.read(image))
                      for key, image in capture.images.items() if key in keys}
            for key in keys:
                if key not in images:
                    summary.missing[key] += 1
            if images:
                yield RawCapture(name, capture.index, images)

    bar = tqdm(desc=f"extract {name}", unit="capture", disable=not config.progress,
               leave=False, total=_expected_captures(recording, config))
    try:
        for encoded in _encode_all(raw_captures(), formats, config.workers, rerun is not None):
            for key in encoded.corrupt:
                summary.corrupt[key] += 1
            writer.write(encoded.row, encoded.nbytes)
            summary.captures_written += 1
            if rerun is not None:
                _log_capture(rerun, encoded, info.color_format)
            bar.update()
        if not bar.disable and bar.total != bar.n:  # the timecodes' estimate was off
            bar.total = bar.n
            bar.refresh()
    finally:
        bar.close()
        if rerun is not None:
            rerun.close()
    damage = recording.damage
    if damage is not None:
        summary.bytes_lost = damage.lost_bytes
        summary.warnings.append(
            f"{config.recording}: {damage.reason} at byte {damage.at_byte}: {damage.lost_bytes} "
            f"bytes cut; kept the {summary.captures_written} complete captures before it")
    if summary.captures_written == 0 and summary.captures_seen > 0:
        summary.warnings.append(f"{config.recording}: no capture falls inside --start/--end "
                                f"({summary.captures_seen} captures read)")
    for key, count in summary.corrupt.items():
        if count:
            summary.warnings.append(f"{config.recording}: {count} malformed {key} frames left "
                                    "out")


def _expected_captures(recording: K4ARecording, config: ExtractConfig) -> int | None:
    duration = recording.estimated_duration_s()
    if duration is None:
        return None
    end = duration if config.end_s is None else min(config.end_s, duration)
    span = max(end - (config.start_s or 0.0), 0.0)
    return round(span * recording.info.fps) // config.every + 1


def _encode_all(raws: Iterator[RawCapture], formats: dict[str, TrackFormat], workers: int,
                keep_depth: bool) -> Iterator[EncodedCapture]:
    """Encode in order; with several workers, a bounded window of captures in flight."""
    if workers == 1:
        for raw in raws:
            yield encode_capture(raw, formats, keep_depth)
        return
    with ThreadPoolExecutor(max_workers=workers, thread_name_prefix="extract") as pool:
        window: deque = deque()
        for raw in raws:
            window.append(pool.submit(encode_capture, raw, formats, keep_depth))
            if len(window) >= 2 * workers:
                yield window.popleft().result()
        while window:
            yield window.popleft().result()


def _log_capture(rerun, encoded: EncodedCapture, color_format: str | None) -> None:
    row = encoded.row
    color = None if row["color"] is None else row["color"]["bytes"]
    rerun.capture(row["capture_index"], row["depth_timestamp_us"] or row["color_timestamp_us"],
                  color, "image/jpeg" if color_format == "MJPG" else "image/png",
                  encoded.depth)


# the stage protocol (paintlabel/stages.py): every stage is run(config) -> summary
run = extract
