"""A method's next-best grasp (the one re-plan after an unreachable grasp): elsewhere, and the
best of what is elsewhere, in each method's own sense."""

import numpy as np
import pytest

from paintlabel.grasp import Observation, run_method
from paintlabel.grasp.replan import EXCLUDE_PX, RESEED, next_best
from tests.grasp.test_baselines import raised_square
from tests.grasp.test_direction import square_bands


def distance(a, b) -> float:
    return float(np.hypot(a.u - b.u, a.v - b.v))


def test_ours_next_best_is_the_least_uncertain_pixel_far_from_the_first():
    outer, inner = square_bands(height=240, width=320, top=60, left=100, side=120, band=8)
    observation = Observation(outer=outer, inner=inner)
    first = run_method("ours", observation)
    second = next_best(first, observation)
    assert first.found and second.found
    assert distance(first, second) > EXCLUDE_PX
    found = first.extra["directions"]
    far = np.hypot(found.rows - first.v, found.cols - first.u) > EXCLUDE_PX
    assert second.uncertainty == pytest.approx(np.min(found.uncertainty[far]))
    assert second.uncertainty >= first.uncertainty
    # nothing left far enough away: no grasp, with the reason
    assert not next_best(first, observation, exclude_px=10_000).found


@pytest.mark.parametrize("method", ["harris-depth", "harris-color"])
def test_harris_next_best_is_another_corner(method):
    observation = raised_square()
    first = run_method(method, observation, task="corners")
    second = next_best(first, observation, task="corners")
    assert first.found and second.found
    assert distance(first, second) > EXCLUDE_PX
    # the square's four corners: the next-best is one of the other three
    corners = np.array([[60, 100], [60, 219], [179, 100], [179, 219]])
    assert np.min(np.hypot(*(corners - [second.v, second.u]).T)) < 6


@pytest.mark.parametrize("method", ["canny-depth", "canny-color", "segment-edge"])
def test_random_methods_draw_again_reproducibly(method):
    observation = raised_square()
    first = run_method(method, observation, seed=5)
    second = next_best(first, observation, seed=5)
    redrawn = run_method(method, observation, seed=5 + RESEED)
    assert second.found and (second.u, second.v, second.alpha) == (
        redrawn.u, redrawn.v, redrawn.alpha)
    if method != "segment-edge":  # its strong-gradient pixels are few on a perfect square
        assert (second.u, second.v) != (first.u, first.v)
