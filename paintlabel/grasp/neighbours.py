"""Exact nearest-pixel searches on a pixel grid, with every tie broken by row-major order.

Pixels sit on a grid, so squared distances are integers and ties are common; the rule here is
the one a brute-force reference with a stable sort would follow: nearer first, then the
pixel with the smaller row, then the smaller column — the key (d², row, col). For a fixed
pixel p the row-major order of its neighbours p + o is the lexicographic order of the offsets
o, so one list of offsets sorted by (d², dy, dx) (:func:`sorted_offsets`) is the neighbour
order of every pixel at once.

Both searches read a set through **row runs**: with the set listed in row-major order, a
prefix count over a padded grid that holds it (``cum[f]``: how many of its pixels lie before
flat position f) turns "the pixels of row y between columns a and b" into the index range
``cum[flat(y, a)]:cum[flat(y, b + 1)]`` — two lookups however many pixels the run holds, and
with cumulative values, their sum. A disk is 2r + 1 runs (rows +dy and -dy share widths), so
the cost follows the rows a disk spans, not its area nor the pixels in it, and there is no
search radius: a 1 px edge whose k nearest lie 50 px away is no special case.

* :func:`knn_sums` — for each pixel of a set, the sum of a per-pixel complex value over its k
  nearest pixels of the same set (itself included). Let D(p) be the squared distance of the
  k-th nearest: the k nearest are the pixels at d² < D plus the first few at d² = D in
  offset order. Given integers lo <= hi, one pass of row runs counts and sums the pixels at
  d² < lo and counts the *annulus* lo <= d² <= hi; when inside < k <= inside + annulus the
  bracket holds D, and the missing k − inside are the smallest of the annulus by
  (d², row, col): found by walking the annulus's offsets in order where the set is dense, or
  by sorting its pixels (listed from the same runs) where it is sparse. So a bracket may be
  a guess, checked as it is used:

  1. one pixel per 5 x 5 tile (``LEVELS``) gets a safe bracket from box counts (an integral
     image): with h the least half-side whose box holds k pixels, (h − 1)² < D <= 2 h²;
  2. √D is 1-Lipschitz (|√D(p) − √D(q)| <= |p − q|): the tile's solved pixel brackets every
     other pixel of the tile safely, but widely; each first tries a thin bracket, √D
     predicted from the solved pixels of its tile and the 8 around it (their least-squares
     plane) ± ``GUESS_MARGINS``, then, where the check says the guess missed and on which
     side, a three times wider one, then the safe one on that side.

  No D is below the k-th offset's d² (a full disk). A dense set (filling ``_DENSE_FILL`` of
  its box, as ground-truth bands do) is first taken the direct way: the first k offsets (a
  disk of row runs over grids of counts and values) and then the next ones in order, in
  growing blocks, up to ``_DENSE_REACH`` px; only the pixels whose k nearest lie farther go
  on to the brackets (when few, all from box counts). The values are first rounded to a
  fine grid (a power of two; 3.6e-12 for 5 000 unit vectors), so that every sum is of
  integers under 2^53: exact in float64, in any order — two pixels with the same k nearest
  get the same sum to the last bit, and an argmin over them keeps the row-major rule.
* :func:`nearest_pixels` — for each query pixel, the nearest pixel of a set other than
  itself. Two exact methods, the cheaper chosen from a sample of the queries: rows visited
  outward (|dy| <= 2, then blocks twice as far) with the nearest set pixel on either side of
  the query's column one lookup away, a query done once dy² exceeds its best d² (cost: the
  queries times the rows to their answer); or OpenCV's exact Euclidean distance transform of
  the box that holds everything, then only the offsets of exactly that length (cost: the
  box).
"""

from __future__ import annotations

from functools import lru_cache

import cv2
import numpy as np

SEARCH_RADIUS = 64  # offsets tabulated: walks, and the distance-transform lookups, stay inside
# pixels are solved in levels: one per 5 x 5 tile first (brackets from box counts), then the
# rest, their first bracket predicted from the level before (more levels: coarser first)
LEVELS = (5,)
# a predicted level first tries √D ± max(a, b √D), (a, b) per predicted level
GUESS_MARGINS = ((0.4, 0.03),)
WALK_RATIO = 3  # walk the annulus's offsets when they are at most this many times its pixels
_CHUNK = 1 << 15  # (query, row) cells per vectorised step: the arrays stay in cache
# nearest_pixels uses the distance transform when its box has fewer pixels than this many
# times the (query, row) cells the row search would visit (timed on one core)
TRANSFORM_RATIO = 1.4
_INT64_MAX = np.iinfo(np.int64).max
_KEY_BITS = 63  # (query, d² − lo, pixel) packed in one int64 when they fit, else lexsort
_UINT16_COUNTS = 1 << 16  # prefix counts are uint16 below this many pixels, else int32
_FIRST_WALK = 8  # offsets in a walk's first step
# a set filling at least _DENSE_FILL of its box is first walked offset by offset (as a
# dense set's k nearest mostly are the nearest offsets), up to d² <= _DENSE_REACH²
_DENSE_FILL = 0.05
_DENSE_REACH = 12
_FEW = 400  # at most this many pixels left: solved with box-count brackets alone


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


def _full_disk_kth(k: int) -> int:
    """d² of the k-th offset of the whole grid: no pixel's D is smaller."""
    radius = int(np.ceil(np.sqrt(k))) + 1
    _, _, d2, _ = sorted_offsets(max(radius, SEARCH_RADIUS))
    return int(d2[k - 1])


class _Grid:
    """A pixel set (local coordinates ``y``, ``x`` of a height x width box, row-major) as
    prefix counts over that box padded by ``pad`` on every side and one more empty column:
    a disk of radius <= pad around any point of the box needs no clipping."""

    def __init__(self, y: np.ndarray, x: np.ndarray, height: int, width: int, pad: int):
        self.y, self.x = y, x
        self.pad = pad
        self.stride = width + 2 * pad + 1
        self.rows = height + 2 * pad
        self.cum = _prefix_counts((y + pad) * self.stride + (x + pad), self.rows * self.stride)
        self._steps = np.zeros(0, np.int64)

    def flat(self, qy, qx):
        return (qy + self.pad) * self.stride + (qx + self.pad)

    def steps(self, count: int) -> np.ndarray:
        """The first ``count`` sorted offsets as flat steps on this grid."""
        if self._steps.size < count:
            dy, dx, _, _ = sorted_offsets()
            self._steps = dy[:count] * self.stride + dx[:count]
        return self._steps

    def runs(self, qy, qx, lo, hi, k, prefix):
        """Row runs of the brackets lo <= D <= hi around (qy, qx): per query the count (and,
        with ``prefix`` — cumulative values — the value sum) of the pixels at d² < lo, the
        count in the annulus, whether the bracket is valid, and whether its annulus is to be
        sorted (else walked); for those, its pixels as row segments (query, first index,
        length, dy)."""
        q = qy.size
        out = _Runs(q)
        limit = self.pad * self.pad
        _, _, _, start = sorted_offsets()
        walkable = hi <= limit
        area = np.where(walkable, start[np.where(walkable, hi, 0) + 1]
                        - start[np.minimum(lo, limit)], _INT64_MAX)
        reach = _isqrt(hi)
        far = reach > self.pad
        for chosen, clip in ((np.flatnonzero(~far), False), (np.flatnonzero(far), True)):
            if not chosen.size:
                continue
            # the queries in chunks of about _CHUNK cells
            width = reach[chosen] + 1
            ends = np.cumsum(width)
            cuts = np.searchsorted(ends, np.arange(_CHUNK, int(ends[-1]), _CHUNK), "right")
            for a, b in zip(np.r_[0, cuts], np.r_[cuts, chosen.size], strict=True):
                if b > a:
                    part = chosen[a:b]
                    self._cells(part, width[a:b], reach[part], qy[part], qx[part], lo[part],
                                hi[part], k, prefix, area[part], clip, out)
        out.ok = (out.inside < k) & (out.inside + out.annulus >= k)
        return out

    def _cells(self, part, width, reach, qy, qx, lo, hi, k, prefix, area, clip, out):
        # one cell per (query, |dy|): rows +dy and -dy have the same run widths; the row
        # dy = 0 is visited twice and taken back out once at the end
        first = np.cumsum(width) - width
        total = int(first[-1] + width[-1])
        dy = np.arange(total) - np.repeat(first, width)
        dy2 = dy * dy
        offset, left, right = _run_tables(
            self.pad if not clip else 1 << (int(reach.max()) - 1).bit_length())
        t_in = np.repeat(lo - 1 + offset, width) - dy2  # inside: d² <= lo - 1
        t_out = np.repeat(hi + offset, width) - dy2
        shifts = left.take(t_out), left.take(t_in), right.take(t_in), right.take(t_out)
        cum = self.cum
        rows = []
        if not clip:
            centre = np.repeat(self.flat(qy, qx), width)
            step = dy * self.stride
        for sign in (1, -1):
            if not clip:  # the padded grid holds every run
                base = centre + step if sign > 0 else centre - step
                rows.append([cum.take(base + shift) for shift in shifts])
            else:  # a far reach (a small piece whose k nearest lie on other pieces): clip
                row = np.clip(np.repeat(qy + self.pad, width) + sign * dy, 0,
                              self.rows - 1) * self.stride
                col = np.repeat(qx + self.pad, width)
                last = self.stride - 1
                rows.append([cum.take(row + np.clip(col + shift, 0, last)) for shift in shifts])
        (i0, i1, i2, i3), (j0, j1, j2, j3) = rows
        # (counts in the prefix's small dtype, per cell; per query as int64) the row dy = 0
        # is counted by both signs: once taken back out
        inside = (np.add.reduceat((i2 - i1) + (j2 - j1), first, dtype=np.int64)
                  - (i2 - i1)[first])
        annulus = (np.add.reduceat((i3 - i0) + (j3 - j0), first, dtype=np.int64)
                   - (i3 - i0)[first] - inside)
        out.inside[part] = inside
        out.annulus[part] = annulus
        ends = prefix.take(i2) - prefix.take(i1)
        out.inside_sum[part] = (np.add.reduceat(ends + prefix.take(j2) - prefix.take(j1), first)
                                - ends[first])
        to_sort = (inside < k) & (inside + annulus >= k) & (area > WALK_RATIO * annulus)
        out.sort[part] = to_sort
        if to_sort.any():
            keep = np.repeat(to_sort, width) if not to_sort.all() else None
            owner = None
            for sign, (a0, a1, a2, a3) in ((1, rows[0]), (-1, rows[1])):
                if sign < 0:  # the row dy = 0 once
                    keep = dy > 0 if keep is None else keep & (dy > 0)
                for begin, end in ((a0, a1), (a2, a3)):
                    hit = begin != end
                    if keep is not None:
                        hit &= keep
                    hit = np.flatnonzero(hit)
                    if hit.size:
                        if owner is None:
                            owner = np.repeat(part, width)
                        begin = begin[hit]
                        out.segments.append((owner[hit], begin, end[hit] - begin,
                                             sign * dy[hit]))


class _Runs:
    """What :meth:`_Grid.runs` finds, per query."""

    def __init__(self, q: int):
        self.inside = np.zeros(q, np.int64)
        self.annulus = np.zeros(q, np.int64)
        self.inside_sum = np.zeros(q, np.complex128)
        self.sort = np.zeros(q, bool)
        self.ok = None
        self.segments = []


def _by_sorting(grid: _Grid, qx, lo, hi, need, segments, chosen, values):
    """For the queries ``chosen`` (the owners of ``segments``): the ``need`` smallest of their
    annulus pixels by (d², row, col) — the last one's d² and, with ``values``, their sum."""
    q = lo.size
    owner, begin, length, dy = (np.concatenate(part) for part in zip(*segments, strict=True))
    length = length.astype(np.int64)
    total = int(length.sum())
    first = np.cumsum(length) - length
    index = np.repeat(begin.astype(np.int64) - first, length) + np.arange(total)
    # key = (query, d² − lo, pixel index) packed in one int64: its order is the tie rule
    d_bits = max(int((hi[chosen] - lo[chosen]).max()).bit_length(), 1)
    i_bits = max(int(grid.y.size).bit_length(), 1)
    if d_bits + i_bits + max(int(q).bit_length(), 1) <= _KEY_BITS:
        segment_key = (owner << (d_bits + i_bits)) + ((dy * dy - lo.take(owner)) << i_bits)
        dx = grid.x.take(index) - np.repeat(qx.take(owner), length)
        key = np.repeat(segment_key, length) + ((dx * dx) << i_bits) + index
        key.sort()
        index = key & ((1 << i_bits) - 1)
        relative = (key >> i_bits) & ((1 << d_bits) - 1)
    else:  # keys too wide for one int64 (huge images): a lexicographic sort
        dx = grid.x.take(index) - np.repeat(qx.take(owner), length)
        relative = np.repeat(dy * dy - lo.take(owner), length) + dx * dx
        order = np.lexsort((index, relative, np.repeat(owner, length)))
        relative, index = relative[order], index[order]
    counts = np.bincount(owner, length, minlength=q).astype(np.int64)
    block = (np.cumsum(counts) - counts)[chosen]
    need = need[chosen]
    kth = relative[block + need - 1] + lo[chosen]
    picked_first = np.cumsum(need) - need
    picked = np.repeat(block - picked_first, need) + np.arange(int(need.sum()))
    return kth, np.add.reduceat(values.take(index[picked]), picked_first)


def _by_walking(grid: _Grid, qy, qx, lo, hi, need, values):
    """The same by walking the annulus's offsets in order (row runs not needed): the
    ``need``-th occupied one's d² and, with ``values``, the sum over the first ``need``. The
    walks go in steps of 8, 16, 32, ... offsets, the later ones only where the earlier fell
    short."""
    _, _, d2, start = sorted_offsets()
    begin = start[lo]
    length = start[hi + 1] - begin
    q = lo.size
    kth = np.zeros(q, np.int64)
    sums = np.zeros(q, np.complex128)
    steps = grid.steps(int(start[hi + 1].max()))
    flat = grid.flat(qy, qx)
    need = need.copy()
    done_length = np.zeros(q, np.int64)
    todo = np.arange(q)
    step = _FIRST_WALK
    while todo.size:  # growing steps: a dense set's need is usually met in the first
        size = np.minimum(step, length[todo] - done_length[todo])
        if not size.any():  # a valid bracket's annulus holds them all
            raise AssertionError("a k-NN walk ran past its annulus")  # pragma: no cover
        found, last, partial = _walk(grid.cum, steps, d2, flat[todo],
                                     begin[todo] + done_length[todo], size, need[todo],
                                     values)
        sums[todo] += partial
        done = found == need[todo]
        kth[todo[done]] = last[done]
        need[todo] -= found
        done_length[todo] += size
        todo = todo[~done]
        step *= 2
    return kth, sums


def _walk(cum, steps, d2, flat, begin, length, need, values):
    """Walk ``length`` sorted offsets from ``begin`` around each flat position: how many of
    the first ``need`` occupied ones it met, the d² of the last of them, and their value
    sum."""
    q = flat.size
    found = np.zeros(q, np.int64)
    last = np.zeros(q, np.int64)
    partial = np.zeros(q, np.complex128)
    ends = np.cumsum(length)
    cuts = np.searchsorted(ends, np.arange(_CHUNK, int(ends[-1]) if q else 0, _CHUNK), "right")
    for a, b in zip(np.r_[0, cuts], np.r_[cuts, q], strict=True):
        size = length[a:b]
        total = int(size.sum())
        if not total:
            continue
        first = np.cumsum(size) - size
        position = np.repeat(begin[a:b] - first, size) + np.arange(total)
        at = np.repeat(flat[a:b], size) + steps.take(position)
        index = cum.take(at)
        occupied = cum.take(at + 1) - index
        running = np.cumsum(occupied)
        before = np.r_[0, running[first[1:] - 1]]  # occupied ones of the queries before
        running -= np.repeat(before, size)  # per query, counting from 1
        taken = (occupied > 0) & (running <= np.repeat(need[a:b], size))
        hit = np.flatnonzero(taken)
        owner = np.repeat(np.arange(b - a), size)[hit]
        found[a:b] = np.bincount(owner, minlength=b - a)
        last_hit = np.full(b - a, -1)
        last_hit[owner] = hit  # the last taken one of each query (hits are in order)
        got = last_hit >= 0
        last[a:b][got] = d2.take(position[last_hit[got]])
        partial[a:b] = (np.bincount(owner, values.real.take(index[hit]), b - a)
                        + 1j * np.bincount(owner, values.imag.take(index[hit]), b - a))
    return found, last, partial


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
