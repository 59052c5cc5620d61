"""CI's stand-in for another CPU (PAINTLABEL_SIM_PERTURB_M): every start state of a scene moved
by seeded noise of the given size, the same for the same state, none where it is turned off;
and the pads' touches, sampled over a window, count each place of the cloth once."""

import numpy as np
import pytest

from paintlabel.errors import PaintlabelError
from sim_robot.cloth import ClothConfig
from sim_robot.pinch import PinchedPoints
from sim_robot.scene import PERTURB_ENV, ClothScene, SceneConfig

CONFIG = SceneConfig(paint=None, cloth=ClothConfig(vertices=5))


def flat(perturb: bool = True) -> np.ndarray:
    scene = ClothScene(CONFIG)
    scene.place_flat(np.zeros(2), 0.2, perturb=perturb)
    return scene.positions()


def test_the_perturbation_moves_every_start_by_at_most_its_size_the_same_way_each_time(
        monkeypatch):
    monkeypatch.delenv(PERTURB_ENV, raising=False)
    exact = flat()
    monkeypatch.setenv(PERTURB_ENV, "1e-9")
    moved = flat()
    offset = np.abs(moved - exact)
    assert 0 < offset.max() <= 1e-9 and (offset > 0).mean() > 0.9
    np.testing.assert_array_equal(flat(), moved)  # seeded by the state: reproducible
    np.testing.assert_array_equal(flat(perturb=False), exact)  # a seeded drop's start


def test_a_restored_state_is_perturbed_too(monkeypatch):
    monkeypatch.setenv(PERTURB_ENV, "1e-9")
    scene = ClothScene(CONFIG)
    scene.place_flat(np.zeros(2), 0.0, perturb=False)
    state = scene.get_state()
    before = scene.positions()
    scene.set_state(state)
    assert 0 < np.abs(scene.positions() - before).max() <= 1e-9


def test_touches_sampled_over_a_window_count_each_place_once():
    def touches(pad, uv):
        uv = np.reshape(uv, (-1, 2))
        return PinchedPoints(np.array(pad), uv, np.zeros((len(uv), 3)))

    first = touches([0, 1], [[0.0101, 0.0302], [0.0101, 0.0302]])
    later = touches([0, 0, 1], [[0.0104, 0.0305], [0.0150, 0.0302], [0.2, 0.1]])
    union = PinchedPoints.union([first, later, later])
    # pad 0: the 1 mm cell (10, 30) once (first seen), and (15, 30); pad 1: two places
    assert union.pad.tolist() == [0, 1, 0, 1]
    np.testing.assert_array_equal(union.uv, [[0.0101, 0.0302], [0.0101, 0.0302],
                                             [0.0150, 0.0302], [0.2, 0.1]])


@pytest.mark.parametrize("value", ["abc", "-1e-9", "0.5"])
def test_a_bad_perturbation_setting_is_one_clear_error(monkeypatch, value):
    monkeypatch.setenv(PERTURB_ENV, value)
    with pytest.raises(PaintlabelError, match=f"{PERTURB_ENV} must be a length in metres"):
        ClothScene(CONFIG)
