"""Depth image -> colour camera, as a z-buffered triangle rasteriser.

The colour image is denser than the depth image (1.5x the pixels per degree at 720p, 3.6x at
2160p), so moving each depth pixel to one colour pixel would leave holes. Like the SDK we
treat every 2x2 block of neighbouring depth pixels as a quad of two triangles (split along
the top-left/bottom-right diagonal), project the corners into the colour image and fill each
triangle, interpolating the colour-camera depth; the nearest surface wins per pixel.
Triangles spanning a large depth jump are skipped, since they join a foreground edge to the
background and would paint a "skin" across the gap.
"""

from __future__ import annotations

import numpy as np

from .model import DeviceCalibration
from .registration import _require_color, depth_pixels_in_color

# The SDK's threshold: a triangle is dropped when max(z) - min(z) > ratio · min(z). It is
# sin(angle between neighbouring pixels) / cos(85°), i.e. it still keeps surfaces slanted up
# to ~85 degrees from the view direction.
SKIP_INTERPOLATION_RATIO = 0.04693441759
# Barycentric slack: pixels exactly on an edge shared by two triangles must be filled by at
# least one of them despite rounding, else a smooth surface shows pinholes along diagonals.
_EDGE_EPS = 1e-9


def _triangles(u, v, z, valid):
    """Vertex arrays (x0, y0, z0, x1, ..., z2) of the two triangles of every depth quad."""
    tl = np.s_[:-1, :-1]
    tr = np.s_[:-1, 1:]
    bl = np.s_[1:, :-1]
    br = np.s_[1:, 1:]
    corners = ((tl, tr, br), (tl, br, bl))  # same winding for both halves of the quad
    parts = []
    for a, b, c in corners:
        ok = valid[a] & valid[b] & valid[c]
        za, zb, zc = z[a], z[b], z[c]
        z_min = np.minimum(np.minimum(za, zb), zc)
        z_max = np.maximum(np.maximum(za, zb), zc)
        ok &= (z_max - z_min) <= SKIP_INTERPOLATION_RATIO * z_min
        parts.append([arr[ok] for s in (a, b, c) for arr in (u[s], v[s], z[s])])
    return [np.concatenate([p[i] for p in parts]).astype(np.float64) for i in range(9)]


def triangle_boxes(x0, y0, x1, y1, x2, y2, width: int, height: int):
    """Per triangle (image-space corner arrays): twice its signed area and the integer pixel
    centres its bounding box covers, clipped to a ``width`` x ``height`` image —
    ``(area2, x_lo, x_hi, y_lo, y_hi, keep)``; ``keep`` drops degenerate triangles and those
    covering no pixel centre. Shared by every z-buffer here and in ``eval_grasp.uv_raster``."""
    area2 = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0)
    x_lo = np.maximum(np.ceil(np.minimum(np.minimum(x0, x1), x2)), 0)
    x_hi = np.minimum(np.floor(np.maximum(np.maximum(x0, x1), x2)), width - 1)
    y_lo = np.maximum(np.ceil(np.minimum(np.minimum(y0, y1), y2)), 0)
    y_hi = np.minimum(np.floor(np.maximum(np.maximum(y0, y1), y2)), height - 1)
    keep = (np.abs(area2) > 1e-12) & (x_lo <= x_hi) & (y_lo <= y_hi)
    return area2, x_lo, x_hi, y_lo, y_hi, keep


def register_depth_to_color(depth: np.ndarray, calibration: DeviceCalibration) -> np.ndarray:
    """The depth image seen from the colour camera: (Hc, Wc) uint16 colour-frame Z in mm.

    0 where no depth surface covers the pixel. Where surfaces overlap, the nearest wins.
    """
    color_intr = _require_color(calibration)
    hd, wd = calibration.depth.intrinsics.height, calibration.depth.intrinsics.width
    wc, hc = color_intr.width, color_intr.height
    u, v, zc, valid = depth_pixels_in_color(depth, calibration)
    shape = (hd, wd)
    x0, y0, z0, x1, y1, z1, x2, y2, z2 = _triangles(
        u.reshape(shape), v.reshape(shape), zc.reshape(shape), valid.reshape(shape)
    )

    # Integer pixel centres covered by each triangle's bounding box, clipped to the image.
    area2, x_lo, x_hi, y_lo, y_hi, keep = triangle_boxes(x0, y0, x1, y1, x2, y2, wc, hc)

    x0, y0, z0, x1, y1, z1, x2, y2, z2, area2, x_lo, y_lo, x_hi, y_hi = (
        arr[keep] for arr in (x0, y0, z0, x1, y1, z1, x2, y2, z2, area2, x_lo, y_lo, x_hi, y_hi)
    )
    # Barycentric weights of vertices 1 and 2 are affine in the pixel position, so write them
    # (and the interpolated depth) as value-at-box-corner + per-pixel steps in x and y.
    a1, b1 = (y2 - y0) / area2, -(x2 - x0) / area2
    a2, b2 = -(y1 - y0) / area2, (x1 - x0) / area2
    rx, ry = x_lo - x0, y_lo - y0
    l1 = a1 * rx + b1 * ry
    l2 = a2 * rx + b2 * ry
    dz1, dz2 = z1 - z0, z2 - z0
    width = (x_hi - x_lo).astype(np.int64) + 1
    height = (y_hi - y_lo).astype(np.int64) + 1
    base = y_lo.astype(np.int64) * wc + x_lo.astype(np.int64)

    zbuf = np.full(hc * wc, np.inf, dtype=np.float64)
    # Walk the bounding boxes offset by offset; most triangles cover 1-3 pixels per side, so
    # each step narrows the set of triangles still being filled.
    for dx in range(int(width.max(initial=0))):
        sel_x = np.flatnonzero(width > dx)
        h_x = height[sel_x]
        for dy in range(int(h_x.max(initial=0))):
            sel = sel_x[h_x > dy]
            w1 = l1[sel] + a1[sel] * dx + b1[sel] * dy
            w2 = l2[sel] + a2[sel] * dx + b2[sel] * dy
            inside = (w1 >= -_EDGE_EPS) & (w2 >= -_EDGE_EPS) & (w1 + w2 <= 1 + _EDGE_EPS)
            sel, w1, w2 = sel[inside], w1[inside], w2[inside]
            zi = z0[sel] + w1 * dz1[sel] + w2 * dz2[sel]
            np.minimum.at(zbuf, base[sel] + (dy * wc + dx), zi)

    covered = np.isfinite(zbuf)
    out = np.zeros(hc * wc, dtype=np.uint16)
    out[covered] = np.clip(np.floor(zbuf[covered] + 0.5), 1, 65535).astype(np.uint16)
    return out.reshape(hc, wc)
