"""The label stage's inputs: ``frames/2`` (or older ``frames/1``) folders, checked before any
frame is labelled, and the paint thresholds they are labelled with."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pyarrow.parquet as pq

from paintlabel.calibration import parse_calibration
from paintlabel.errors import CalibrationError, PaintlabelError, SchemaError
from paintlabel.io.hashing import BackgroundSha256
from paintlabel.label.capture import RecordingFacts
from paintlabel.label.paint_file import (
    BUILTIN_PAINTS,
    PaintThresholds,
    load_paint,
    recording_paint,
)
from schemas.frames import frames_shards

# what labelling reads of a frames row (IR is never needed)
FRAME_COLUMNS = ["recording", "capture_index", "depth_timestamp_us", "color", "depth"]


@dataclass
class FrameSource:
    directory: Path
    shards: list[Path]
    metadata: dict  # the frames 'paintlabel' metadata (frames/1: paint, camera_pose None)
    facts: RecordingFacts
    rows: int

    @property
    def recording(self) -> str:
        return self.facts.recording

    @property
    def start_us(self) -> int:
        """Device time of the recording's start: split blocks count from here."""
        return int(self.metadata.get("start_offset_ns") or 0) // 1000

    @property
    def camera_pose(self) -> list[list[float]] | None:
        """The depth camera's pose in the world (4 x 4 camera -> world, metres), if known."""
        return self.metadata.get("camera_pose")


def expand_inputs(paths: list[Path]) -> list[Path]:
    """Each path is a frames folder, or a folder of them (``<workspace>/frames``)."""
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


def open_sources(paths: list[Path], thresholds: PaintThresholds | None = None
                 ) -> list[FrameSource]:
    """The frames folders, checked; labelled with ``thresholds``, or with None, with
    :func:`choose_paint`'s choice (every source's ``facts.thresholds`` is the one used)."""
    if not paths:
        raise PaintlabelError("no frames folder given")
    opened: list[tuple[Path, list[Path], dict]] = []
    seen: dict[str, Path] = {}
    for directory in expand_inputs(paths):
        _check_input(directory)
        shards, metadata = frames_shards(directory)
        recording = _recording(directory, metadata)
        if recording in seen:
            raise PaintlabelError(
                f"recording {recording!r} is also in {seen[recording]} (give each "
                "recording once; rename with extract --name)", directory)
        seen[recording] = directory
        opened.append((directory, shards, metadata))
    if thresholds is None:
        thresholds = choose_paint([(directory, metadata) for directory, _, metadata in opened])
    sources: list[FrameSource] = []
    for directory, shards, metadata in opened:
        facts = _facts(directory, metadata, thresholds)
        rows = sum(pq.ParquetFile(shard).metadata.num_rows for shard in shards)
        sources.append(FrameSource(directory, shards, metadata, facts, rows))
    return sources


def choose_paint(recordings: list[tuple[Path, dict]]) -> PaintThresholds:
    """The thresholds when no paint file is given: the recordings' own when every one carries
    the same (a simulated recording carries the file tuned for the simulator), the authors'
    when none carries one; PaintlabelError when they disagree."""
    carried = {directory: metadata.get("paint") or None for directory, metadata in recordings}
    texts = set(carried.values())
    if texts == {None}:
        return load_paint(None)
    if len(texts) > 1:
        raise PaintlabelError(f"the recordings do not carry the same paint file: "
                              f"{_paint_disagreement(carried)}; label them separately or give "
                              f"--paint ({', '.join(BUILTIN_PAINTS)} or a TOML file)")
    text = texts.pop()
    directory = next(iter(carried))
    try:
        return recording_paint(text)
    except PaintlabelError as exc:
        raise PaintlabelError(f"the recording's own paint file is unusable ({exc}); give "
                              "--paint", directory) from None


def _paint_disagreement(carried: dict[Path, str | None]) -> str:
    """How the recordings' paint files differ, as a plain clause: "1 of the 2 recordings
    carries a paint file and 1 carries none", "the 2 recordings carry 2 different paint
    files"."""
    total = len(carried)
    with_paint = sum(text is not None for text in carried.values())
    different = len({text for text in carried.values() if text is not None})
    without = total - with_paint
    if without == 0:
        return f"the {total} recordings carry {different} different paint files"
    verb = "carries" if with_paint == 1 else "carry"
    kinds = f", {different} different ones," if different > 1 else ""
    return (f"{with_paint} of the {total} recordings {verb} a paint file{kinds} and {without} "
            f"{'carries' if without == 1 else 'carry'} none")


def _check_input(path: Path) -> None:
    """A path given to label that is no frames folder, said with what is one and what makes
    it (before the contract's own checks of a folder's shards)."""
    makes = "label takes the folders that `paintlabel extract REC.mkv` writes"
    if not path.exists():
        raise PaintlabelError(f"no such folder ({makes})", path)
    if path.is_file():
        if path.suffix.lower() == ".mkv":
            raise PaintlabelError(f"a recording, not a frames/2 folder: run `paintlabel "
                                  f"extract {path}` first and label the folder it writes", path)
        if path.suffix.lower() == ".parquet":
            raise PaintlabelError(f"a Parquet file, not a frames/2 folder: give the folder "
                                  f"it is in ({makes})", path)
        raise PaintlabelError(f"a file, not a frames/2 folder ({makes})", path)
    elif not any(path.glob("*.parquet")):
        raise PaintlabelError(f"not a frames/2 folder: no .parquet files in it ({makes})", path)


def _recording(directory: Path, metadata: dict) -> str:
    recording = metadata.get("recording")
    if not isinstance(recording, str) or not recording:
        raise SchemaError(f"{metadata.get('schema')} metadata has no recording name", directory)
    return recording


def _facts(directory: Path, metadata: dict, thresholds: PaintThresholds) -> RecordingFacts:
    recording = _recording(directory, metadata)
    calibration = metadata.get("calibration")
    depth_mode = metadata.get("depth_mode")
    color_mode = metadata.get("color_mode")
    if not calibration:
        raise SchemaError(f"{metadata.get('schema')} metadata has no calibration: cannot "
                          "register color to depth", directory)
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
