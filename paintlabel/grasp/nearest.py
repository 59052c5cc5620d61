"""The nearest-pixel search of :func:`paintlabel.grasp.neighbours.nearest_pixels` (the method
is described there): rows visited outward, or an exact distance transform."""

from __future__ import annotations

import cv2
import numpy as np

from paintlabel.grasp.grid_runs import (
    _INT64_MAX,
    SEARCH_RADIUS,
    _isqrt,
    _prefix_counts,
    sorted_offsets,
)

# nearest_pixels uses the distance transform when its box has fewer pixels than this many
# times the (query, row) cells the row search would visit (timed on one core)
TRANSFORM_RATIO = 1.4


def _nearest_in_rows(qy, qx, rows_at, tx, height, width, queries, dy):
    """Per cell (query ``queries``, row qy + ``dy`` — one offset per cell, or offsets
    broadcast against the queries) the key d² * height * width + row-major index of the
    nearest target in that row: the last one left of the column or the first right of it,
    each one lookup away (in the query's own row, the query pixel itself is skipped); int64
    max where the row has none."""
    cum, row_start = rows_at
    stride = width + 1
    span = height * width
    ty = qy[queries] + dy
    valid = (ty >= 0) & (ty < height)
    row = np.clip(ty, 0, height - 1)
    col = qx[queries] + row * stride
    before = cum.take(col)  # targets before the column
    after = np.where(dy == 0, cum.take(col + 1), before)  # own row: skip the query itself
    left_ok = valid & (before > row_start.take(row))
    right_ok = valid & (after < row_start.take(row + 1))
    dx_left = qx[queries] - tx.take(np.where(left_ok, before - 1, 0))
    dx_right = tx.take(np.where(right_ok, after, 0)) - qx[queries]
    base = (dy * dy) * span + ty * width + qx[queries]
    key = np.minimum(np.where(left_ok, base + dx_left * dx_left * span - dx_left, _INT64_MAX),
                     np.where(right_ok, base + dx_right * dx_right * span + dx_right,
                              _INT64_MAX))
    return key


def _nearest_by_rows(qy, qx, rows_at, tx, height, width, best):
    """The nearest target of every query: rows |dy| <= 2 first, then blocks of rows farther
    out, each twice as far, for the queries whose best d² so far reaches them (none farther
    can be nearer; rows at exactly the best d² are visited, for ties)."""
    span = height * width
    todo = np.arange(qy.size)
    first = np.array([0, -1, 1, -2, 2])[:, None]
    best[:] = _nearest_in_rows(qy, qx, rows_at, tx, height, width, todo, first).min(0)
    near = 3
    while todo.size and near < height:
        bound = best[todo]
        reach = np.where(bound == _INT64_MAX, height,
                         _isqrt(np.where(bound == _INT64_MAX, 0, bound // span)))
        keep = reach >= near
        todo = todo[keep]
        if not todo.size:
            break
        far = np.minimum(reach[keep], 2 * near)
        count = 2 * (far - near + 1)  # rows +near, -near, +(near + 1), ... per query
        start = np.cumsum(count) - count
        j = np.arange(int(start[-1] + count[-1])) - np.repeat(start, count)
        dy = near + j // 2
        dy = np.where(j % 2 == 1, -dy, dy)
        key = _nearest_in_rows(qy, qx, rows_at, tx, height, width, np.repeat(todo, count),
                               dy)
        best[todo] = np.minimum(best[todo], np.minimum.reduceat(key, start))
        near = 2 * near + 1


def _nearest_by_transform(qy, qx, targets, best):
    """The same from an exact distance transform: only the offsets of exactly the nearest
    distance are looked at (queries that are targets themselves walk the shells)."""
    height, width = targets.shape
    span = height * width
    dy, dx, d2, start = sorted_offsets()
    limit = SEARCH_RADIUS * SEARCH_RADIUS
    source = np.where(targets, 0, 255).astype(np.uint8)
    distance = cv2.distanceTransform(source, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    s = np.rint(distance[qy, qx].astype(np.float64) ** 2).astype(np.int64)
    ring = np.flatnonzero((s > 0) & (s <= limit))
    if ring.size:
        # look up the offsets of exactly that length, on a copy padded so none leaves it
        shell = s[ring]
        pad = int(_isqrt(shell.max(keepdims=True))[0]) + 1
        wide = width + 2 * pad
        padded = np.pad(targets, pad).ravel()
        counts = start[shell + 1] - start[shell]
        first = np.cumsum(counts) - counts
        total = int(first[-1] + counts[-1])
        offset = np.repeat(start[shell] - first, counts) + np.arange(total)
        step = dy[: start[shell.max() + 1]] * wide + dx[: start[shell.max() + 1]]
        at = np.repeat((qy[ring] + pad) * wide + qx[ring] + pad, counts) + step.take(offset)
        position = np.where(padded.take(at), np.arange(total), total)
        first_hit = np.minimum.reduceat(position, first)
        found = first_hit < total
        at = at[first_hit[found]]
        best[ring[found]] = shell[found] * span + (at // wide - pad) * width + at % wide - pad
    pending = np.flatnonzero(s == 0)  # on a target: the nearest other one, shell by shell
    for shell in range(1, limit + 1):
        if not pending.size:
            break
        for j in range(start[shell], start[shell + 1]):
            r, c = qy[pending] + dy[j], qx[pending] + dx[j]
            inside = (r >= 0) & (r < height) & (c >= 0) & (c < width)
            hit = np.zeros(pending.size, bool)
            hit[inside] = targets[r[inside], c[inside]]
            best[pending[hit]] = shell * span + r[hit] * width + c[hit]
            pending = pending[~hit]
            if not pending.size:
                break
    return np.flatnonzero(best == _INT64_MAX)  # beyond the table: the caller visits rows


def nearest_pixels(rows: np.ndarray, cols: np.ndarray, targets: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """For each query pixel (rows[i], cols[i]), the nearest pixel of the bool image
    ``targets`` other than the query pixel itself (ties: row-major). Needs >= 2 targets, or
    1 target that is not a query pixel."""
    rows = np.asarray(rows, np.int64)
    cols = np.asarray(cols, np.int64)
    n = rows.size
    if n == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    targets = np.asarray(targets, bool)
    target_r, target_c = np.divmod(np.flatnonzero(targets), targets.shape[1])  # row-major
    if target_r.size == 0:
        raise ValueError("no target pixels")
    # the box that holds every target and every query: cropping to it changes no distance
    top = min(int(target_r[0]), int(rows.min()))
    bottom = max(int(target_r[-1]), int(rows.max())) + 1
    left = min(int(target_c.min()), int(cols.min()))
    right = max(int(target_c.max()), int(cols.max())) + 1
    height, width = bottom - top, right - left
    qy, qx = rows - top, cols - left
    tx = target_c - left
    cum = _prefix_counts((target_r - top) * (width + 1) + tx, height * (width + 1))
    rows_at = cum, cum[:: width + 1]  # prefix counts, and those at each row's start
    best = np.full(n, _INT64_MAX)
    # choose the cheaper method from a sample: rows cost (queries x rows to the answer),
    # the transform costs the box (tuned on one core: about 40 box pixels per query-row)
    sample = np.arange(0, n, max(n // 24, 1))
    probe = np.full(sample.size, _INT64_MAX)
    _nearest_by_rows(qy[sample], qx[sample], rows_at, tx, height, width, probe)
    reach = np.sqrt((probe // (height * width)).astype(np.float64))
    row_cost = n * float(np.mean(np.maximum(2 * reach + 1, 5)))
    if n > 64 and height * width < TRANSFORM_RATIO * row_cost:
        pending = _nearest_by_transform(qy, qx, targets[top:bottom, left:right], best)
        if pending.size:
            sub = np.full(pending.size, _INT64_MAX)
            _nearest_by_rows(qy[pending], qx[pending], rows_at, tx, height, width, sub)
            best[pending] = sub
    else:
        _nearest_by_rows(qy, qx, rows_at, tx, height, width, best)
    found = best != _INT64_MAX
    local = best % (height * width)
    return (np.where(found, local // width + top, rows),
            np.where(found, local % width + left, cols))
