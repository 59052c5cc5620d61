"""The baselines and ablations on scenes whose answer is known, and every method on every
capture of a simulated dataset."""

import math

import numpy as np
import pytest

from paintlabel.grasp import METHODS, Camera, Observation, method_names, run_method
from paintlabel.grasp.dataset import read_capture, split_size
from tests.grasp.test_direction import square_bands

K = np.array([[500.0, 0, 160], [0, 500.0, 120], [0, 0, 1]])


def raised_square():
    """A table 0.7 m from the camera with a 3 cm thick square slab on it (a flat cloth)."""
    depth = np.full((240, 320), 700, np.uint16)
    depth[60:180, 100:220] = 670
    color = np.full((240, 320, 3), 40, np.uint8)
    color[60:180, 100:220] = 230
    return Observation(depth_mm=depth, color=color, camera=Camera(K=K))


def points_into_the_square(grasp, slack_px=3):
    """The grasp pixel is on the square's border and its direction points inside."""
    assert grasp.found, grasp.reason
    row, col = grasp.v, grasp.u
    assert 60 - slack_px <= row < 180 + slack_px and 100 - slack_px <= col < 220 + slack_px
    inward = np.array([170.0 - col, 120.0 - row])  # toward the centre (160, 120)
    dx, dy = grasp.direction
    assert np.dot([dx, dy], inward) > 0, (row, col, grasp.alpha)


@pytest.mark.parametrize("name", ["canny-depth", "canny-color", "segment-edge"])
def test_edge_baselines_grasp_the_border_of_the_cloth_toward_it(name):
    for seed in range(5):
        points_into_the_square(run_method(name, raised_square(), seed=seed))
    a = run_method(name, raised_square(), seed=1)
    assert (a.u, a.v, a.alpha) == tuple(getattr(run_method(name, raised_square(), seed=1), f)
                                         for f in ("u", "v", "alpha"))


@pytest.mark.parametrize("name", ["harris-depth", "harris-color"])
def test_harris_finds_a_corner_of_the_cloth(name):
    grasp = run_method(name, raised_square(), task="corners")
    assert grasp.found
    corners = np.array([(60, 100), (60, 219), (179, 100), (179, 219)])
    assert np.hypot(*(corners - [grasp.v, grasp.u]).T).min() < 6
    points_into_the_square(grasp, slack_px=6)


def test_the_ablations():
    outer, inner = square_bands()
    observation = Observation(outer=outer, inner=inner)
    center = run_method("no-direction-prediction", observation, seed=2)
    assert outer[center.v, center.u]
    x, y = 40 + 50, 30 + 50  # the bounding box's centre
    expected = math.atan2(y - center.v, x - center.u)
    assert math.isclose(center.alpha, expected, abs_tol=0.02)
    ours_direction = run_method("no-directional-uncertainty", observation, seed=2)
    assert (ours_direction.u, ours_direction.v) == (center.u, center.v)  # same random pixel
    assert math.isnan(ours_direction.uncertainty)


def test_the_registry_knows_the_papers_names():
    assert set(METHODS) == {"ours", "canny-depth", "segment-edge", "canny-color",
                            "harris-depth", "harris-color", "no-direction-prediction",
                            "no-directional-uncertainty"}
    assert method_names("ours, canny-depth") == ["ours", "canny-depth"]
    assert method_names("all") == list(METHODS)
    with pytest.raises(ValueError, match="unknown grasp method 'magic'"):
        method_names("ours,magic")


def test_every_method_runs_on_every_capture_of_a_simulated_dataset(simulated_dataset):
    found = dict.fromkeys(METHODS, 0)
    total = 0
    for split in ("train", "validation", "test"):
        for index in range(split_size(simulated_dataset, split)):
            observation = read_capture(simulated_dataset, split, index).observation
            total += 1
            for name, method in METHODS.items():
                for task in method.tasks:
                    grasp = run_method(name, observation, task=task, seed=index)
                    assert grasp.found or grasp.reason, (name, task)
                    found[name] += grasp.found
    assert total == 8
    # every method finds a grasp on most captures of a painted cloth on a table
    assert all(count >= total // 2 for count in found.values()), found
