"""Grasp directions and their uncertainty (docs/algorithm.md, the paper's §III-C).

For every outer-edge pixel p: the nearest inner-edge pixel q* (other than p), the unit
direction (q* - p)/|q* - p| **with its sign** — it points from the edge into the cloth,
which is where the gripper must slide — and the uncertainty U(p): the trace of the sample
covariance (ddof = 1) of (cos a, sin a) over the k outer-edge pixels nearest p, p included.
Ties in both searches go to the pixel first in row-major order (:mod:`.neighbours`).

The authors' code takes ``abs()`` of both components, folding every direction into one
quadrant, so that a left and a right edge look alike and the uncertainty loses its meaning
near corners; ``unsigned=True`` reproduces that for comparison only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from paintlabel.grasp.neighbours import knn_sums, nearest_pixels


@dataclass(frozen=True)
class EdgeDirections:
    """Per candidate pixel (row-major order): position, direction, nearest inner pixel and
    uncertainty. ``reason`` says why it is empty or has no uncertainty."""

    rows: np.ndarray  # (N,) int64
    cols: np.ndarray
    direction: np.ndarray  # (N, 2) float64 unit vectors (dx, dy), image axes
    inner_rows: np.ndarray  # (N,) the nearest inner-edge pixel
    inner_cols: np.ndarray
    uncertainty: np.ndarray  # (N,) float64; NaN everywhere when there is a reason
    reason: str | None = None

    @property
    def size(self) -> int:
        return int(self.rows.size)

    def uncertainty_image(self, shape: tuple[int, int]) -> np.ndarray:
        """(H, W) float64: U at the candidate pixels, NaN elsewhere (the paper's Fig. 5d)."""
        image = np.full(shape, np.nan)
        image[self.rows, self.cols] = self.uncertainty
        return image


def _empty(reason: str) -> EdgeDirections:
    none = np.zeros(0, np.int64)
    return EdgeDirections(none, none, np.zeros((0, 2)), none, none, np.zeros(0), reason)


def directional_uncertainty(outer: np.ndarray, inner: np.ndarray, k: int = 100,
                            unsigned: bool = False, candidates: np.ndarray | None = None
                            ) -> EdgeDirections:
    """Directions and uncertainty for every pixel of ``outer`` (two bool H x W masks).

    ``candidates`` (a bool mask, default ``outer``) replaces the outer edge as the set whose
    pixels get directions and whose k nearest neighbours are averaged — the corner task
    uses the corner pixels, with directions still toward the inner edge.
    """
    outer = np.asarray(outer, bool)
    inner = np.asarray(inner, bool)
    if outer.shape != inner.shape or outer.ndim != 2:
        raise ValueError(f"masks must be two (H, W) arrays of one shape, got {outer.shape} "
                         f"and {inner.shape}")
    if k < 2:
        raise ValueError(f"k must be at least 2 for a sample covariance (got {k})")
    points = outer if candidates is None else np.asarray(candidates, bool)
    rows, cols = np.divmod(np.flatnonzero(points), points.shape[1])  # row-major
    name = "outer-edge" if candidates is None else "candidate"
    if rows.size == 0:
        return _empty(f"no {name} pixels")
    inner_count = int(np.count_nonzero(inner))
    if inner_count == 0 or (inner_count == 1 and inner[rows, cols].any()):
        return _empty("no inner-edge pixels")
    inner_rows, inner_cols = nearest_pixels(rows, cols, inner)
    dx = (inner_cols - cols).astype(np.float64)
    dy = (inner_rows - rows).astype(np.float64)
    length = np.hypot(dx, dy)
    direction = np.stack([dx / length, dy / length], axis=1)
    if unsigned:
        direction = np.abs(direction)
    if rows.size < k:
        return EdgeDirections(rows, cols, direction, inner_rows, inner_cols,
                              np.full(rows.size, np.nan),
                              f"fewer than k = {k} {name} pixels ({rows.size})")
    sums = knn_sums(rows, cols, direction[:, 0] + 1j * direction[:, 1], points.shape, k)
    # trace of the covariance of k unit vectors: (sum |d|^2 - |sum d|^2 / k) / (k - 1)
    uncertainty = (k - (sums.real ** 2 + sums.imag ** 2) / k) / (k - 1)
    return EdgeDirections(rows, cols, direction, inner_rows, inner_cols,
                          np.maximum(uncertainty, 0.0))
