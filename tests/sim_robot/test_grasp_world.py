"""The world of a grasp attempt: a seeded drop, the arm out of the camera's view, the ground
truth without the robot, and where on the flat cloth a world point lies."""

from dataclasses import replace

import numpy as np
import pytest

from sim_robot.cloth import ClothConfig
from sim_robot.config import SLEEP_TOLERANCE_M_S, SceneConfig
from sim_robot.grasp_world import GraspWorld, _closest_on_triangles
from sim_robot.render import SceneRenderer
from sim_robot.scene import ClothScene

CONFIG = SceneConfig(paint=None, cloth=ClothConfig(vertices=7))


@pytest.fixture(scope="module")
def world():
    world = GraspWorld(CONFIG)
    yield world
    world.close()


def test_a_seed_drops_the_same_cloth_and_another_seed_another(world):
    first = world.drop([1, 0, 0])
    again = world.drop([1, 0, 0])
    other = world.drop([1, 0, 1])
    assert first.stable and first.tries == 1
    assert np.array_equal(first.state, again.state)
    assert not np.array_equal(first.state, other.state)
    world.restore(first.state)
    heights = world.scene.positions()[:, 2]
    # dropped and settled on the table: touching it, crumpled (not all flat)
    assert heights.min() < 0.01 and heights.max() > 0.004 and heights.max() < 0.15


def test_the_parked_arm_is_out_of_the_cameras_view_and_out_of_the_truth(world):
    world.restore(world.drop([2, 0, 0]).state)
    with_arm = world.render()
    plain = ClothScene(CONFIG)
    plain.set_positions(world.scene.positions())
    renderer = SceneRenderer(plain)
    try:
        qpos = plain.data.qpos.copy()
        without = renderer.render(qpos)
    finally:
        renderer.close()
    assert np.allclose(with_arm.depth_m, without.depth_m, atol=1e-4)
    assert np.array_equal(with_arm.mask, without.mask)
    # the unpainted cloth's ground truth still has the paper's regions (the oracle's maps)
    assert with_arm.mask[:, :, 1].any() and with_arm.mask[:, :, 2].any()
    # and the cloth is white in color: no paint (red minus blue stays small everywhere)
    color = with_arm.color_rgb.astype(int)
    assert np.abs(color[..., 0] - color[..., 2]).max() < 40


def test_surface_uv_of_points_on_and_above_a_flat_cloth(world):
    world.scene.place_flat(np.zeros(2), 0.0)
    side = CONFIG.cloth.side_m
    # exact up to 0.1 um: far below any physical scale, and above CI's 1e-9 m perturbation of
    # the placed cloth (PAINTLABEL_SIM_PERTURB_M)
    for u, v in ((0.0, 0.0), (0.1, 0.2), (side, 0.07)):
        point = np.array([u - side / 2, v - side / 2, CONFIG.cloth.radius_m])
        uv, distance = world.surface_uv(point)
        assert np.allclose(uv, (u, v), atol=1e-7) and distance < 1e-7
    uv, distance = world.surface_uv(np.array([0.0, 0.0, 0.05]))
    assert np.allclose(uv, (side / 2, side / 2), atol=1e-7)
    assert distance == pytest.approx(0.05 - CONFIG.cloth.radius_m)
    # beside the cloth: the nearest point is on its border
    uv, distance = world.surface_uv(np.array([side / 2 + 0.03, 0.0, CONFIG.cloth.radius_m]))
    assert uv[0] == pytest.approx(side) and distance == pytest.approx(0.03)


def test_closest_points_on_a_triangle_inside_on_a_side_and_at_a_corner():
    triangle = np.array([[[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]])
    for point, expected in (([0.2, 0.2, 1.0], [0.2, 0.2, 0]), ([0.5, -1.0, 0], [0.5, 0, 0]),
                            ([2.0, -1.0, 0], [1, 0, 0]), ([1.0, 1.0, 0], [0.5, 0.5, 0])):
        closest, weights = _closest_on_triangles(triangle, np.array(point))
        assert np.allclose(closest[0], expected)
        assert np.allclose(weights[0] @ triangle[0], expected)


def test_a_dropped_cloth_is_left_still_and_restored_the_same_whatever_came_before():
    config = replace(CONFIG, sleep_tolerance_m_s=SLEEP_TOLERANCE_M_S)
    world = GraspWorld(config)
    try:
        # the drop goes on after the script until the cloth is still: asleep, or within
        # 0.5 mm of where it was 0.2 s before (seeds [1, 0, 0] and [1, 0, 1] of this 7 x 7
        # cloth keep a vertex vibrating at 1-3 cm/s and never sleep; [1, 0, 2] sleeps after
        # 2.6 s of settling)
        drop = world.drop([1, 0, 0])
        assert drop.stable and drop.at_rest and drop.settle_s > 0
        # a cloth laid flat comes to rest whatever the CPU's last bits: MuJoCo puts it to sleep
        world.scene.place_flat(np.zeros(2), 0.0, perturb=False)
        for _ in range(100):
            world.scene.step()
        assert world.scene.asleep()
        resting = world.snapshot()

        def steps_after_restore() -> np.ndarray:
            world.restore(resting)
            assert not world.scene.asleep()  # the sleep state is not in the state vector: reset
            for _ in range(100):
                world.scene.step()
            return world.snapshot()

        first = steps_after_restore()
        assert world.scene.asleep()  # still, so asleep again
        # something else happens in between (a kick wakes and moves the cloth) ...
        world.scene.data.qvel[:3] = 0.5
        for _ in range(50):
            world.scene.step()
        # ... and a restore still gives the same state, bit for bit
        assert np.array_equal(steps_after_restore(), first)
    finally:
        world.close()
