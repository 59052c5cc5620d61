"""Settings of the extract stage."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from paintlabel.errors import PaintlabelError
from schemas.parquet import DEFAULT_ROW_GROUP_ROWS, DEFAULT_SHARD_BYTES


@dataclass
class ExtractConfig:
    recording: Path
    out: Path | None = None  # default: the workspace layout (paintlabel.workspace)
    name: str | None = None  # recording id; default the file stem
    every: int = 1  # keep every N-th capture (after --start/--end)
    start_s: float | None = None  # seconds from the start of the recording
    end_s: float | None = None
    ir: bool = False
    workers: int = 1
    overwrite: bool = False
    rrd: Path | None = None
    max_shard_bytes: int = DEFAULT_SHARD_BYTES
    row_group_rows: int = DEFAULT_ROW_GROUP_ROWS
    progress: bool = True

    def validate(self) -> None:
        if self.every < 1:
            raise PaintlabelError(f"--every must be at least 1 (got {self.every})")
        if self.workers < 1:
            raise PaintlabelError(f"--workers must be at least 1 (got {self.workers})")
        if self.start_s is not None and self.start_s < 0:
            raise PaintlabelError(f"--start must not be negative (got {self.start_s})")
        if self.end_s is not None and self.start_s is not None and self.end_s <= self.start_s:
            raise PaintlabelError(f"--end ({self.end_s}) must be after --start ({self.start_s})")
        if self.name is not None and (not self.name or "/" in self.name):
            raise PaintlabelError(f"--name must be a non-empty name without '/' ({self.name!r})")

    @property
    def recording_name(self) -> str:
        return self.name or Path(self.recording).stem
