"""Directions and directional uncertainty on masks with known geometry, and against a
brute-force reference."""

import numpy as np
import pytest

from paintlabel.grasp import (
    directional_uncertainty,
    grid_runs,
    knn,
    knn_annulus,
    nearest,
    neighbours,
)
from tests.grasp.reference import reference, reference_vectorized, tie_free
from tests.grasp.shapes import SHAPES, small_pieces, thin_band


def square_bands(height=160, width=200, top=30, left=40, side=100, band=8):
    """A flat square cloth's outer band and the inner band inside it."""
    outer = np.zeros((height, width), bool)
    inner = np.zeros((height, width), bool)
    outer[top:top + side, left:left + side] = True
    outer[top + band:top + side - band, left + band:left + side - band] = False
    inner[top + band:top + side - band, left + band:left + side - band] = True
    inner[top + 2 * band:top + side - 2 * band, left + 2 * band:left + side - 2 * band] = False
    return outer, inner


def at(result, row, col):
    index = np.flatnonzero((result.rows == row) & (result.cols == col))
    assert index.size == 1, (row, col)
    return int(index[0])


def test_a_flat_square_points_inward_perpendicular_to_each_side():
    outer, inner = square_bands()
    result = directional_uncertainty(outer, inner, k=50)
    middle = {"top": (33, 90, (0, 1)), "bottom": (126, 90, (0, -1)),
              "left": (80, 43, (1, 0)), "right": (80, 136, (-1, 0))}
    for side, (row, col, expected) in middle.items():
        direction = result.direction[at(result, row, col)]
        angle = np.degrees(np.arccos(np.clip(direction @ np.array(expected, float), -1, 1)))
        assert angle < 5, (side, direction)
    # mid-side pixels are certain; pixels at the corners, where two sides meet, are not
    mid = [result.uncertainty[at(result, r, c)] for r, c, _ in middle.values()]
    corners = [result.uncertainty[at(result, r, c)] for r, c in
               ((31, 41), (31, 138), (128, 41), (128, 138))]
    assert max(mid) < 1e-9 and min(corners) > 0.05
    # the least certain pixels of all lie at the corners
    worst = np.argsort(result.uncertainty)[-20:]
    corner_points = np.array([(30, 40), (30, 139), (129, 40), (129, 139)])
    for i in worst:
        distance = np.hypot(*(corner_points - [result.rows[i], result.cols[i]]).T).min()
        assert distance < 16, (result.rows[i], result.cols[i])
    image = result.uncertainty_image(outer.shape)
    assert np.isnan(image[0, 0]) and np.isfinite(image[33, 90])


def test_the_sign_is_kept_and_abs_is_only_a_reproduction_switch():
    outer, inner = square_bands()
    signed = directional_uncertainty(outer, inner, k=50)
    folded = directional_uncertainty(outer, inner, k=50, unsigned=True)
    bottom = at(signed, 126, 90)
    assert signed.direction[bottom][1] < 0 and folded.direction[bottom][1] > 0
    assert np.array_equal(folded.direction, np.abs(signed.direction))


def transformed_equal(outer, inner, k, transform, map_pixel, map_direction):
    """Run on the input and on the transformed input; compare where no tie decides."""
    result = directional_uncertainty(outer, inner, k)
    moved = directional_uncertainty(transform(outer), transform(inner), k)
    rows, cols, direction_ok, uncertainty_ok = tie_free(outer, inner, k)
    lookup = {(r, c): i for i, (r, c) in enumerate(zip(moved.rows, moved.cols, strict=True))}
    checked = [0, 0]
    for i in range(result.size):
        j = lookup[map_pixel(result.rows[i], result.cols[i])]
        if direction_ok[i]:
            assert np.allclose(moved.direction[j], map_direction(result.direction[i]),
                               atol=1e-12)
            checked[0] += 1
        if uncertainty_ok[i]:
            assert abs(moved.uncertainty[j] - result.uncertainty[i]) < 1e-9
            checked[1] += 1
    assert checked[0] > 0.5 * result.size and checked[1] > 0.1 * result.size, checked


@pytest.mark.parametrize("seed", [0, 1])
def test_mirroring_and_rotating_the_input_moves_the_result(seed):
    rng = np.random.default_rng(seed)
    outer, inner = square_bands(60, 70, 8, 10, 44, 5)
    outer &= rng.random(outer.shape) > 0.2  # break the symmetry a little
    height, width = outer.shape
    transformed_equal(outer, inner, 20, lambda m: m[:, ::-1],
                      lambda r, c: (r, width - 1 - c), lambda d: np.array([-d[0], d[1]]))
    transformed_equal(outer, inner, 20, lambda m: m[::-1, :],
                      lambda r, c: (height - 1 - r, c), lambda d: np.array([d[0], -d[1]]))
    # np.rot90 turns the image a quarter counter-clockwise: (r, c) -> (W - 1 - c, r)
    transformed_equal(outer, inner, 20, np.rot90, lambda r, c: (width - 1 - c, r),
                      lambda d: np.array([d[1], -d[0]]))


@pytest.mark.parametrize("seed", range(6))
def test_random_masks_equal_the_brute_force_reference(seed):
    rng = np.random.default_rng(seed)
    height, width = rng.integers(12, 48, 2)
    density = rng.choice([0.05, 0.3, 0.7])
    outer = rng.random((height, width)) < density
    inner = rng.random((height, width)) < rng.choice([0.03, 0.2, 0.5])
    k = int(min(outer.sum(), rng.choice([2, 7, 30, 100])))
    if k < 2 or inner.sum() < 2:
        pytest.skip("degenerate draw")
    result = directional_uncertainty(outer, inner, k)
    rows, cols, directions, uncertainty = reference(outer, inner, k)
    assert np.array_equal(result.rows, rows) and np.array_equal(result.cols, cols)
    assert np.abs(result.direction - directions).max() < 1e-12
    assert np.abs(result.uncertainty - uncertainty).max() < 1e-9
    folded = directional_uncertainty(outer, inner, k, unsigned=True)
    assert np.abs(folded.uncertainty - reference(outer, inner, k, True)[3]).max() < 1e-9


def test_a_large_realistic_band_equals_the_reference_on_a_sample():
    """The fast paths (row runs, block walk) on a band of realistic size."""
    outer, inner = square_bands(300, 340, 30, 40, 240, 9)
    rng = np.random.default_rng(5)
    outer &= rng.random(outer.shape) > 0.1
    result = directional_uncertainty(outer, inner, k=100)
    sample = rng.choice(result.size, 200, replace=False)
    full = reference(outer, inner, 100, only=sample)
    assert np.abs(result.direction[sample] - full[2][sample]).max() < 1e-12
    assert np.abs(result.uncertainty[sample] - full[3][sample]).max() < 1e-9


def test_degenerate_inputs_give_a_reason_not_an_exception():
    outer, inner = square_bands()
    empty = np.zeros_like(outer)
    assert directional_uncertainty(empty, inner).reason == "no outer-edge pixels"
    assert directional_uncertainty(outer, empty).reason == "no inner-edge pixels"
    few = np.zeros_like(outer)
    few[10, 10:15] = True
    result = directional_uncertainty(few, inner, k=100)
    assert result.reason.startswith("fewer than k = 100") and result.size == 5
    assert np.isnan(result.uncertainty).all()


# --- the shapes grasp selection must stay exact (and fast) on: tests/grasp/shapes.py --------


def first_minimum(uncertainty):
    """The reference's grasp: the first pixel (row-major) within 1e-9 of its least
    uncertainty — pixels whose k nearest are the same set tie exactly, and a float
    reference orders such ties by rounding."""
    return int(np.flatnonzero(uncertainty <= uncertainty.min() + 1e-9)[0])


def assert_equals_reference(outer, inner, k=100, **kwargs):
    result = directional_uncertainty(outer, inner, k, **kwargs)
    rows, cols, directions, uncertainty = reference_vectorized(outer, inner, k, **kwargs)
    assert np.array_equal(result.rows, rows) and np.array_equal(result.cols, cols)
    assert np.abs(result.direction - directions).max() < 1e-12
    assert np.abs(result.uncertainty - uncertainty).max() < 1e-9
    assert int(np.argmin(result.uncertainty)) == first_minimum(uncertainty)
    return result


def test_the_vectorised_reference_equals_the_loop_one():
    rng = np.random.default_rng(11)
    for _ in range(12):
        height, width = rng.integers(8, 36, 2)
        outer = rng.random((height, width)) < rng.choice([0.1, 0.4, 0.8])
        inner = rng.random((height, width)) < rng.choice([0.05, 0.3])
        k = int(min(outer.sum(), rng.choice([2, 7, 30, 100])))
        if k < 2 or inner.sum() < 2:
            continue
        slow, fast = reference(outer, inner, k), reference_vectorized(outer, inner, k)
        assert np.array_equal(slow[0], fast[0]) and np.array_equal(slow[1], fast[1])
        assert np.abs(slow[2] - fast[2]).max() < 1e-12
        assert np.abs(slow[3] - fast[3]).max() < 1e-9


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_full_size_shapes_equal_the_reference(name):
    """The 640 x 576 shapes the bench times (a 4 px thin band of ~5 000 outer pixels, 1 and
    2 px edges, 40 small pieces, a dense 8 px band), each against the brute force once."""
    outer, inner = SHAPES[name](1)
    both = outer & inner
    assert_equals_reference(outer & ~both, inner & ~both)


def test_inner_pixels_that_are_outer_pixels_too_and_far_away_inner_edges():
    """Overlap kept (queries on the inner edge: its own pixel does not count), on a dense band
    (the distance-transform search) and a thin one (the row search); pieces whose inner
    edge is missing (their nearest inner pixel is on another piece)."""
    for band in (8, 2):
        outer, inner = thin_band(band, seed=2, shape=(300, 320), radius=(60, 140))
        inner = inner | (outer & (np.arange(outer.shape[1]) % 7 == 0))  # some of both
        assert_equals_reference(outer, inner, k=60)
    outer, inner = small_pieces(25, seed=3, shape=(300, 320), radius=(3, 12), band=3)
    assert_equals_reference(outer, inner, k=80)


def test_pieces_farther_apart_than_the_padded_grid_and_k_above_the_set():
    """Two clusters of 60 pixels 400 px apart: with k = 100 every disk reaches across (the
    clipped runs); k at or above the set's size: every pixel's sum is the whole set's."""
    outer = np.zeros((480, 500), bool)
    inner = np.zeros_like(outer)
    outer[10:16, 10:20] = True
    outer[450:456, 470:480] = True
    inner[16:18, 10:20] = True
    inner[448:450, 470:480] = True
    assert_equals_reference(outer, inner, k=100)
    assert_equals_reference(outer, inner, k=120)
    assert_equals_reference(outer, inner, k=110)


@pytest.mark.parametrize("setting", ["guesses miss", "always sort", "always walk", "levels",
                                     "offsets first", "offsets, then few", "no offsets"])
def test_every_path_of_the_k_nearest_search_is_exact(monkeypatch, setting):
    """The brackets are guesses checked as they are used: make them miss (the wider and the
    safe retries), resolve every annulus by sorting or by walking, change the levels; walk
    the nearest offsets first (as for a dense set) and leave the farther pixels, many or
    few, to the brackets; or never."""
    if setting.startswith("offsets"):
        monkeypatch.setattr(knn, "_DENSE_FILL", 0.0)
        monkeypatch.setattr(knn, "_DENSE_REACH", 7)
        monkeypatch.setattr(knn, "_FEW", 0 if setting == "offsets first" else 10 ** 6)
    elif setting == "no offsets":
        monkeypatch.setattr(knn, "_DENSE_FILL", 2.0)
    if setting == "guesses miss":
        monkeypatch.setattr(knn, "GUESS_MARGINS", ((0.01, 0.0), (0.01, 0.0)))
    elif setting == "always sort":
        monkeypatch.setattr(knn_annulus, "WALK_RATIO", 0)
    elif setting == "always walk":
        monkeypatch.setattr(knn_annulus, "WALK_RATIO", 1 << 40)
    elif setting == "levels":
        monkeypatch.setattr(knn, "LEVELS", (9, 3))
        monkeypatch.setattr(knn, "GUESS_MARGINS", ((0.8, 0.04), (0.3, 0.02)))
    for band in (6, 1) if setting != "no offsets" else (8,):
        outer, inner = thin_band(band, seed=4, shape=(260, 280), radius=(50, 120))
        assert_equals_reference(outer, inner, k=100)


@pytest.mark.parametrize("seed", range(8))
def test_more_random_masks_equal_the_reference(seed):
    """Random sets, sparse to dense, some spread over a large frame (disks that leave the
    padded grid), k from 2 to above the set's size."""
    rng = np.random.default_rng(100 + seed)
    height, width = rng.integers(20, 90, 2)
    outer = rng.random((height, width)) < rng.choice([0.01, 0.05, 0.3, 0.9])
    inner = rng.random((height, width)) < rng.choice([0.005, 0.05, 0.4])
    if seed % 3 == 0:  # a few far pixels
        outer[rng.integers(0, height, 3), rng.integers(0, width, 3)] = True
        outer = np.pad(outer, ((0, 150), (0, 170)))
        inner = np.pad(inner, ((0, 150), (0, 170)))
        outer[-1, -1] = True
    k = int(rng.choice([2, 10, 60, 100, 150]))
    if outer.sum() < 2 or inner.sum() < 2 or outer.sum() < k:
        k = max(2, int(outer.sum()) - 1)
    assert_equals_reference(outer, inner, k=k)


@pytest.mark.parametrize("setting", ["int32 counts", "lexsort keys"])
def test_the_fallbacks_for_large_sets_are_exact(monkeypatch, setting):
    """Counts as int32 (sets of 65 536 pixels or more) and keys sorted lexicographically
    (when (query, d², pixel) do not fit one int64), forced on an ordinary set."""
    if setting == "int32 counts":
        monkeypatch.setattr(grid_runs, "_UINT16_COUNTS", 0)
    else:
        monkeypatch.setattr(knn_annulus, "_KEY_BITS", 0)
    outer, inner = thin_band(2, seed=5, shape=(220, 240), radius=(40, 100))
    assert_equals_reference(outer, inner, k=100)


def test_knn_sums_of_any_values_and_nearest_pixels_edge_cases():
    outer, _ = thin_band(3, seed=6, shape=(160, 170), radius=(30, 70))
    rows, cols = np.nonzero(outer)
    rng = np.random.default_rng(6)
    values = (rng.normal(size=rows.size) + 1j * rng.normal(size=rows.size)) * 1e3
    order = np.argsort((rows[:, None] - rows) ** 2 + (cols[:, None] - cols) ** 2, axis=1,
                       kind="stable")[:, :40]  # ties: row-major, as the rows are
    expected = values[order].sum(axis=1)
    got = neighbours.knn_sums(rows, cols, values, outer.shape, 40)
    assert np.abs(got - expected).max() < 1e-6 * np.abs(values).max()
    assert np.array_equal(neighbours.knn_sums(rows, cols, 0 * values, outer.shape, 40),
                          np.zeros(rows.size))
    with pytest.raises(ValueError):
        neighbours.knn_sums(rows, cols, values, outer.shape, 0)
    with pytest.raises(ValueError):
        neighbours.knn_sums(rows, cols, np.where(rows > 50, np.nan, values), outer.shape, 40)
    assert neighbours.knn_sums(rows[:0], cols[:0], values[:0], outer.shape, 40).size == 0
    # nearest_pixels: one query (as the baselines ask), none, no targets
    target = np.zeros((50, 60), bool)
    target[[3, 40, 40], [5, 20, 50]] = True
    assert tuple(int(v[0]) for v in neighbours.nearest_pixels(
        np.array([30]), np.array([30]), target)) == (40, 20)
    assert neighbours.nearest_pixels(np.zeros(0, int), np.zeros(0, int), target)[0].size == 0
    with pytest.raises(ValueError):
        neighbours.nearest_pixels(np.array([1]), np.array([1]), np.zeros((5, 5), bool))


@pytest.mark.parametrize("ratio", [0, 1e9])
def test_both_nearest_searches_and_far_queries(monkeypatch, ratio):
    """The row search and the distance transform (forced either way), on a dense band with a
    few outer pixels farther from the inner edge than the transform's offset table reaches
    (those fall back to the row search)."""
    monkeypatch.setattr(nearest, "TRANSFORM_RATIO", ratio)
    outer, inner = thin_band(8, seed=7, shape=(420, 440), radius=(50, 90))
    outer[5, 5:12] = True
    outer[414, 430:436] = True
    result = assert_equals_reference(outer, inner, k=100)
    assert ((result.rows == 5) | (result.rows == 414)).sum() == 13
