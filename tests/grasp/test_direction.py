"""Directions and directional uncertainty on masks with known geometry, and against a
brute-force reference."""

import numpy as np
import pytest

from paintlabel.grasp import directional_uncertainty
from tests.grasp.reference import reference, tie_free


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
