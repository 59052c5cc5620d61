"""A brute-force reference for directions and uncertainty: every pair's distance, a stable
sort with the row-major tie rule, numpy's own covariance."""

from __future__ import annotations

import numpy as np


def ordered(rows, cols, r, c, skip_self=False):
    """Indices of the pixels (rows, cols) sorted by distance to (r, c), ties row-major."""
    d = (rows - r) ** 2 + (cols - c) ** 2
    order = np.lexsort((cols, rows, d))  # last key first: distance, then row, then column
    if skip_self:
        order = order[~((rows[order] == r) & (cols[order] == c))]
    return order, d


def reference(outer, inner, k, unsigned=False, only=None):
    """(rows, cols, directions, uncertainty); with ``only`` (indices), uncertainty is
    computed for those pixels alone (NaN elsewhere)."""
    rows, cols = np.nonzero(outer)
    inner_rows, inner_cols = np.nonzero(inner)
    directions = np.zeros((rows.size, 2))
    for i, (r, c) in enumerate(zip(rows, cols, strict=True)):
        order, _ = ordered(inner_rows, inner_cols, r, c, skip_self=True)
        q = order[0]
        v = np.array([inner_cols[q] - c, inner_rows[q] - r], float)
        directions[i] = v / np.linalg.norm(v)
    if unsigned:
        directions = np.abs(directions)
    uncertainty = np.full(rows.size, np.nan)
    for i in range(rows.size) if only is None else only:
        order, _ = ordered(rows, cols, rows[i], cols[i])
        uncertainty[i] = np.trace(np.cov(directions[order[:k]].T, ddof=1))
    return rows, cols, directions, uncertainty


def reference_vectorized(outer, inner, k, unsigned=False, chunk=256):
    """The same brute force, vectorised for large masks: every pair's squared distance, in
    chunks of query pixels, and per query the k smallest of the key d² * H * W + row-major
    index (the same order as the stable sort above: nearer, then smaller row, then column);
    the trace of the sample covariance written out (ddof = 1). Checked against
    :func:`reference` on small masks."""
    height, width = outer.shape
    span = height * width
    rows, cols = np.nonzero(outer)
    inner_rows, inner_cols = np.nonzero(inner)
    flat = inner_rows * width + inner_cols
    directions = np.zeros((rows.size, 2))
    for start in range(0, rows.size, chunk):
        r, c = rows[start:start + chunk, None], cols[start:start + chunk, None]
        d2 = (inner_rows - r) ** 2 + (inner_cols - c) ** 2
        key = np.where(d2 == 0, np.iinfo(np.int64).max, d2 * span + flat)  # not itself
        q = np.argmin(key, axis=1)
        v = np.stack([inner_cols[q] - c[:, 0], inner_rows[q] - r[:, 0]], axis=1).astype(float)
        directions[start:start + chunk] = v / np.linalg.norm(v, axis=1, keepdims=True)
    if unsigned:
        directions = np.abs(directions)
    uncertainty = np.full(rows.size, np.nan)
    if rows.size < k:
        return rows, cols, directions, uncertainty
    order = rows * width + cols
    for start in range(0, rows.size, chunk):
        r, c = rows[start:start + chunk, None], cols[start:start + chunk, None]
        key = ((rows - r) ** 2 + (cols - c) ** 2) * span + order
        nearest = np.partition(key, k - 1, axis=1)[:, :k] % span
        picked = directions[np.searchsorted(order, nearest)]  # (chunk, k, 2)
        centred = picked - picked.mean(axis=1, keepdims=True)
        uncertainty[start:start + chunk] = (centred ** 2).sum(axis=(1, 2)) / (k - 1)
    return rows, cols, directions, uncertainty


def tie_free(outer, inner, k):
    """Per outer pixel: (its nearest inner pixel is unique, its k-th and (k+1)-th nearest
    outer pixels are at different distances) — where a mirrored input must give the mirrored
    answer exactly."""
    rows, cols = np.nonzero(outer)
    inner_rows, inner_cols = np.nonzero(inner)
    direction_unique = np.zeros(rows.size, bool)
    knn_unique = np.zeros(rows.size, bool)
    neighbours = []
    for i, (r, c) in enumerate(zip(rows, cols, strict=True)):
        order, d = ordered(inner_rows, inner_cols, r, c, skip_self=True)
        direction_unique[i] = order.size < 2 or d[order[0]] != d[order[1]]
        order, d = ordered(rows, cols, r, c)
        knn_unique[i] = order.size <= k or d[order[k - 1]] != d[order[k]]
        neighbours.append(order[:k])
    # U is tie-free when its neighbour set is, and so is every neighbour's direction
    uncertainty_unique = np.array([knn_unique[i] and direction_unique[n].all()
                                   for i, n in enumerate(neighbours)])
    return rows, cols, direction_unique, uncertainty_unique
