"""select_grasp on probability maps and masks: thresholds, overlap, corners, no-grasp."""

import math

import numpy as np

from paintlabel.grasp import Observation, run_method, select_grasp
from tests.grasp.test_direction import square_bands


def test_probability_maps_are_thresholded_and_the_grasp_is_the_argmin():
    outer, inner = square_bands()
    rng = np.random.default_rng(0)
    outer_p = np.where(outer, 0.6 + 0.4 * rng.random(outer.shape), 0.4 * rng.random(outer.shape))
    inner_p = np.where(inner, 0.9, 0.1).astype(np.float32)
    grasp = select_grasp(outer_p, inner_p, k=50)
    assert grasp.found and grasp.method == "ours" and outer[grasp.v, grasp.u]
    directions = grasp.extra["directions"]
    assert grasp.uncertainty == directions.uncertainty.min()
    # the first minimum in row-major order
    assert (grasp.v, grasp.u) == (directions.rows[np.argmin(directions.uncertainty)],
                                  directions.cols[np.argmin(directions.uncertainty)])
    assert math.isclose(math.hypot(*grasp.direction), 1.0)
    # a higher threshold leaves fewer outer pixels
    strict = select_grasp(outer_p, inner_p, k=50, threshold=0.8)
    assert strict.extra["directions"].size < directions.size
    # 8-bit maps (0..255) and bool masks give the same grasp as the masks themselves
    as_uint8 = select_grasp(outer.astype(np.uint8) * 255, inner.astype(np.uint8) * 255, k=50)
    assert (as_uint8.u, as_uint8.v, as_uint8.alpha) == (
        select_grasp(outer, inner, k=50).u, select_grasp(outer, inner, k=50).v,
        select_grasp(outer, inner, k=50).alpha)


def test_overlap_is_removed_from_both_sets_unless_asked_not_to():
    outer, inner = square_bands()
    both = np.zeros_like(outer)
    both[30:38, 60:120] = True  # part of the top band also claimed as inner edge
    kept = select_grasp(outer, inner | both, k=50, remove_overlap=False)
    removed = select_grasp(outer, inner | both, k=50)
    assert kept.extra["directions"].size == outer.sum()
    assert removed.extra["directions"].size == (outer & ~both).sum()


def test_corners_are_chosen_among_corner_pixels_with_inner_edge_directions():
    outer, inner = square_bands()
    corner = np.zeros_like(outer)
    corner[30:45, 40:55] = True
    grasp = select_grasp(outer, inner, corner, task="corners", k=50)
    assert grasp.found and corner[grasp.v, grasp.u]
    dx, dy = grasp.direction
    assert dx > 0 and dy > 0  # from the top-left corner into the cloth
    assert select_grasp(outer, inner, None, task="corners").reason == "no corner pixels"


def test_degenerate_inputs_are_no_grasp_with_a_reason():
    outer, inner = square_bands()
    empty = np.zeros_like(outer)
    assert select_grasp(empty, inner).reason == "no outer-edge pixels"
    assert select_grasp(outer, empty).reason == "no inner-edge pixels"
    few = np.zeros_like(outer)
    few[5, 5:9] = True
    assert select_grasp(few, inner).reason.startswith("fewer than k = 100")
    nan_depth = np.zeros(outer.shape, np.uint16)
    for name in ("canny-depth", "harris-depth", "segment-edge"):
        grasp = run_method(name, Observation(depth_mm=nan_depth), task="edges"
                           if name != "harris-depth" else "corners")
        assert not grasp.found and grasp.reason, name
    assert run_method("ours", Observation()).reason == "needs outer, inner"
    assert "does not do corners" in run_method("canny-depth", Observation(), task="corners").reason
