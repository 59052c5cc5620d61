"""The k-nearest sums of :func:`paintlabel.grasp.neighbours.knn_sums` (the method is described
there): brackets of the k-th distance checked with row runs, walks of the annulus's offsets
where the set is dense, sorts of its pixels where it is sparse."""

from __future__ import annotations

import cv2
import numpy as np

from paintlabel.grasp.grid_runs import (
    _INT64_MAX,
    SEARCH_RADIUS,
    _isqrt,
    sorted_offsets,
)
from paintlabel.grasp.knn_annulus import _by_sorting, _by_walking, _Grid

# pixels are solved in levels: one per 5 x 5 tile first (brackets from box counts), then the
# rest, their first bracket predicted from the level before (more levels: coarser first)
LEVELS = (5,)
# a predicted level first tries √D ± max(a, b √D), (a, b) per predicted level
GUESS_MARGINS = ((0.4, 0.03),)
# a set filling at least _DENSE_FILL of its box is first walked offset by offset (as a
# dense set's k nearest mostly are the nearest offsets), up to d² <= _DENSE_REACH²
_DENSE_FILL = 0.05
_DENSE_REACH = 12
_FEW = 400  # at most this many pixels left: solved with box-count brackets alone


def _full_disk_kth(k: int) -> int:
    """d² of the k-th offset of the whole grid: no pixel's D is smaller."""
    radius = int(np.ceil(np.sqrt(k))) + 1
    _, _, d2, _ = sorted_offsets(max(radius, SEARCH_RADIUS))
    return int(d2[k - 1])


def _by_offsets(y, x, values, height, width, k, reach):
    """A dense set's k nearest by the offsets themselves: the first k (a disk of whole
    shells, summed by row runs of grids of counts and values, plus the first few offsets of
    the next shell) and then on through the sorted offsets in growing blocks, for the pixels
    still short of k, up to d² <= reach². Returns per pixel whether it got its k, D and the
    sum (exact for the integer values given)."""
    n = y.size
    dy, dx, d2, start = sorted_offsets()
    whole = int(d2[k - 1]) if start[d2[k - 1] + 1] == k else int(d2[k - 1]) - 1
    pad = max(reach, int(_isqrt(np.array([max(whole, 0)]))[0]) + 1)
    rows, stride = height + 2 * pad, width + 2 * pad + 1  # + 1: a leading empty column
    flat = (y + pad) * stride + (x + pad + 1)
    grid = np.zeros(rows * stride, np.complex128)  # 0 = no pixel of the set there
    grid[flat] = values
    occupied = np.zeros(rows * stride, np.int16)
    occupied[flat] = 1
    grid_runs = np.cumsum(grid.reshape(rows, stride), axis=1).ravel()
    count_runs = np.cumsum(occupied.reshape(rows, stride), axis=1, dtype=np.int16).ravel()
    sums = np.zeros(n, np.complex128)
    counts = np.zeros(n, np.int64)
    disk = int(start[whole + 1]) if whole >= 0 else 0
    radius = int(_isqrt(np.array([max(whole, 0)]))[0])
    for row in range(-radius, radius + 1):  # the disk of whole shells, row by row
        w = int(_isqrt(np.array([max(whole - row * row, 0)]))[0])
        right = flat + (row * stride + w)
        left = flat + (row * stride - w - 1)
        sums += grid_runs.take(right) - grid_runs.take(left)
        counts += count_runs.take(right) - count_runs.take(left)
    for j in range(disk, k):  # the first few offsets of the next shell
        at = flat + (dy[j] * stride + dx[j])
        sums += grid.take(at)
        counts += occupied.take(at)
    kth = np.full(n, int(d2[k - 1]))  # where all of the first k are there
    linear = dy * stride + dx
    active = np.flatnonzero(counts < k)
    position, size, end = k, 20, int(start[reach * reach + 1])
    while active.size and position < end:
        stop = min(position + size, end)
        at = flat[active, None] + linear[position:stop]
        here = occupied.take(at)
        hits = here.sum(axis=1)
        need = k - counts[active]
        gathered = grid.take(at)
        sums[active] += gathered.sum(axis=1)
        over = np.flatnonzero(hits >= need)  # these reach k in this block
        if over.size:
            running = np.cumsum(here[over], axis=1)
            excess = (running > need[over, None]) & (here[over] > 0)
            sums[active[over]] -= np.where(excess, gathered[over], 0).sum(axis=1)
            last = np.argmax(running >= need[over, None], axis=1)
            kth[active[over]] = d2[position + last]
        counts[active] += np.minimum(hits, need)
        active = active[counts[active] < k]
        position = stop
        size = size * 5 // 4
    done = np.ones(n, bool)
    done[active] = False
    return done, kth, sums


def _solve(grid: _Grid, qy, qx, lo, hi, safe_lo, safe_hi, k, values, prefix):
    """Per query location: D (the k-th nearest's d²) and, with ``values``, the sum over the
    k nearest. Tries lo <= D <= hi first; where that bracket misses, one three times as wide
    on the side the miss points to, then all of safe_lo <= D <= safe_hi on that side (which
    must hold)."""
    q = qy.size
    kth = np.zeros(q, np.int64)
    sums = np.zeros(q, np.complex128)
    lo, hi = lo.copy(), hi.copy()
    todo = np.arange(q)
    for attempt in range(3):
        sub_y, sub_x, sub_lo, sub_hi = qy[todo], qx[todo], lo[todo], hi[todo]
        found_runs = grid.runs(sub_y, sub_x, sub_lo, sub_hi, k, prefix)
        inside, inside_sum, ok, sort = (found_runs.inside, found_runs.inside_sum,
                                        found_runs.ok, found_runs.sort)
        need = k - inside
        chosen = np.flatnonzero(sort)
        if chosen.size:
            found, extra = _by_sorting(grid, sub_x, sub_lo, sub_hi, need, found_runs.segments,
                                       chosen, values)
            kth[todo[chosen]] = found
            sums[todo[chosen]] = inside_sum[chosen] + extra
        walked = np.flatnonzero(ok & ~sort)
        if walked.size:
            found, extra = _by_walking(grid, sub_y[walked], sub_x[walked], sub_lo[walked],
                                       sub_hi[walked], need[walked], values)
            kth[todo[walked]] = found
            sums[todo[walked]] = inside_sum[walked] + extra
        missed = np.flatnonzero(~ok)
        if not missed.size:
            break
        if attempt == 2:
            raise AssertionError("a safe k-NN bracket did not hold")  # pragma: no cover
        below = inside[missed] >= k  # D < lo: look below lo; else D > hi: above hi
        retry = todo[missed]
        old_lo, old_hi = lo[retry], hi[retry]
        if attempt == 0:  # three times the width in √D, within the safe bracket
            step = 2 * (np.sqrt(old_hi) - np.sqrt(old_lo)) + 0.5
            wide_lo = np.floor(np.maximum(np.sqrt(old_lo) - step, 0) ** 2).astype(np.int64)
            wide_hi = np.ceil((np.sqrt(old_hi) + step) ** 2).astype(np.int64)
            new_lo = np.where(below, np.maximum(wide_lo, safe_lo[retry]), old_hi + 1)
            new_hi = np.where(below, old_lo - 1, np.minimum(wide_hi, safe_hi[retry]))
        else:
            new_lo = np.where(below, safe_lo[retry], old_hi + 1)
            new_hi = np.where(below, old_lo - 1, safe_hi[retry])
        lo[retry], hi[retry] = new_lo, np.maximum(new_hi, new_lo)
        todo = retry
    return kth, sums


def _representatives(y, x, s, tiles_y, tiles_x, solved):
    """Per pixel its s x s tile, and per tile (dense ids) its representative pixel or -1: a
    solved pixel if the tile has one, else the one nearest the tile's centre (L1; ties: the
    first in row-major order)."""
    n = y.size
    tile = (y // s) * tiles_x + x // s
    centre = s // 2
    score = np.where(solved, 0, 1 + np.abs(y % s - centre) + np.abs(x % s - centre))
    best = np.full(tiles_y * tiles_x, _INT64_MAX)
    np.minimum.at(best, tile, score * n + np.arange(n))
    rep = np.where(best == _INT64_MAX, -1, best % n)
    return tile, rep


def _predict(y, x, tile, tiles_y, tiles_x, rep, root, queries):
    """√D predicted at the pixels ``queries`` from the solved representatives (``root`` = √D
    per pixel, valid at the representatives) of their tiles and the 8 around: the own
    representative's value plus the least-squares slope to the others. Also the own one's
    value and distance (a safe, Lipschitz bracket)."""
    wide = tiles_x + 2  # tile grid padded by one empty tile on every side
    tiles = np.flatnonzero(rep >= 0)
    at = (tiles // tiles_x + 1) * wide + tiles % tiles_x + 1
    ry = np.zeros((tiles_y + 2) * wide)
    rx, rr, present = ry.copy(), ry.copy(), ry.copy()
    ry[at], rx[at], rr[at], present[at] = y[rep[tiles]], x[rep[tiles]], root[rep[tiles]], 1
    around = at[:, None] + np.array([-wide - 1, -wide, -wide + 1, -1, 1, wide - 1, wide,
                                     wide + 1])
    there = present.take(around)  # 0 where the neighbouring tile has no representative
    du_y = (ry.take(around) - ry[at][:, None]) * there
    du_x = (rx.take(around) - rx[at][:, None]) * there
    dr = (rr.take(around) - rr[at][:, None]) * there
    a_yy, a_yx, a_xx = (du_y * du_y).sum(1), (du_y * du_x).sum(1), (du_x * du_x).sum(1)
    b_y, b_x = (du_y * dr).sum(1), (du_x * dr).sum(1)
    det = a_yy * a_xx - a_yx * a_yx
    solvable = det > 1e-9 * np.maximum(a_yy * a_xx, 1)
    with np.errstate(divide="ignore", invalid="ignore"):  # unsolvable: one axis, or none
        g_y = np.where(solvable, (a_xx * b_y - a_yx * b_x) / det,
                       np.where(a_yy > 0, b_y / a_yy, 0))
        g_x = np.where(solvable, (a_yy * b_x - a_yx * b_y) / det,
                       np.where(a_xx > 0, b_x / a_xx, 0))
    slope_y = np.zeros(rep.size)
    slope_x = np.zeros(rep.size)
    slope_y[tiles], slope_x[tiles] = np.clip(g_y, -1, 1), np.clip(g_x, -1, 1)
    tile = tile[queries]
    rep_of = rep[tile]
    off_y, off_x = y[queries] - y[rep_of], x[queries] - x[rep_of]
    own = root[rep_of]
    return own + slope_y[tile] * off_y + slope_x[tile] * off_x, own, np.hypot(off_y, off_x)


def _box_brackets(y, x, height, width, qy, qx, k, floor):
    """Safe brackets (h − 1)² < D <= 2 h² from box counts: h the least half-side whose box
    around the query holds k pixels (an integral image, bisection)."""
    occupied = np.zeros((height, width), np.uint8)
    occupied[y, x] = 1
    integral = cv2.integral(occupied).ravel()  # (height + 1) x (width + 1), int32
    stride = width + 1
    h_lo = np.full(qy.size, max(int(np.ceil((np.sqrt(k) - 1) / 2)) - 1, -1), np.int64)
    h_hi = np.full(qy.size, max(height, width), np.int64)  # box(h_hi) >= k; box(h_lo) < k
    while True:
        open_ = np.flatnonzero(h_hi - h_lo > 1)
        if not open_.size:
            break
        mid = (h_lo[open_] + h_hi[open_]) // 2
        cy, cx = qy[open_], qx[open_]
        y0 = np.maximum(cy - mid, 0) * stride
        y1 = np.minimum(cy + mid + 1, height) * stride
        x0, x1 = np.maximum(cx - mid, 0), np.minimum(cx + mid + 1, width)
        count = (integral.take(y1 + x1) - integral.take(y0 + x1) - integral.take(y1 + x0)
                 + integral.take(y0 + x0))
        enough = count >= k
        h_hi[open_[enough]] = mid[enough]
        h_lo[open_[~enough]] = mid[~enough]
    lo = np.maximum(np.where(h_hi > 0, (h_hi - 1) ** 2 + 1, 0), floor)
    return lo, np.maximum(2 * h_hi * h_hi, lo)


def knn_sums(rows: np.ndarray, cols: np.ndarray, values: np.ndarray, shape: tuple[int, int],
             k: int) -> np.ndarray:
    """For each pixel i of the set (given in row-major order), the sum of ``values`` (complex,
    finite, one per pixel) over its k nearest pixels of the same set, itself included: the
    exact sum of the values rounded to a step of 2^(e - b), with 2^e the power of two just
    above their largest component and b = min(40, 52 - bit length of n) (2^-38 for 5 000
    unit vectors)."""
    del shape  # the set's own bounding box is all that matters
    rows = np.asarray(rows, np.int64)
    cols = np.asarray(cols, np.int64)
    values = np.asarray(values, np.complex128)
    n = rows.size
    if k < 1:
        raise ValueError(f"k must be at least 1 (got {k})")
    if n == 0:
        return np.zeros(0, np.complex128)
    if k >= n:  # every pixel's k nearest are the whole set
        return np.full(n, values.sum())
    top, left = int(rows.min()), int(cols.min())
    y, x = rows - top, cols - left
    height, width = int(y.max()) + 1, int(x.max()) + 1
    floor = _full_disk_kth(k)
    # exact sums: the values on a grid of a power of two, so that every sum below is of
    # integers under 2^53 (exact in float64, in any order): equal sets give equal sums
    largest = float(np.max(np.abs(np.concatenate([values.real, values.imag]))))
    if not np.isfinite(largest):
        raise ValueError("values must be finite")
    if largest == 0:
        return np.zeros(n, np.complex128)
    scale = float(2.0 ** (min(40, 52 - int(n).bit_length()) - np.frexp(largest)[1]))
    values = np.round(values.real * scale) + 1j * np.round(values.imag * scale)
    prefix = np.concatenate([[0], np.cumsum(values)])
    solved = np.zeros(n, bool)
    root = np.zeros(n)  # √D where solved
    sums = np.zeros(n, np.complex128)
    near = min(_DENSE_REACH, SEARCH_RADIUS)
    if n >= _DENSE_FILL * height * width and sorted_offsets()[3][near * near + 1] > k:
        # dense: the offsets themselves, the nearest first
        solved, kth, sums = _by_offsets(y, x, values, height, width, k, near)
        if solved.all():
            return sums / scale
        root = np.sqrt(kth.astype(np.float64))
        floor = max(floor, near * near + 1)  # the rest have D beyond
    previous = None  # (tiles_y, tiles_x, tile, rep) of the level before
    # a few pixels left (a dense set's far ones): box-count brackets for all, no guesses
    levels = LEVELS if n - int(np.count_nonzero(solved)) > _FEW else ()
    for level, s in enumerate((*levels, 1)):
        if s > 1:
            shape_tiles = (height // s + 1, width // s + 1)
            tile, rep = _representatives(y, x, s, *shape_tiles, solved)
            queries = rep[rep >= 0]
            queries = queries[~solved[queries]]
        else:
            queries = np.flatnonzero(~solved)
        if previous is None:  # the first level: safe brackets from box counts, no guess
            lo, hi = _box_brackets(y, x, height, width, y[queries], x[queries], k, floor)
            safe_lo, safe_hi = lo, hi
            # pad the grid for every later disk: a pixel's reach is at most its tile
            # representative's plus their distance
            reach = int(_isqrt(hi).max(initial=0)) + 2 * s
            grid = _Grid(y, x, height, width, max(min(reach, SEARCH_RADIUS), 1))
        else:
            guess, own, delta = _predict(y, x, previous[2], *previous[:2], previous[3], root,
                                         queries)
            margin_a, margin_b = GUESS_MARGINS[level - 1]
            margin = np.maximum(margin_a, margin_b * guess)
            safe_lo = np.maximum(np.floor(np.maximum(own - delta, 0) ** 2 - 1e-6)
                                 .astype(np.int64), floor)
            safe_hi = np.maximum(np.ceil((own + delta) ** 2 + 1e-6).astype(np.int64), safe_lo)
            lo = np.floor(np.maximum(guess - margin, 0) ** 2).astype(np.int64)
            hi = np.ceil((guess + margin) ** 2).astype(np.int64)
            lo = np.clip(lo, safe_lo, safe_hi)
            hi = np.clip(hi, lo, safe_hi)
        if queries.size:
            kth, found = _solve(grid, y[queries], x[queries], lo, hi, safe_lo, safe_hi, k,
                                values, prefix)
            solved[queries] = True
            root[queries] = np.sqrt(kth.astype(np.float64))
            sums[queries] = found
        if s > 1:
            previous = (*shape_tiles, tile, rep)
    return sums / scale


