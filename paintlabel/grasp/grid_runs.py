"""Row runs over a pixel set, shared by the exact neighbour searches (the method is described
in :mod:`paintlabel.grasp.neighbours`): the offsets sorted by (d², dy, dx), prefix counts over
a padded grid, exact integer square roots and the per-radius run tables."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

SEARCH_RADIUS = 64  # offsets tabulated: walks, and the distance-transform lookups, stay inside
_CHUNK = 1 << 15  # (query, row) cells per vectorised step: the arrays stay in cache
_INT64_MAX = np.iinfo(np.int64).max
_UINT16_COUNTS = 1 << 16  # prefix counts are uint16 below this many pixels, else int32


@lru_cache(maxsize=2)
def sorted_offsets(radius: int = SEARCH_RADIUS):
    """(dy, dx, d2, start) int64 arrays of every offset with d2 <= radius², sorted by
    (d2, dy, dx), and ``start`` such that the offsets of squared length s are
    ``start[s]:start[s + 1]``."""
    dy, dx = np.mgrid[-radius:radius + 1, -radius:radius + 1]
    dy, dx = dy.ravel(), dx.ravel()
    d2 = dy * dy + dx * dx
    keep = d2 <= radius * radius
    dy, dx, d2 = dy[keep], dx[keep], d2[keep]
    order = np.lexsort((dx, dy, d2))
    dy, dx, d2 = dy[order], dx[order], d2[order]
    start = np.searchsorted(d2, np.arange(radius * radius + 2))
    for array in (dy, dx, d2, start):
        array.setflags(write=False)
    return dy, dx, d2, start


def _prefix_counts(flat: np.ndarray, size: int) -> np.ndarray:
    """``cum`` (size + 1): cum[f] = how many of the sorted positions ``flat`` are < f; uint16
    where the counts fit (half the cache of int32)."""
    gaps = np.diff(flat, prepend=-1, append=size)
    dtype = np.uint16 if flat.size < _UINT16_COUNTS else np.int32
    return np.repeat(np.arange(flat.size + 1, dtype=dtype), gaps)


def _isqrt(t: np.ndarray) -> np.ndarray:
    """floor(sqrt(t)) of non-negative int64 t, exact."""
    w = np.floor(np.sqrt(t.astype(np.float64))).astype(np.int64)
    w -= w * w > t
    w += (w + 1) * (w + 1) <= t
    return w


@lru_cache(maxsize=8)
def _run_tables(pad: int):
    """With t = r² − dy² + offset, the row dy of a disk of radius r is the columns
    [x + left[t], x + right[t]) — [x − w, x + w + 1) for w = floor(sqrt(t − offset)), and
    empty where t < offset. The tables hold every t a disk of radius <= pad needs."""
    offset = pad * pad + 1
    t = np.arange(-offset, (pad + 1) ** 2 + 1, dtype=np.int64)
    w = _isqrt(np.maximum(t, 0))
    left = np.where(t >= 0, -w, 1)
    right = np.where(t >= 0, w + 1, 1)
    for array in (left, right):
        array.setflags(write=False)
    return offset, left, right

