"""The paper's Fig. 1-style picture of a grasp: the regions and the grasp arrow over the
depth image, beside the method's score map (our uncertainty, Fig. 5d)."""

from __future__ import annotations

import numpy as np

from paintlabel.grasp.inputs import Observation
from paintlabel.grasp.ours import prepare_masks
from paintlabel.grasp.record import Grasp
from paintlabel.overlay import depth_to_rgb, draw_grasp, draw_overlay, heat_map


def region_mask(observation: Observation) -> np.ndarray | None:
    """The observation's masks as a 3-channel 0/255 mask (corner, outer, inner)."""
    if observation.outer is None:
        return None
    outer, inner, corner = prepare_masks(observation.outer, observation.inner,
                                         observation.corner, remove_overlap=False)
    shape = outer.shape
    layers = [m if m is not None else np.zeros(shape, bool) for m in (corner, outer, inner)]
    return np.stack(layers, axis=2).astype(np.uint8) * 255


def score_map(grasp: Grasp, shape: tuple[int, int]) -> np.ndarray:
    directions = grasp.extra.get("directions")
    if directions is not None and directions.reason is None:
        return directions.uncertainty_image(shape)
    score = grasp.extra.get("score")
    if score is not None:
        score = np.asarray(score, np.float64)
        return np.where(score > 0, score, np.nan)
    return np.full(shape, np.nan)


def grasp_figure(observation: Observation, grasp: Grasp) -> np.ndarray:
    """(H, 2W + 8, 3) RGB: overlay with the grasp arrow | score heat map."""
    if observation.depth_mm is not None:
        base = depth_to_rgb(np.asarray(observation.depth_mm))
    else:
        base = np.asarray(observation.color, np.uint8)
    mask = region_mask(observation)
    left = draw_overlay(base, mask) if mask is not None else base
    right = heat_map(score_map(grasp, base.shape[:2]))
    if grasp.found:
        left = draw_grasp(left, grasp.u, grasp.v, grasp.alpha)
        right = draw_grasp(right, grasp.u, grasp.v, grasp.alpha)
    gap = np.full((base.shape[0], 8, 3), 255, np.uint8)
    return np.concatenate([left, gap, right], axis=1)
