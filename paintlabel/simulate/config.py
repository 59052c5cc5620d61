"""Settings of the simulate stage, checked before any simulation runs."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from paintlabel import workspace as workspace_paths
from paintlabel.config import check_bounds, setting
from paintlabel.errors import PaintlabelError
from paintlabel.k4a.modes import SUPPORTED_FPS
from paintlabel.workspace import DEFAULT_RECORDING
from sim_robot.cloth import MAX_VERTICES, MIN_VERTICES


def parse_color(text: str) -> tuple[int, int, int]:
    """``#RRGGBB`` or ``R,G,B`` (0-255) -> an RGB tuple."""
    value = text.strip()
    try:
        if value.startswith("#") and len(value) == 7:
            return tuple(int(value[i:i + 2], 16) for i in (1, 3, 5))  # type: ignore[return-value]
        parts = [int(p) for p in value.split(",")]
        if len(parts) == 3 and all(0 <= p <= 255 for p in parts):
            return tuple(parts)  # type: ignore[return-value]
    except ValueError:
        pass
    raise PaintlabelError(f"--cloth-color {text!r} is not '#RRGGBB' or 'R,G,B'")


@dataclass
class SimulateConfig:
    out: Path = DEFAULT_RECORDING
    seconds: float = setting(60.0, gt=0)
    fps: int = setting(5, gt=0)  # 5, 15 or 30: an Azure Kinect rate
    seed: int = 0
    paint: Literal["paper", "none"] = "paper"  # "none": the plain cloth of grasp evaluation
    cloth_size_m: float = setting(0.305, gt=0, flag="--cloth-size")
    cloth_color: str = "#ECECE8"
    vertices: int = setting(13, ge=MIN_VERTICES, le=MAX_VERTICES)
    ir: bool = False
    workers: int = setting(1, ge=1)
    overwrite: bool = False
    rrd: Path | None = None
    progress: bool = True
    # the recording is simulated in independent stretches of this length, each from a flat
    # cloth (the unit of parallel work); part of what the seed reproduces
    segment_seconds: float = setting(10.0, gt=0)
    # which simulated frames become captures: "all" (the cloth in every phase, lifted and
    # falling too, as a person handling it is filmed) or "on_table" (only frames where no
    # hand holds it and it lies on the table: what a robot sees before a grasp; the
    # recording's time then skips the rest, and more is simulated for the same captures)
    keep: Literal["all", "on_table"] = "all"

    @property
    def captures(self) -> int:
        return max(1, round(self.seconds * self.fps))

    @property
    def truth_path(self) -> Path:
        return Path(self.out).with_suffix(".truth.parquet")

    def out_in(self, workspace: Path, table: str | None = None) -> Path:
        """The recording's place in ``workspace``: ``recordings/sim.mkv`` (a pipeline table
        named other than ``simulate``: ``recordings/<table>.mkv``)."""
        return workspace_paths.recording_in(workspace, table or "sim")

    def validate(self) -> None:
        """One clear line for the first nonsense setting; nothing has been simulated yet."""
        check_bounds(self)
        if self.fps not in SUPPORTED_FPS:
            raise PaintlabelError(f"--fps {self.fps} is not an Azure Kinect rate (5, 15 or 30)")
        parse_color(self.cloth_color)
        problems = self.scene_config().validate()
        if problems:
            raise PaintlabelError(problems[0])
        out = Path(self.out)
        if out.suffix.lower() != ".mkv":
            raise PaintlabelError("the recording must be a .mkv file", out)
        for path in (out, self.truth_path):
            if path.exists() and not self.overwrite:
                raise PaintlabelError("exists (use --overwrite to replace it)", path)
            if path.is_dir():
                raise PaintlabelError("is a folder, not a file", path)
        parent = out.parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise PaintlabelError(f"cannot create the output folder ({exc.strerror})",
                                  parent) from None
        if not os.access(parent, os.W_OK):
            raise PaintlabelError("output folder is not writable", parent)

    def scene_config(self):
        from sim_robot.cloth import ClothConfig
        from sim_robot.config import SceneConfig
        from sim_robot.paint import Paint

        return SceneConfig(cloth=ClothConfig(side_m=self.cloth_size_m, vertices=self.vertices),
                           paint=Paint() if self.paint == "paper" else None,
                           cloth_rgb=parse_color(self.cloth_color))
