"""Settings of ``paintlabel grasp``: one method on one labelled capture."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from paintlabel.config import check_bounds, setting
from paintlabel.errors import PaintlabelError
from paintlabel.grasp.registry import METHODS


@dataclass
class GraspConfig:
    dataset: Path | None = None  # a labels/1 dataset; required
    index: int = setting(0, ge=0)  # capture number within the split
    split: Literal["train", "validation", "test"] = "test"
    method: str = "ours"  # a name of paintlabel.grasp.METHODS
    task: Literal["edges", "corners"] = "edges"
    seed: int = 0  # of the methods that pick at random
    out: Path = Path("grasp.png")  # the figure, a PNG
    rrd: Path | None = None
    overwrite: bool = False  # replace an existing figure

    def validate(self) -> None:
        if self.dataset is None:
            raise PaintlabelError("no dataset given (the DATASET argument, or 'dataset' in "
                                  "the --config file)")
        check_bounds(self)
        out = Path(self.out)
        if out.is_dir():
            raise PaintlabelError("output path is a folder: --out names the figure, FILE.png",
                                  out)
        if out.suffix.lower() != ".png":
            raise PaintlabelError("--out writes the figure as a PNG: name it FILE.png", out)
        if out.exists() and not self.overwrite:
            raise PaintlabelError("exists (use --overwrite to replace it)", out)
        if self.method not in METHODS:
            raise PaintlabelError(f"unknown --method {self.method!r} (known: "
                                  f"{', '.join(METHODS)})")
        method = METHODS[self.method]
        if self.task not in method.tasks:
            # the Harris baselines find corners only; silently finding nothing would mislead
            raise PaintlabelError(f"--method {self.method} does {' and '.join(method.tasks)} "
                                  f"only: add --task {method.tasks[0]}")
