"""HSV thresholds and cleanup: a registered color image becomes a three-channel paint mask."""

from __future__ import annotations

import cv2
import numpy as np

from paintlabel.label.paint_file import ClassThresholds, PaintThresholds

_MORPH = {"open": cv2.MORPH_OPEN, "close": cv2.MORPH_CLOSE}


def paint_mask(color: np.ndarray, thresholds: PaintThresholds,
               valid: np.ndarray | None = None, bgr: bool = False) -> np.ndarray:
    """(H, W, 3) uint8 mask, 255 = on, channels corner / outer edge / inner edge.

    ``color`` is 8-bit RGB (``bgr=True``: OpenCV's BGR); ``valid`` (optional, bool H x W)
    marks the pixels that have a color at all — the rest get no label even where a closing
    would have bridged over them.
    """
    hsv = cv2.cvtColor(color, cv2.COLOR_BGR2HSV if bgr else cv2.COLOR_RGB2HSV)
    kernel = cv2.getStructuringElement(cv2.MORPH_RECT, (thresholds.kernel, thresholds.kernel))
    valid_u8 = None if valid is None else valid.view(np.uint8)
    planes = [class_mask(hsv, cls, kernel, thresholds.min_component_px, valid_u8)
              for cls in thresholds.classes()]
    return cv2.merge(planes)


def class_mask(hsv: np.ndarray, cls: ClassThresholds, kernel: np.ndarray,
               min_component_px: int, valid_u8: np.ndarray | None = None) -> np.ndarray:
    """One class: the union of its HSV ranges, its morphology, small pieces removed.

    The paint covers a small part of the frame, so after thresholding the rest works on the
    bounding box of the thresholded pixels, padded so that no morphology step can reach its
    edge: the result is identical to working on the whole frame, at a fraction of the cost.
    """
    ranges = iter(cls.ranges)
    first = next(ranges)
    raw = cv2.inRange(hsv, first.low, first.high)
    for extra in ranges:
        raw |= cv2.inRange(hsv, extra.low, extra.high)
    x, y, w, h = cv2.boundingRect(raw)
    if w == 0:
        return raw
    # each open/close can grow a region by at most half a kernel; pad by a whole one per step
    pad = kernel.shape[0] * (len(cls.morphology) + 1)
    height, width = raw.shape
    x0, y0 = max(x - pad, 0), max(y - pad, 0)
    x1, y1 = min(x + w + pad, width), min(y + h + pad, height)
    window = raw[y0:y1, x0:x1]
    for step in cls.morphology:
        # a constant 0 border outside the frame (OpenCV's default would treat the outside
        # as "on" for erosion): paint never extends beyond what the camera saw
        window = cv2.morphologyEx(window, _MORPH[step], kernel, borderType=cv2.BORDER_CONSTANT,
                                  borderValue=0)
    if valid_u8 is not None:
        window = cv2.multiply(window, valid_u8[y0:y1, x0:x1])  # valid is 0/1
    if min_component_px > 1:
        window = remove_small_components(window, min_component_px)
    mask = np.zeros_like(raw)
    mask[y0:y1, x0:x1] = window
    return mask


def remove_small_components(mask: np.ndarray, min_px: int) -> np.ndarray:
    """Drop 8-connected pieces with fewer than ``min_px`` pixels (mask is 0/255 uint8)."""
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if count <= 1:
        return mask
    small = stats[:, cv2.CC_STAT_AREA] < min_px
    small[0] = False  # the background
    if not small.any():
        return mask
    return np.where(small[labels], 0, mask).astype(np.uint8)
