"""A grasp in Rerun: the depth, the regions as a segmentation, the grasp as an arrow, and
the score map."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from paintlabel.grasp.figure import region_mask, score_map
from paintlabel.overlay import MAGENTA, annotation_classes, class_ids, heat_map


def log_grasp(path: Path, capture, grasp, figure: np.ndarray) -> None:
    from paintlabel.rerun_log import RerunLog

    observation = capture.observation
    with RerunLog(path, application_id="paintlabel-grasp",
                  recording_id=f"grasp-{capture.recording}-{capture.capture_index}") as log:
        log.annotation_context("/", annotation_classes())
        log.set_capture(capture.capture_index, None)
        if observation.depth_mm is not None:
            log.depth_image("image/depth", observation.depth_mm)
        mask = region_mask(observation)
        if mask is not None:
            log.segmentation("image/regions", class_ids(mask))
        if grasp.found:
            length = 40.0
            log.arrows2d("image/grasp", (grasp.u, grasp.v),
                         (length * grasp.direction[0], length * grasp.direction[1]), MAGENTA,
                         grasp.method)
        log.image("score", heat_map(score_map(grasp, figure.shape[:2][:1] + (
            (figure.shape[1] - 8) // 2,))))
        log.image("figure", figure)
        log.text("grasp", f"{grasp.method}: " + (f"u={grasp.u} v={grasp.v} alpha="
                                                  f"{grasp.alpha:.3f} U={grasp.uncertainty:.4g}"
                                                  if grasp.found else grasp.reason))
