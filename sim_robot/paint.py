"""The paper's paint on a square cloth, as a texture and as a ground-truth label texture.

Red 3 x 3 cm corners, a yellow 1.5 cm band along the outer edge, a green 1.5 cm band inside
it, the cloth's own color elsewhere. The label texture encodes the same regions for a flat,
unlit render: every cloth texel has a floor of 64 in all channels (so the cloth is told from
the black background) and its class channel at 255 — corner in red, outer edge in green,
inner edge in blue, the ``labels/1`` mask's channel order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

BASE, CORNER, OUTER, INNER = 0, 1, 2, 3
LABEL_FLOOR = 64
# thresholds that decode a rendered label image (linear texture filtering blends neighbours)
VISIBLE_THRESHOLD = LABEL_FLOOR // 2
CLASS_THRESHOLD = (LABEL_FLOOR + 255) // 2


@dataclass(frozen=True)
class Paint:
    """Paint geometry (metres) and colors (RGB); the defaults are the paper's."""

    corner_m: float = 0.03
    outer_band_m: float = 0.015
    inner_band_m: float = 0.015
    # chosen to fall well inside the authors' HSV ranges under the scene's lighting
    corner_rgb: tuple[int, int, int] = (210, 30, 30)
    outer_rgb: tuple[int, int, int] = (235, 200, 30)
    inner_rgb: tuple[int, int, int] = (40, 160, 65)


def paint_classes(side_m: float, paint: Paint | None, size_px: int = 512) -> np.ndarray:
    """(size, size) uint8 map of paint classes over the flat cloth (texel centres)."""
    classes = np.full((size_px, size_px), BASE, np.uint8)
    if paint is None:
        return classes
    centres = (np.arange(size_px) + 0.5) / size_px * side_m
    distance_to_edge = np.minimum(centres, side_m - centres)  # per axis
    near_u, near_v = np.meshgrid(distance_to_edge, distance_to_edge, indexing="ij")
    border = np.minimum(near_u, near_v)
    classes[border < paint.outer_band_m + paint.inner_band_m] = INNER
    classes[border < paint.outer_band_m] = OUTER
    classes[(near_u < paint.corner_m) & (near_v < paint.corner_m)] = CORNER
    return classes


def paint_texture(classes: np.ndarray, paint: Paint | None,
                  base_rgb: tuple[int, int, int]) -> np.ndarray:
    """The RGB texture a camera sees."""
    texture = np.empty((*classes.shape, 3), np.uint8)
    texture[:] = base_rgb
    if paint is not None:
        for label, rgb in ((CORNER, paint.corner_rgb), (OUTER, paint.outer_rgb),
                           (INNER, paint.inner_rgb)):
            texture[classes == label] = rgb
    return texture


def label_texture(classes: np.ndarray) -> np.ndarray:
    """The RGB texture of the ground-truth render (see the module docstring)."""
    texture = np.full((*classes.shape, 3), LABEL_FLOOR, np.uint8)
    for channel, label in enumerate((CORNER, OUTER, INNER)):
        texture[classes == label, channel] = 255
    return texture


def decode_label_render(rgb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(mask (H, W, 3) uint8 0/255 in corner/outer/inner order, visible (H, W) uint8 0/255)."""
    visible = rgb.max(axis=2) >= VISIBLE_THRESHOLD
    mask = (rgb >= CLASS_THRESHOLD) & visible[:, :, None]
    return mask.astype(np.uint8) * 255, visible.astype(np.uint8) * 255
