"""Grasps in Rerun: the depth, the regions as a segmentation over it, each grasp as an arrow
from its pixel along its direction, and the score (directional uncertainty) map.

``paintlabel grasp`` logs one capture with :func:`log_grasp`; ``predict`` and ``eval-grasp``
log theirs with :class:`GraspImages` under their own roots, so the three look alike.
Entities under a root ``R``::

    R/depth, R/regions, R/grasps/<method>      one 2-D space: the depth camera's pixels
    R/score                                    the chosen method's uncertainty, as a heat map
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from paintlabel.grasp.figure import region_mask, score_map
from paintlabel.overlay import MAGENTA, annotation_classes, class_ids, heat_map
from paintlabel.rerun.layout import (
    Bounds,
    Layout,
    View,
    column,
    region_bounds,
    row,
    table_depth_range,
    union_bounds,
)
from paintlabel.rerun.log import CAPTURE_TIMELINE

ARROW_PX = 40.0


def grasp_views(root: str, bounds: Bounds | None = None, score: bool = True,
                name: str = "depth, regions and grasps") -> list[View]:
    views = [View("2d", name, root, (f"{root}/depth", f"{root}/regions",
                                     f"{root}/grasps/**"), bounds)]
    if score:
        views.append(View("2d", "uncertainty of the grasp direction (low: blue)", root,
                          (f"{root}/score", f"{root}/grasps/**"), bounds))
    return views


def grasp_text(grasp) -> str:
    if not grasp.found:
        return f"**{grasp.method}**: no grasp ({grasp.reason})"
    return (f"**{grasp.method}**: pixel ({grasp.u}, {grasp.v}), direction "
            f"{np.degrees(grasp.alpha):.1f}°, uncertainty {grasp.uncertainty:.4g}")


class GraspImages:
    """Logs observations and grasps under ``root``; keeps where the regions were, so a view
    can open on the cloth (:attr:`bounds`)."""

    def __init__(self, log, root: str):
        self.log, self.root = log, root
        self.depth_range = None
        self.bounds: Bounds | None = None

    def observation(self, observation) -> None:
        if observation.depth_mm is not None:
            self.depth(np.asarray(observation.depth_mm))
        mask = region_mask(observation)
        if mask is not None:
            self.regions(class_ids(mask))

    def depth(self, depth_mm: np.ndarray) -> None:
        if self.depth_range is None:  # from the first image: one steady grayscale
            self.depth_range = table_depth_range(depth_mm)
        self.log.depth_image(f"{self.root}/depth", depth_mm, self.depth_range)

    def regions(self, ids: np.ndarray) -> None:
        self.log.segmentation(f"{self.root}/regions", ids)
        self.bounds = union_bounds(self.bounds, region_bounds(ids))

    def grasp(self, grasp, shape: tuple[int, int] | None = None) -> None:
        """The grasp's arrow; with ``shape`` (H, W), also its score map."""
        if grasp.found:
            self.log.arrows2d(f"{self.root}/grasps/{grasp.method}", (grasp.u, grasp.v),
                              (ARROW_PX * grasp.direction[0], ARROW_PX * grasp.direction[1]),
                              MAGENTA, grasp.method)
        if shape is not None:
            self.log.image(f"{self.root}/score", heat_map(score_map(grasp, shape)))


def grasp_layout(bounds: Bounds | None) -> Layout:
    return Layout(column(row(*grasp_views("image", bounds)),
                         View("text", "grasp", "grasp"), shares=(4.0, 1.0)), CAPTURE_TIMELINE)


def log_grasp(path: Path, capture, grasp) -> None:
    """``paintlabel grasp --rrd``: one capture and the grasp chosen on it."""
    from paintlabel.rerun.log import RerunLog

    observation = capture.observation
    with RerunLog(path, application_id="paintlabel-grasp",
                  recording_id=f"grasp-{capture.recording}-{capture.capture_index}") as log:
        log.annotation_context("/", annotation_classes())
        log.set_capture(capture.capture_index, None)
        images = GraspImages(log, "image")
        images.observation(observation)
        shape = _shape(observation)
        images.grasp(grasp, shape)
        log.document("grasp", grasp_text(grasp))
        log.layout(grasp_layout(images.bounds))


def _shape(observation) -> tuple[int, int]:
    image = observation.depth_mm if observation.depth_mm is not None else observation.color
    return tuple(np.asarray(image).shape[:2])
