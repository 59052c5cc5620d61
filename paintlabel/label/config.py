"""Settings of the label stage."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from paintlabel import workspace
from paintlabel.config import check_bounds, require_ray, setting
from paintlabel.label.splits import SplitRule
from schemas.parquet import DEFAULT_ROW_GROUP_ROWS, DEFAULT_SHARD_BYTES


@dataclass
class LabelConfig:
    frames: list[Path] = field(default_factory=list)  # frames/1 folders (or folders of them)
    out: Path | None = None  # default: <workspace>/labels (paintlabel.workspace)
    # a built-in name ("authors", "sim") or a TOML file; None: the recordings' own paint
    # file (simulated recordings carry one), else the authors'
    paint: str | None = None
    split: SplitRule = field(default_factory=SplitRule)
    workers: int = setting(1, ge=1)
    engine: Literal["local", "ray"] = "local"
    preview: int = setting(0, ge=0)  # > 0: write this many overlay PNGs instead of the dataset
    overwrite: bool = False
    rrd: Path | None = None
    name: str | None = None  # dataset name on the card; default the output folder's name
    max_shard_bytes: int = setting(DEFAULT_SHARD_BYTES, ge=1)
    row_group_rows: int = setting(DEFAULT_ROW_GROUP_ROWS, ge=1)
    progress: bool = True

    def out_in(self, workspace_dir: Path, table: str | None = None) -> Path:
        """The dataset's place in a pipeline's workspace: ``labels`` (``labels-preview`` for
        a preview), whatever the table is called."""
        return workspace.labels_in(workspace_dir, preview=bool(self.preview))

    def validate(self) -> None:
        self.split.validate()
        check_bounds(self)
        if self.engine == "ray":  # found missing here, not after a progress bar or output
            require_ray("ray.data")
