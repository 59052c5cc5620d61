"""The label stage's inputs: ``frames/1`` folders, checked before any frame is labelled."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pyarrow.parquet as pq

from paintlabel.calibration import parse_calibration
from paintlabel.errors import CalibrationError, PaintlabelError, SchemaError
from paintlabel.io.hashing import BackgroundSha256
from paintlabel.label.capture import RecordingFacts
from paintlabel.label.paint_file import PaintThresholds
from schemas.frames import FRAMES_V1
from schemas.parquet import contract_shards

# what labelling reads of a frames/1 row (IR is never needed)
FRAME_COLUMNS = ["recording", "capture_index", "depth_timestamp_us", "color", "depth"]


@dataclass
class FrameSource:
    directory: Path
    shards: list[Path]
    metadata: dict  # the frames/1 'paintlabel' metadata
    facts: RecordingFacts
    rows: int

    @property
    def recording(self) -> str:
        return self.facts.recording

    @property
    def start_us(self) -> int:
        """Device time of the recording's start: split blocks count from here."""
        return int(self.metadata.get("start_offset_ns") or 0) // 1000


def expand_inputs(paths: list[Path]) -> list[Path]:
    """Each path is a frames/1 folder, or a folder of them (``<workspace>/frames``)."""
    folders: list[Path] = []
    for path in paths:
        path = Path(path)
        if path.is_dir() and not any(path.glob("*.parquet")):
            children = sorted(child for child in path.iterdir()
                              if child.is_dir() and any(child.glob("*.parquet")))
            if children:
                folders.extend(children)
                continue
        folders.append(path)
    return folders


def open_sources(paths: list[Path], thresholds: PaintThresholds) -> list[FrameSource]:
    if not paths:
        raise PaintlabelError("no frames folder given")
    sources: list[FrameSource] = []
    seen: dict[str, Path] = {}
    for directory in expand_inputs(paths):
        shards, metadata = contract_shards(directory, FRAMES_V1)
        facts = _facts(directory, metadata, thresholds)
        if facts.recording in seen:
            raise PaintlabelError(
                f"recording {facts.recording!r} is also in {seen[facts.recording]} (give each "
                "recording once; rename with extract --name)", directory)
        seen[facts.recording] = directory
        rows = sum(pq.ParquetFile(shard).metadata.num_rows for shard in shards)
        sources.append(FrameSource(directory, shards, metadata, facts, rows))
    return sources


def _facts(directory: Path, metadata: dict, thresholds: PaintThresholds) -> RecordingFacts:
    recording = metadata.get("recording")
    calibration = metadata.get("calibration")
    depth_mode = metadata.get("depth_mode")
    color_mode = metadata.get("color_mode")
    if not isinstance(recording, str) or not recording:
        raise SchemaError("frames/1 metadata has no recording name", directory)
    if not calibration:
        raise SchemaError("frames/1 metadata has no calibration: cannot register color to "
                          "depth", directory)
    if not depth_mode or depth_mode in ("OFF", "PASSIVE_IR"):
        raise SchemaError(f"recording has no depth (depth mode {depth_mode})", directory)
    if not color_mode or color_mode == "OFF":
        raise SchemaError("recording has no color camera: nothing to label from", directory)
    try:
        parse_calibration(calibration, depth_mode, color_mode, directory)
    except CalibrationError as exc:
        raise SchemaError(f"calibration in the frames metadata is unusable: {exc}",
                          directory) from None
    return RecordingFacts(recording, calibration, depth_mode, color_mode, thresholds)


def shard_hashes(sources: list[FrameSource]) -> BackgroundSha256:
    """SHA-256 of every input shard, for the dataset card's provenance, hashed while
    labelling runs."""
    return BackgroundSha256([shard for source in sources for shard in source.shards])
