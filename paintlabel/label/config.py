"""Settings of the label stage."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from paintlabel.errors import PaintlabelError
from paintlabel.label.splits import SplitRule
from schemas.parquet import DEFAULT_ROW_GROUP_ROWS, DEFAULT_SHARD_BYTES

ENGINES = ("local", "ray")


@dataclass
class LabelConfig:
    frames: list[Path] = field(default_factory=list)  # frames/1 folders (or folders of them)
    out: Path | None = None  # default: <workspace>/labels (paintlabel.workspace)
    paint: str | Path | None = None  # a built-in name ("authors", "sim") or a TOML file
    split: SplitRule = field(default_factory=SplitRule)
    workers: int = 1
    engine: str = "local"
    preview: int = 0  # > 0: write this many overlay PNGs instead of the dataset
    overwrite: bool = False
    rrd: Path | None = None
    name: str | None = None  # dataset name on the card; default the output folder's name
    max_shard_bytes: int = DEFAULT_SHARD_BYTES
    row_group_rows: int = DEFAULT_ROW_GROUP_ROWS
    progress: bool = True

    def validate(self) -> None:
        self.split.validate()
        if self.workers < 1:
            raise PaintlabelError(f"--workers must be at least 1 (got {self.workers})")
        if self.engine not in ENGINES:
            raise PaintlabelError(f"--engine must be one of {', '.join(ENGINES)} "
                                  f"(got {self.engine!r})")
        if self.preview < 0:
            raise PaintlabelError(f"--preview must not be negative (got {self.preview})")
