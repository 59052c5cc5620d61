"""The simulated Azure Kinect depth (sim_robot/sensor.py) on synthetic z-buffers, against
the model docs/simulator.md states: millimetre integers with Gaussian noise of
sigma = 1.5 mm * (z / 0.7 m)^2, no return (0) where the depth within a 3 x 3 neighbourhood
jumps by more than 12 mm (the time-of-flight camera's mixed pixels), 0.2 % random dropout."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sim_robot.sensor import SensorModel, kinect_depth

SIZE = (500, 500)  # 250 000 pixels: the measured sigma within ~0.2 % of the true one


def documented_sigma_mm(z_m: float) -> float:
    return 1.5 * (z_m / 0.7) ** 2


@pytest.mark.parametrize("z_m", [0.7, 1.4])
def test_the_noise_on_a_flat_plane_is_the_documented_sigma(z_m):
    plane = np.full(SIZE, z_m, np.float32)
    depth = kinect_depth(plane, np.random.default_rng(0))
    assert depth.dtype == np.uint16
    error = depth[depth > 0].astype(float) - z_m * 1000
    # rounding to whole millimetres adds the variance of a uniform step (1/12 mm^2)
    expected = np.sqrt(documented_sigma_mm(z_m) ** 2 + 1 / 12)
    assert error.std() == pytest.approx(expected, rel=0.03), (error.std(), expected)
    assert abs(error.mean()) < 0.05  # unbiased


def test_dropout_is_the_documented_fraction():
    depth = kinect_depth(np.full(SIZE, 0.7, np.float32), np.random.default_rng(1))
    # nothing else is invalid on a flat plane: 0.2 % +- 4 standard errors (0.018 %)
    assert (depth == 0).mean() == pytest.approx(0.002, abs=0.0004)


def step_image(step_mm: float) -> tuple[np.ndarray, int]:
    """A plane at 0.7 m whose right half is ``step_mm`` farther: columns < ``column`` near,
    the rest far."""
    column = SIZE[1] // 2
    z = np.full(SIZE, 0.7, np.float32)
    z[:, column:] = 0.7 + step_mm / 1000
    return z, column


@pytest.mark.parametrize("step_mm, invalid", [(5, False), (11, False), (13, True),
                                              (20, True)])
def test_a_jump_of_more_than_12_mm_in_a_3x3_neighbourhood_returns_nothing(step_mm, invalid):
    z, column = step_image(step_mm)
    no_dropout = replace(SensorModel(), dropout=0.0)
    depth = kinect_depth(z, np.random.default_rng(2), no_dropout)
    zero_columns = np.flatnonzero((depth == 0).any(axis=0))
    if invalid:  # the two columns whose 3 x 3 neighbourhood spans the step, whole
        assert zero_columns.tolist() == [column - 1, column], zero_columns
        assert (depth[:, [column - 1, column]] == 0).all()
    else:
        assert zero_columns.size == 0, zero_columns
    # the rest keeps its depth: near and far sides at their distances
    assert abs(np.median(depth[:, : column - 1]) - 700) <= 1
    assert abs(np.median(depth[:, column + 1:]) - (700 + step_mm)) <= 1
