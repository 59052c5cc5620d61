"""Settings of the extract stage."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from paintlabel import workspace
from paintlabel.config import check_bounds, setting
from paintlabel.errors import PaintlabelError
from schemas.parquet import DEFAULT_ROW_GROUP_ROWS, DEFAULT_SHARD_BYTES


@dataclass
class ExtractConfig:
    recording: Path | None = None  # required: the command's argument, or 'recording' in a file
    out: Path | None = None  # default: the workspace layout (paintlabel.workspace)
    name: str | None = None  # recording id; default the file stem
    every: int = setting(1, ge=1)  # keep every N-th capture (after --start/--end)
    start_s: float | None = setting(None, ge=0, flag="--start")  # s from the recording's start
    end_s: float | None = setting(None, ge=0, flag="--end")
    ir: bool = False
    workers: int = setting(1, ge=1)
    overwrite: bool = False
    rrd: Path | None = None
    max_shard_bytes: int = setting(DEFAULT_SHARD_BYTES, ge=1)
    row_group_rows: int = setting(DEFAULT_ROW_GROUP_ROWS, ge=1)
    progress: bool = True

    def validate(self) -> None:
        if self.recording is None:
            raise PaintlabelError("no recording given (the RECORDING argument, or 'recording' "
                                  "in the --config file)")
        check_bounds(self)
        if self.end_s is not None and self.start_s is not None and self.end_s <= self.start_s:
            raise PaintlabelError(f"--end ({self.end_s}) must be after --start ({self.start_s})")
        if self.name is not None and (not self.name or "/" in self.name):
            raise PaintlabelError(f"--name must be a non-empty name without '/' ({self.name!r})")

    @property
    def recording_name(self) -> str:
        return self.name or Path(self.recording).stem

    @property
    def out_dir(self) -> Path:
        """``out``, else ``<workspace>/frames/<name>`` of the recording's workspace."""
        if self.out is not None:
            return Path(self.out)
        return workspace.frames_dir(Path(self.recording), self.recording_name)

    def out_in(self, workspace_dir: Path, table: str | None = None) -> Path:
        """The frames' place in a pipeline's workspace: named after the recording id (the
        table's name does not matter: several extract tables read several recordings)."""
        if self.recording is None:
            raise PaintlabelError("extract has no recording: give 'recording' in its table "
                                  "(or --set), or add a simulate stage")
        return workspace.frames_in(workspace_dir, self.recording_name)
