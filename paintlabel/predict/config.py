"""Settings of ``paintlabel predict``."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from paintlabel.errors import PaintlabelError


@dataclass
class PredictConfig:
    # a run folder (paintlabel train) or a model folder (model.onnx + onnx.json); None: the
    # model shipped in paintlabel (paintlabel.models.default_model)
    model: Path | None = None
    source: Path | None = None  # frames or labels folder, .mkv recording or depth PNG; required
    out: Path | None = None  # folder for maps, grasps, overlays; required
    device: Literal["cpu", "cuda"] = "cpu"
    overwrite: bool = False
    rrd: Path | None = None
    progress: bool = True

    def validate(self) -> None:
        for key, what in (("source", "INPUT argument"), ("out", "--out option")):
            if getattr(self, key) is None:
                raise PaintlabelError(f"no {key} given (the {what}, or {key!r} in the "
                                      "--config file)")
        if self.device not in ("cpu", "cuda"):
            raise PaintlabelError(f"--device must be cpu or cuda (got {self.device!r})")
