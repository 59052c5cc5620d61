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

from paintlabel.grasp.grid_runs import SEARCH_RADIUS, sorted_offsets
from paintlabel.grasp.knn import knn_sums
from paintlabel.grasp.nearest import nearest_pixels

__all__ = ["SEARCH_RADIUS", "knn_sums", "nearest_pixels", "sorted_offsets"]
