"""Exact nearest-pixel searches on a pixel grid, with every tie broken by row-major order.

Pixels sit on a grid, so squared distances are integers and ties are common; the rule here is
the one a brute-force reference with a stable sort would follow: nearer first, then the
pixel with the smaller row, then the smaller column. For a fixed pixel p, the row-major order
of its neighbours p + o equals the lexicographic order of the offsets o, so one global list
of offsets sorted by (squared length, dy, dx) is the neighbour order of every pixel at once.

Two searches use it:

* :func:`nearest_pixels` — for each query pixel, the nearest pixel of a set other than
  itself. An exact Euclidean distance transform (OpenCV's ``DIST_MASK_PRECISE``) gives the
  squared distance, and only the few offsets of exactly that length are looked at.
* :func:`knn_sums` — for each pixel of a set, the sum of a per-pixel complex value over its
  k nearest pixels of the same set (itself included): the first k occupied offsets. The first
  k offsets are always all needed; they are a disk plus a few, summed from running sums along
  the rows. The rest of the walk is done in small blocks for the pixels that are still short.

Both fall back to a brute-force search for the rare pixel whose answer lies beyond
``SEARCH_RADIUS`` pixels, so the result is exact for any input.
"""

from __future__ import annotations

from functools import lru_cache

import cv2
import numpy as np

SEARCH_RADIUS = 48  # offsets looked up directly; farther answers use the brute-force path
_WALK_BLOCK = 20  # offsets in the first step after the first k
_WALK_GROWTH_NUM, _WALK_GROWTH_DEN = 5, 4  # each step grows by this ratio (tuned)


@lru_cache(maxsize=2)
def sorted_offsets(radius: int = SEARCH_RADIUS):
    """(dy, dx, d2) int64 arrays of every offset with d2 <= radius², sorted by (d2, dy, dx),
    and ``start`` such that the offsets of squared length s are ``start[s]:start[s + 1]``."""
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


def nearest_pixels(rows: np.ndarray, cols: np.ndarray, targets: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """For each query pixel (rows[i], cols[i]), the nearest pixel of the bool image
    ``targets`` other than the query pixel itself (ties: row-major). Needs >= 2 targets, or
    1 target that is not a query pixel."""
    height, width = targets.shape
    n = rows.size
    found_r = np.full(n, -1, np.int64)
    found_c = np.full(n, -1, np.int64)
    if n == 0:
        return found_r, found_c
    dy, dx, d2, start = sorted_offsets()
    limit = SEARCH_RADIUS * SEARCH_RADIUS
    # Exact squared distance from each query pixel to the nearest target (0 on a target),
    # from a distance transform of the box that holds every target and every query: all
    # targets are inside it, so cropping changes no distance.
    target_rows = np.flatnonzero(targets.any(axis=1))
    target_cols = np.flatnonzero(targets.any(axis=0))
    top = min(int(target_rows[0]), int(rows.min()))
    bottom = max(int(target_rows[-1]), int(rows.max())) + 1
    left = min(int(target_cols[0]), int(cols.min()))
    right = max(int(target_cols[-1]), int(cols.max())) + 1
    source = np.where(targets[top:bottom, left:right], 0, 255).astype(np.uint8)
    distance = cv2.distanceTransform(source, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    s = np.rint(distance[rows - top, cols - left].astype(np.float64) ** 2).astype(np.int64)

    # queries off the target set: look only at the offsets of exactly that length
    ring = np.flatnonzero((s > 0) & (s <= limit))
    if ring.size:
        counts = start[s[ring] + 1] - start[s[ring]]
        owner = np.repeat(np.arange(ring.size), counts)
        first = np.repeat(np.cumsum(counts) - counts, counts)
        offset = start[s[ring]][owner] + (np.arange(owner.size) - first)
        r = rows[ring][owner] + dy[offset]
        c = cols[ring][owner] + dx[offset]
        inside = (r >= 0) & (r < height) & (c >= 0) & (c < width)
        hit = np.zeros(owner.size, bool)
        hit[inside] = targets[r[inside], c[inside]]
        position = np.where(hit, np.arange(owner.size), owner.size)
        first_hit = np.minimum.reduceat(position, np.cumsum(counts) - counts)
        ok = first_hit < owner.size
        found_r[ring[ok]] = r[first_hit[ok]]
        found_c[ring[ok]] = c[first_hit[ok]]

    # queries on the target set (their own pixel does not count): walk the shells outward
    on = np.flatnonzero(s == 0)
    if on.size:
        pending = on
        for shell in range(1, limit + 1):
            lo, hi = start[shell], start[shell + 1]
            if lo == hi:
                continue
            for j in range(lo, hi):
                r = rows[pending] + dy[j]
                c = cols[pending] + dx[j]
                inside = (r >= 0) & (r < height) & (c >= 0) & (c < width)
                hit = np.zeros(pending.size, bool)
                hit[inside] = targets[r[inside], c[inside]]
                found_r[pending[hit]] = r[hit]
                found_c[pending[hit]] = c[hit]
                pending = pending[~hit]
                if not pending.size:
                    break
            if not pending.size:
                break

    missing = np.flatnonzero(found_r < 0)
    if missing.size:
        target_r, target_c = np.nonzero(targets)
        for i in missing:
            d = (target_r - rows[i]) ** 2 + (target_c - cols[i]) ** 2
            d[(target_r == rows[i]) & (target_c == cols[i])] = np.iinfo(np.int64).max
            best = int(np.argmin(d))  # nonzero() is row-major: argmin keeps the first tie
            found_r[i], found_c[i] = target_r[best], target_c[best]
    return found_r, found_c


@lru_cache(maxsize=8)
def _head_runs(k: int):
    """The first k sorted offsets as row runs plus a remainder: the offsets of every shell
    that fits whole form a disk — per row dy one run of columns [-w, w] — and the first few
    offsets of the next shell are looked up one by one."""
    dy, dx, d2, start = sorted_offsets()
    whole = int(d2[k - 1]) if start[d2[k - 1] + 1] == k else int(d2[k - 1]) - 1
    disk = start[whole + 1] if whole >= 0 else 0
    reach = int(np.floor(np.sqrt(max(whole, 0))))
    run_dy = np.arange(-reach, reach + 1)
    run_w = np.floor(np.sqrt(np.maximum(whole - run_dy * run_dy, 0))).astype(np.int64)
    return run_dy, run_w, dy[disk:k], dx[disk:k]


def knn_sums(rows: np.ndarray, cols: np.ndarray, values: np.ndarray, shape: tuple[int, int],
             k: int) -> np.ndarray:
    """For each pixel i of the set (given in row-major order), the sum of ``values`` (complex,
    one per pixel) over its k nearest pixels of the same set, itself included."""
    n = rows.size
    pad = SEARCH_RADIUS
    # work in the set's bounding box, padded so that no offset leaves it
    top, left = int(rows.min()), int(cols.min())
    height = int(rows.max()) - top + 1 + 2 * pad
    stride = int(cols.max()) - left + 1 + 2 * pad + 1  # + 1: a leading column of zeros
    local_r = rows - top + pad
    local_c = cols - left + pad + 1
    grid = np.zeros((height, stride), np.complex128)  # 0 = no pixel of the set there
    grid[local_r, local_c] = values
    occupied = np.zeros((height, stride), np.int16)  # a row holds fewer than 32768 pixels
    occupied[local_r, local_c] = 1
    # The first k offsets are all needed by every pixel (even a fully surrounded one needs
    # exactly those). Most of them form a disk, summed row by row from running sums along
    # the rows: two lookups per row instead of one per offset.
    run_dy, run_w, extra_dy, extra_dx = _head_runs(k)
    grid_runs = np.cumsum(grid, axis=1).ravel()
    count_runs = np.cumsum(occupied, axis=1, dtype=np.int16).ravel()
    flat = local_r * stride + local_c
    sums = np.zeros(n, np.complex128)
    counts = np.zeros(n, np.int64)
    for row_offset, w in zip(run_dy, run_w, strict=True):
        hi = flat + (row_offset * stride + w)
        lo = flat + (row_offset * stride - w - 1)
        sums += grid_runs[hi] - grid_runs[lo]
        counts += count_runs[hi] - count_runs[lo]
    grid_flat = grid.ravel()
    occupied_flat = occupied.ravel()
    for row_offset, col_offset in zip(extra_dy, extra_dx, strict=True):
        sums += grid_flat[flat + (row_offset * stride + col_offset)]
        counts += occupied_flat[flat + (row_offset * stride + col_offset)]
    # The rest: walk on through the sorted offsets in growing blocks, for the pixels still
    # short of k; where a pixel reaches k inside a block, the hits past its k-th are taken
    # back out of the block's sum.
    dy, dx, _, _ = sorted_offsets()
    linear = dy * stride + dx
    active = np.flatnonzero(counts < k)
    position, size = k, _WALK_BLOCK
    while active.size and position < linear.size:
        index = flat[active, None] + linear[None, position:position + size]
        occupied_here = occupied_flat[index]
        hits = occupied_here.sum(axis=1)
        need = k - counts[active]
        gathered = grid_flat[index]
        sums[active] += gathered.sum(axis=1)
        over = np.flatnonzero(hits > need)
        if over.size:
            running = np.cumsum(occupied_here[over], axis=1)
            excess = (running > need[over, None]) & (occupied_here[over] > 0)
            sums[active[over]] -= np.where(excess, gathered[over], 0).sum(axis=1)
        counts[active] += np.minimum(hits, need)
        active = active[counts[active] < k]
        position += size
        size = size * _WALK_GROWTH_NUM // _WALK_GROWTH_DEN
    if active.size:  # neighbours beyond the search radius: brute force, same tie rule
        order_key = rows * shape[1] + cols  # row-major index, the tie-breaker
        for i in active:
            d = (rows - rows[i]) ** 2 + (cols - cols[i]) ** 2
            nearest = np.lexsort((order_key, d))[:k]
            sums[i] = values[nearest].sum()
    return sums
