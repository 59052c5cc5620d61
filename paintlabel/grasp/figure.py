"""The paper's Fig. 1-style picture of a grasp: the regions and the grasp arrow over the
depth image, beside the method's score map (our uncertainty, Fig. 5d), with a legend strip
below both."""

from __future__ import annotations

import cv2
import numpy as np

from paintlabel.grasp.inputs import Observation
from paintlabel.grasp.ours import prepare_masks
from paintlabel.grasp.record import Grasp
from paintlabel.overlay import (
    CLASS_IDS,
    MAGENTA,
    PALETTE,
    depth_to_rgb,
    draw_grasp,
    draw_overlay,
    heat_map,
)

# what the legend names, in the palette's colors (paintlabel/overlay.py)
LEGEND_REGIONS = (("corner", "corner"), ("outer_edge", "outer edge"),
                  ("inner_edge", "inner edge"), ("outer_and_inner", "outer + inner edge"))
SCORE_CAPTION = "right: the method's score (blue low, red high, black none)"
_FONT, _SCALE, _TEXT = cv2.FONT_HERSHEY_SIMPLEX, 0.45, (30, 30, 30)
_ROW, _SWATCH, _PAD = 24, 14, 8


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


def legend(width: int) -> np.ndarray:
    """A white strip ``width`` pixels wide: a swatch and name per region color, the grasp
    arrow, what the right panel shows; entries wrap onto more rows where they do not fit."""
    entries = [(PALETTE[CLASS_IDS[key]], text) for key, text in LEGEND_REGIONS]
    entries += [("arrow", "grasp: point and direction"), (None, SCORE_CAPTION)]
    placed, x, row = [], _PAD, 0
    for mark, text in entries:
        size = cv2.getTextSize(text, _FONT, _SCALE, 1)[0][0] + (_SWATCH + 6 if mark else 0)
        if x > _PAD and x + size > width - _PAD:
            x, row = _PAD, row + 1
        placed.append((x, row, mark, text))
        x += size + 3 * _PAD
    strip = np.full(((row + 1) * _ROW + _PAD, width, 3), 255, np.uint8)
    for x, row, mark, text in placed:
        top = _PAD // 2 + row * _ROW + (_ROW - _SWATCH) // 2
        if mark == "arrow":
            middle = top + _SWATCH // 2
            cv2.arrowedLine(strip, (x, middle), (x + _SWATCH, middle), MAGENTA, 2, cv2.LINE_8,
                            tipLength=0.5)
        elif mark is not None:
            cv2.rectangle(strip, (x, top), (x + _SWATCH - 1, top + _SWATCH - 1), mark, -1)
        left = x + (_SWATCH + 6 if mark else 0)
        cv2.putText(strip, text, (left, top + _SWATCH - 2), _FONT, _SCALE, _TEXT, 1,
                    cv2.LINE_AA)
    return strip


def grasp_figure(observation: Observation, grasp: Grasp) -> np.ndarray:
    """(H + legend, 2W + 8, 3) RGB: overlay with the grasp arrow | score heat map, and the
    legend strip below (image pixels keep their coordinates: (v, u) is the grasp pixel)."""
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
    panels = np.concatenate([left, gap, right], axis=1)
    return np.concatenate([panels, legend(panels.shape[1])], axis=0)
