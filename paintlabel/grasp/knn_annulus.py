"""The annulus of a k-nearest bracket (see :mod:`paintlabel.grasp.neighbours`): the pixels
at lo <= d² <= hi of each query, counted and summed with row runs, and the missing k - inside
of them taken in (d², row, col) order by walking offsets (dense) or by sorting (sparse)."""


from __future__ import annotations

import numpy as np

from paintlabel.grasp.grid_runs import (
    _CHUNK,
    _INT64_MAX,
    _isqrt,
    _prefix_counts,
    _run_tables,
    sorted_offsets,
)

WALK_RATIO = 3  # walk the annulus's offsets when they are at most this many times its pixels
_KEY_BITS = 63  # (query, d² − lo, pixel) packed in one int64 when they fit, else lexsort
_FIRST_WALK = 8  # offsets in a walk's first step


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


