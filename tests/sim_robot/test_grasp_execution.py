"""Executing a sliding pinch grasp with the Sawyer: an edge grasp on a flat cloth lifts it by
its border, a grasp on the middle of a folded cloth is no single-layer edge pinch, and a pose
out of reach is reported without moving the arm.

The fast settings start the arm above the pre-slide pose (no park move) and hold briefly after
the lift; the mode is the attached fallback at the scene's 4 ms step (the default friction-only
pinch, measured in sim_robot/README.md, costs a 1 ms step from the close on: too slow here).
"""

from dataclasses import replace

import numpy as np
import pytest

from sim_robot.config import SLEEP_TOLERANCE_M_S, SceneConfig
from sim_robot.grasp_execution import ATTACHED, SlideGrasp, edge_pinch, execute_grasp
from sim_robot.robot import Sawyer, cloth_world_with_sawyer
from sim_robot.scene import ClothScene

FAST = replace(ATTACHED, start_from_park=False, approach_height_m=0.04, hold_s=0.3,
               lift_speed_m_s=0.15)
# two layers in contact cost several times a flat cloth's step: a shorter lift, no hold
FOLDED = replace(FAST, lift_m=0.12, hold_s=0.0)


@pytest.fixture(scope="module")
def world():
    config = SceneConfig(paint=None)
    model = cloth_world_with_sawyer(config)
    return ClothScene(config, model), Sawyer(model)


def test_edge_grasp_on_a_flat_cloth_lifts_it_by_its_border(world):
    scene, arm = world
    scene.place_flat(np.zeros(2), 0.0)
    half = scene.config.cloth.side_m / 2
    outcome = execute_grasp(scene, arm, SlideGrasp.toward([half, 0.03, 0.002], [-1.0, 0.0]),
                            FAST)
    assert outcome.reached and outcome.instability is None
    assert outcome.held and outcome.status == "lifted"
    # attached when the close ended pinched; a grasp that held by friction alone says so
    assert outcome.mode == ("attached" if outcome.pinched else "friction")
    tcp = arm.grasp_pose(scene.data)[0]
    assert tcp[2] > 0.25  # lifted 30 cm from a TCP 1.7 cm over the table
    # the pinch holds the +x border (u = side; the 2.5 cm grid's last or last but one row),
    # near where the grasp was placed (v = 0.18 m)
    uv, spacing = scene.vertex_uv[outcome.between], scene.config.cloth.spacing_m
    assert len(uv) > 0 and edge_pinch(scene, outcome.between)
    assert uv[:, 0].max() >= scene.config.cloth.side_m - spacing - 1e-9
    assert np.abs(uv[:, 1] - (half + 0.03)).min() < spacing
    # where the pads touch it, in UV (pinch.pinched_points, finer than the grid): both pads,
    # the same layer (the pads' points close together), near the +x border and the grasp
    for points in (outcome.pinched_points, outcome.closed_points):
        assert points is not None and set(points.pad.tolist()) == {0, 1}
        assert np.all(scene.config.cloth.side_m - points.uv[:, 0] < 0.07)
        assert np.all(np.abs(points.uv[:, 1] - (half + 0.03)) < 0.04)
        assert np.all(np.abs(points.local[:, 1]) < 0.02)  # on the 2 cm wide pads
    # the rest of the cloth hangs from it (from an edge it can reach down 32 cm: the table)
    heights = scene.positions()[:, 2]
    assert heights.max() > 0.25 and np.median(heights) > 0.1


def folded_in_half(scene: ClothScene) -> None:
    """The cloth folded over itself along its middle column: the +x half lies on the -x half,
    the fold rounded so no layer starts inside the other; then it settles."""
    scene.place_flat(np.zeros(2), 0.0)
    positions = scene.positions()
    over = positions[:, 0] > 1e-6
    positions[over, 0] *= -1.0
    positions[over, 2] = 0.007
    positions[np.abs(positions[:, 0]) <= 1e-6, 2] = 0.004
    scene.set_positions(positions)
    for _ in range(75):
        scene.step()
    assert scene.instability() is None


def test_grasp_on_the_middle_of_a_folded_cloth_is_no_single_layer_edge_pinch(world):
    scene, arm = world
    folded_in_half(scene)
    middle = np.array([-scene.config.cloth.side_m / 4, 0.0, 0.006])
    outcome = execute_grasp(scene, arm, SlideGrasp.toward(middle, [-1.0, 0.0]), FOLDED)
    assert outcome.reached
    assert not (outcome.held and edge_pinch(scene, outcome.between))


def test_an_unreachable_grasp_is_reported_not_driven_into(world):
    scene, arm = world
    scene.place_flat(np.zeros(2), 0.0)
    before = arm.arm_q(scene.data)
    far = SlideGrasp.toward([0.0, 1.5, 0.002], [0.0, 1.0])
    outcome = execute_grasp(scene, arm, far, FAST)
    assert not outcome.reached and outcome.status == "unreachable"
    assert outcome.unreachable == "above the pre-slide pose"
    np.testing.assert_array_equal(arm.arm_q(scene.data), before)


def test_a_sleeping_cloth_is_woken_by_the_fingers_and_lifted():
    # eval-grasp lets MuJoCo put the resting cloth to sleep (SceneConfig.sleep_tolerance_m_s):
    # the pads must still wake it, as if it had been awake all along
    config = SceneConfig(paint=None, sleep_tolerance_m_s=SLEEP_TOLERANCE_M_S)
    model = cloth_world_with_sawyer(config)
    scene, arm = ClothScene(config, model), Sawyer(model)
    scene.place_flat(np.zeros(2), 0.0)
    for _ in range(100):  # asleep on the table after 40 steps
        scene.step()
    assert scene.asleep()
    half = scene.config.cloth.side_m / 2
    outcome = execute_grasp(scene, arm, SlideGrasp.toward([half, 0.03, 0.002], [-1.0, 0.0]),
                            FAST)
    # the pads closed on it and carried it up 30 cm: the cloth was woken. Not "lifted" as
    # such: how this flat cloth leaves the table in the lift is chaotic (a 0.01 mm difference
    # at the wake, the sleeping cloth's frozen micro-settling, grew to 40 cm and a cloth
    # bunched at the fingers instead of hanging: bench notes in docs/grasp_evaluation.md)
    assert outcome.held and outcome.status in ("lifted", "tangled")
    assert not scene.asleep()
    assert scene.positions()[:, 2].max() > 0.25


def test_the_gripper_closes_fast_through_air_and_slowly_onto_the_cloth(world):
    # 10 cm/s until both pads touch cloth, 2 cm/s from there (ExecutionSettings
    # .free_close_speed_m_s): from the 4 cm opening onto one layer the close is some 1.4 s
    # shorter than at 2 cm/s all the way, and ends pinched the same
    scene, arm = world
    half = scene.config.cloth.side_m / 2
    durations, pinched = {}, {}
    for name, speed in (("two-speed", FAST.free_close_speed_m_s), ("slow", None)):
        scene.place_flat(np.zeros(2), 0.0)
        times = []
        outcome = execute_grasp(
            scene, arm, SlideGrasp.toward([half, 0.03, 0.002], [-1.0, 0.0]),
            replace(FAST, free_close_speed_m_s=speed, lift_m=0.05, hold_s=0.0,
                    observe_every_s=0.02),
            lambda phase, t, times=times: times.append(t) if phase == "close" else None)
        durations[name], pinched[name] = max(times) - min(times), outcome.pinched
    assert pinched == {"two-speed": True, "slow": True}
    assert durations["slow"] - durations["two-speed"] > 1.0
