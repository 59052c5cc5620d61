"""The simulator's cloth mesh seen through the depth camera: flat-cloth UV per pixel.

A ``truth/1`` row (``schemas/truth.py``) gives the cloth as an n x n vertex grid: world
positions (``vertex_xyz``, metres, z up, table top at z = 0) and positions on the flat cloth
(``vertex_uv``, metres from a corner). :func:`rasterise` draws that mesh into a camera with a
z-buffer — the same two triangles per grid cell as the MuJoCo flex the simulator builds
(:func:`grid_triangles`) — and interpolates, perspective-correctly, the flat-cloth UV, the
world point and the camera depth of the nearest surface at every pixel centre. That is the
noise-free view the metrics of :mod:`paintlabel.eval_grasp.claim_metrics` judge against: which
cloth point a pixel shows, and how high above the table it is.

:func:`fold_pixels` then marks the pixels that show a fold: on the cloth, more than 2 cm (in
UV) from the cloth's border, yet with a depth step or ridge (docs/claim_metrics.md).

numpy and OpenCV only.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numpy as np

from paintlabel.calibration.raster import triangle_boxes

# a pixel centre exactly on an edge shared by two triangles is filled by at least one of them
_EDGE_EPS = 1e-9

Projector = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


def grid_triangles(n: int) -> np.ndarray:
    """(2 (n-1)^2, 3) vertex indices of an n x n grid (vertex ``ix * n + iy``), in the order
    and with the diagonal of MuJoCo's ``flexcomp type="grid"`` (what ``sim_robot.cloth``
    builds): per cell (ix, iy) the triangles (ix,iy)-(ix+1,iy)-(ix+1,iy+1) and
    (ix,iy)-(ix+1,iy+1)-(ix,iy+1)."""
    if n < 2:
        raise ValueError(f"a cloth grid needs at least 2 x 2 vertices (got n = {n})")
    ix, iy = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    v00 = (ix * n + iy).ravel()
    v10, v11, v01 = v00 + n, v00 + n + 1, v00 + 1
    cells = np.stack([np.stack([v00, v10, v11], 1), np.stack([v00, v11, v01], 1)], 1)
    return cells.reshape(-1, 3)


def grid_size(vertex_count: int) -> int:
    """n of an n x n grid of ``vertex_count`` vertices; ValueError if it is not a square."""
    n = int(round(vertex_count ** 0.5))
    if n * n != vertex_count:
        raise ValueError(f"{vertex_count} vertices are not an n x n grid")
    return n


def pinhole(K: np.ndarray) -> Projector:
    """A projector for a distortion-free camera: (N, 3) camera points (m) -> (N, 2) pixels
    (x = column, y = row; pixel centres at integers), valid where in front."""
    K = np.asarray(K, np.float64)

    def project(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        z = points[:, 2]
        valid = z > 0
        safe = np.where(valid, z, 1.0)
        x = K[0, 0] * points[:, 0] / safe + K[0, 1] * points[:, 1] / safe + K[0, 2]
        y = K[1, 1] * points[:, 1] / safe + K[1, 2]
        return np.stack([x, y], 1), valid

    return project


def lens(intrinsics) -> Projector:
    """A projector through an Azure Kinect lens model (``paintlabel.calibration.project``,
    which works in millimetres)."""
    from paintlabel.calibration import project

    def run(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return project(points * 1000.0, intrinsics)

    return run


@dataclass(frozen=True)
class ClothRaster:
    """Per pixel of an (H, W) image, the nearest cloth surface (the mesh's mid-surface)."""

    covered: np.ndarray  # (H, W) bool: a cloth triangle covers the pixel centre
    uv: np.ndarray  # (H, W, 2) flat-cloth position (m), NaN where not covered
    xyz: np.ndarray  # (H, W, 3) world point (m), NaN where not covered
    depth_m: np.ndarray  # (H, W) camera z (m), inf where not covered
    shell_m: float  # the rendered surface's offset above the mid-surface (flex radius)

    @property
    def height_m(self) -> np.ndarray:
        """(H, W) float32 height of the seen surface above the table (m): the cloth's top
        (mesh z plus the shell) where covered, the table (0) elsewhere."""
        return np.where(self.covered, self.xyz[..., 2] + self.shell_m, 0.0).astype(np.float32)


def rasterise(vertex_xyz: np.ndarray, vertex_uv: np.ndarray, camera_to_world: np.ndarray,
              project: Projector, shape: tuple[int, int], shell_m: float = 0.001
              ) -> ClothRaster:
    """The n x n cloth mesh (world ``vertex_xyz`` (N, 3), ``vertex_uv`` (N, 2)) drawn into a
    camera posed ``camera_to_world`` (4 x 4, OpenCV axes) with projector ``project``, over an
    image of ``shape`` (H, W): z-buffered (nearest surface wins), attributes interpolated
    perspective-correctly at every pixel centre inside a triangle."""
    xyz = np.asarray(vertex_xyz, np.float64).reshape(-1, 3)
    uv = np.asarray(vertex_uv, np.float64).reshape(-1, 2)
    triangles = grid_triangles(grid_size(len(xyz)))
    pose = np.asarray(camera_to_world, np.float64)
    camera = (xyz - pose[:3, 3]) @ pose[:3, :3]  # world -> camera: R^T (p - t)
    pixels, valid = project(camera)
    height, width = shape

    triangles = triangles[valid[triangles].all(axis=1)]
    (x0, x1, x2), (y0, y1, y2) = (pixels[triangles, 0].T, pixels[triangles, 1].T)
    area2, x_lo, x_hi, y_lo, y_hi, keep = triangle_boxes(x0, y0, x1, y1, x2, y2, width,
                                                          height)
    triangles, x0, x1, x2, y0, y1, y2, area2, x_lo, x_hi, y_lo, y_hi = (
        a[keep] for a in (triangles, x0, x1, x2, y0, y1, y2, area2, x_lo, x_hi, y_lo, y_hi))
    inverse_z = 1.0 / camera[triangles, 2]  # (T, 3): 1/z is affine in the image

    # barycentric weights of vertices 1 and 2, affine in the pixel: value at the box corner
    # plus steps per column (a) and row (b); the boxes are walked offset by offset
    a1, b1 = (y2 - y0) / area2, -(x2 - x0) / area2
    a2, b2 = -(y1 - y0) / area2, (x1 - x0) / area2
    l1 = a1 * (x_lo - x0) + b1 * (y_lo - y0)
    l2 = a2 * (x_lo - x0) + b2 * (y_lo - y0)
    box_w = (x_hi - x_lo).astype(np.int64) + 1
    box_h = (y_hi - y_lo).astype(np.int64) + 1
    base = y_lo.astype(np.int64) * width + x_lo.astype(np.int64)
    found = {"pixel": [], "triangle": [], "w1": [], "w2": []}
    for dx in range(int(box_w.max(initial=0))):
        sel_x = np.flatnonzero(box_w > dx)
        for dy in range(int(box_h[sel_x].max(initial=0))):
            sel = sel_x[box_h[sel_x] > dy]
            w1 = l1[sel] + a1[sel] * dx + b1[sel] * dy
            w2 = l2[sel] + a2[sel] * dx + b2[sel] * dy
            inside = (w1 >= -_EDGE_EPS) & (w2 >= -_EDGE_EPS) & (w1 + w2 <= 1 + _EDGE_EPS)
            found["pixel"].append(base[sel[inside]] + dy * width + dx)
            found["triangle"].append(sel[inside])
            found["w1"].append(w1[inside])
            found["w2"].append(w2[inside])
    covered = np.zeros(height * width, bool)
    out_uv = np.full((height * width, 2), np.nan)
    out_xyz = np.full((height * width, 3), np.nan)
    out_depth = np.full(height * width, np.inf)
    if found["pixel"]:
        pixel, tri, w1, w2 = (np.concatenate(found[k]) for k in ("pixel", "triangle", "w1",
                                                                 "w2"))
        weights = np.stack([1.0 - w1 - w2, w1, w2], 1).clip(0.0)
        weights /= weights.sum(axis=1, keepdims=True)
        # perspective-correct: screen weights over z, renormalised
        q = weights * inverse_z[tri]
        depth = 1.0 / q.sum(axis=1)
        order = np.lexsort((depth, pixel))  # by pixel, nearest first
        first = order[np.r_[True, pixel[order][1:] != pixel[order][:-1]]]
        pixel, tri, q, depth = pixel[first], tri[first], q[first], depth[first]
        q *= depth[:, None]
        vertices = triangles[tri]
        covered[pixel] = True
        out_depth[pixel] = depth
        out_uv[pixel] = np.einsum("pk,pkd->pd", q, uv[vertices])
        out_xyz[pixel] = np.einsum("pk,pkd->pd", q, xyz[vertices])
    return ClothRaster(covered.reshape(shape), out_uv.reshape(height, width, 2),
                       out_xyz.reshape(height, width, 3), out_depth.reshape(shape),
                       float(shell_m))


def border_distance(uv: np.ndarray, side_m: float) -> np.ndarray:
    """Distance (m) of flat-cloth points (..., 2) to the cloth's border (NaN stays NaN): the
    judge's edge distance (``paintlabel.eval_grasp.judge.feature_distance``), per pixel."""
    from paintlabel.eval_grasp.judge import feature_distance

    flat = np.asarray(uv, np.float64).reshape(-1, 2)
    distance = np.full(len(flat), np.nan)
    known = np.isfinite(flat).all(axis=1)
    if known.any():
        distance[known] = feature_distance(flat[known], side_m, "edges")
    return distance.reshape(np.shape(uv)[:-1])


@dataclass(frozen=True)
class FoldRule:
    """What makes a pixel a fold pixel (docs/claim_metrics.md explains each number)."""

    border_m: float = 0.02  # farther than this (UV) from the border: not the cloth's edge
    # a step: the height ranges by more than this over the window. 2 sigma of the depth
    # noise at the table (1.5 mm at 0.7 m, sim_robot/sensor.py), and above the 2 mm a flat
    # layer shows at its own edge (one layer over the table, or over another layer)
    step_m: float = 0.003
    # ... and not a plane: the height's second difference exceeds this (1 sigma): a tilted
    # but flat stretch of cloth has a range, yet none
    bend_m: float = 0.0015
    reach_px: int = 2  # the window: (2 r + 1)^2 pixels, 5 x 5, ~7.7 mm wide at 0.7 m


DIRECTIONS = ((0, 1), (1, 0), (1, 1), (1, -1))


def second_difference(height: np.ndarray, reach_px: int) -> np.ndarray:
    """(H, W) max over the four directions e (rows, columns, both diagonals) of
    ``|h(p + r e) + h(p - r e) - 2 h(p)|``, r = ``reach_px`` (the image's border
    replicated): 0 on any plane however tilted, the step's height within r of a step, and
    about twice the flanks' rise over r on a sharp ridge."""
    r = reach_px
    padded = np.pad(np.asarray(height, np.float64), r, mode="edge")
    rows, cols = height.shape
    centre = padded[r:r + rows, r:r + cols]
    best = np.zeros(height.shape)
    for dy, dx in DIRECTIONS:
        ahead = padded[r + r * dy:r + r * dy + rows, r + r * dx:r + r * dx + cols]
        behind = padded[r - r * dy:r - r * dy + rows, r - r * dx:r - r * dx + cols]
        best = np.maximum(best, np.abs(ahead + behind - 2 * centre))
    return best


def fold_pixels(raster: ClothRaster, visible: np.ndarray, side_m: float,
                rule: FoldRule = FoldRule()) -> np.ndarray:
    """(H, W) bool: the pixels that show a fold.

    A pixel is a fold pixel when (1) it shows the cloth (covered by the mesh and in the
    simulator's ``visible`` silhouette), (2) its flat-cloth UV is more than ``border_m``
    from the cloth's border, (3) the seen surface has a **step or ridge** there: its height
    above the table (:attr:`ClothRaster.height_m`; the table, 0, off the cloth) ranges by
    more than ``step_m`` over the (2 r + 1)^2 window round it (r = ``reach_px``) and its
    second difference over r (:func:`second_difference`) exceeds ``bend_m``, so that a
    smooth, tilted stretch of cloth (a range but no bend) is not one — a fold line standing
    over the table or over a lower layer, a crease's wall or its sharp top — and (4) no
    pixel of that window shows the border band (UV within ``border_m`` of the border): the
    step is not the cloth's own edge (a folded flap's free edge lies on the border, and the
    lower layer beside it is that edge's neighbour, not a fold)."""
    cloth = raster.covered & (np.asarray(visible) > 0)
    distance = border_distance(raster.uv, side_m)
    interior = cloth & (np.nan_to_num(distance, nan=0.0) > rule.border_m)
    band = cloth & ~interior
    size = 2 * rule.reach_px + 1
    kernel = np.ones((size, size), np.uint8)
    height = raster.height_m
    spread = cv2.dilate(height, kernel) - cv2.erode(height, kernel)
    bent = second_difference(height, rule.reach_px) > rule.bend_m
    near_band = cv2.dilate(band.astype(np.uint8), kernel) > 0
    return interior & (spread > rule.step_m) & bent & ~near_band
