"""Settings of ``paintlabel predict``."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from paintlabel import workspace
from paintlabel.config import check_bounds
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

    def out_in(self, workspace_dir: Path, table: str | None = None) -> Path:
        """Its folder in a pipeline's workspace: ``predict`` (or the table's name)."""
        return workspace.predict_in(workspace_dir, table or "predict")

    def validate(self) -> None:
        for key, what in (("source", "INPUT argument"), ("out", "--out option")):
            if getattr(self, key) is None:
                raise PaintlabelError(f"no {key} given (the {what}, or {key!r} in the "
                                      "--config file)")
        check_bounds(self)
