"""Every grasp method by the paper's name, so ``eval-grasp --methods ours,canny-depth`` and
``paintlabel grasp --method`` can ask for them."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from paintlabel.grasp import baselines
from paintlabel.grasp.inputs import Observation
from paintlabel.grasp.ours import ours
from paintlabel.grasp.poses import SlideSettings, with_poses
from paintlabel.grasp.record import Grasp


@dataclass(frozen=True)
class Method:
    name: str
    run: Callable[..., Grasp]
    needs: tuple[str, ...]  # Observation fields it reads
    tasks: tuple[str, ...]  # "edges", "corners"
    paper_name: str
    description: str


METHODS: dict[str, Method] = {m.name: m for m in (
    Method("ours", ours, ("outer", "inner"), ("edges", "corners"), "Ours",
           "least directional uncertainty on the predicted outer edge (or corners)"),
    Method("canny-depth", baselines.canny_depth, ("depth_mm",), ("edges",), "Canny-Depth",
           "random Canny edge pixel of the depth image, depth-gradient direction"),
    Method("segment-edge", baselines.segment_edge, ("depth_mm", "camera"), ("edges",),
           "Segment-Edge", "random boundary pixel of what is off the RANSAC table plane"),
    Method("canny-color", baselines.canny_color, ("color",), ("edges",), "Canny-Color",
           "random Canny edge pixel of the color image, brightness-gradient direction"),
    Method("harris-depth", baselines.harris_depth, ("depth_mm",), ("corners",),
           "Harris-Depth", "strongest Harris corner of the depth image"),
    Method("harris-color", baselines.harris_color, ("color",), ("corners",), "Harris-Color",
           "strongest Harris corner of the color image"),
    Method("no-direction-prediction", baselines.no_direction_prediction, ("outer",),
           ("edges", "corners"), "No-Direction-Prediction",
           "ablation: random outer-edge pixel, direction to the edges' bounding-box centre"),
    Method("no-directional-uncertainty", baselines.no_directional_uncertainty,
           ("outer", "inner"), ("edges", "corners"), "No-Directional-Uncertainty",
           "ablation: random outer-edge pixel, our direction"),
)}


def method_names(spec: str) -> list[str]:
    """``"ours,canny-depth"`` (or ``"all"``) -> checked method names."""
    names = list(METHODS) if spec.strip() == "all" else [
        name.strip() for name in spec.split(",") if name.strip()]
    unknown = [name for name in names if name not in METHODS]
    if unknown or not names:
        raise ValueError(f"unknown grasp method {', '.join(unknown) or spec!r} (known: "
                         f"{', '.join(METHODS)})")
    return names


def run_method(name: str, observation: Observation, *, task: str = "edges", seed: int = 0,
               slide: SlideSettings = SlideSettings(), **params) -> Grasp:
    """Run a method by name; a missing input or an unsupported task is "no grasp" with the
    reason, never an exception. Poses are added when depth and a posed camera are given."""
    method = METHODS[name]
    if task not in method.tasks:
        return Grasp.none(name, f"{method.paper_name} does not do {task}")
    missing = [need for need in method.needs if getattr(observation, need) is None]
    if missing:
        return Grasp.none(name, f"needs {', '.join(missing)}")
    grasp = method.run(observation, task=task, seed=seed, **params)
    return with_poses(grasp, observation.depth_m, observation.camera, slide)
