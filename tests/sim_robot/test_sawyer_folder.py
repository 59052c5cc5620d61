"""The Sawyer folder in MuJoCo Menagerie's shape: the named poses are keyframes of sawyer.xml
(and the arm at ``home`` is where the poses written in Python before put it), scene.xml
compiles and shows the arm on its pedestal, the pedestal written in the robot file lands
where the Python that built it put it, bit for bit, and the licence notice is there."""

import math

import mujoco
import numpy as np
import pytest

from sim_robot.robot import HOME, PARK, SAWYER_XML, Mount, Sawyer, sawyer_world

FOLDER = SAWYER_XML.parent
# the poses as robot.py wrote them before they became keyframes
OLD_HOME_Q = [0.0, -1.18, 0.0, 2.18, 0.0, 0.57, 3.3161]
OLD_PARK_Q = [0.0, -2.7, 0.0, 2.2, 0.0, 2.0, 3.3161]


@pytest.fixture(scope="module")
def alone():
    model = sawyer_world()
    return model, Sawyer(model)


def test_the_keyframes_are_the_poses_robot_py_wrote(alone):
    model, sawyer = alone
    for name, old in ((HOME, OLD_HOME_Q), (PARK, OLD_PARK_Q)):
        key = model.key(f"sawyer/{name}")
        assert sawyer.keyframe_q(name).tolist() == old  # exactly: IK seeds and pulls on them
        # the servos hold the pose, the gripper closed
        assert key.ctrl[sawyer.arm_actuators].tolist() == old
        assert key.ctrl[sawyer.gripper_actuator] == 0.0
    assert sawyer.home_q.tolist() == OLD_HOME_Q and sawyer.park_q.tolist() == OLD_PARK_Q


def test_the_arm_at_home_is_where_the_old_pose_put_it(alone):
    model, sawyer = alone
    at_key, at_old = mujoco.MjData(model), mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, at_key, model.key("sawyer/home").id)
    mujoco.mj_forward(model, at_key)
    sawyer.set_arm_q(at_old, np.array(OLD_HOME_Q))
    for site in (sawyer.flange_site, sawyer.grasp_site):
        assert np.array_equal(at_key.site_xpos[site], at_old.site_xpos[site])
    # the flange 0.45 m ahead, 0.16 m aside, 0.216 m up in the arm-base frame, pointing down
    mount = Mount.facing_workspace()
    flange = mount.to_base(at_key.site_xpos[sawyer.flange_site])
    np.testing.assert_allclose(flange, (0.45, 0.16, 0.216), atol=0.003)
    down = at_key.site_xmat[sawyer.flange_site].reshape(3, 3)[:, 2]
    assert math.degrees(math.acos(-down[2])) < 1.0


def old_pedestal(mount: Mount) -> list[tuple]:
    """(size, pos, quat) of the column and the plate as robot.py built them in Python."""
    height = mount.position[2] - 0.01
    behind = mount.rotation() @ np.array([-0.12, 0.0, 0.0])
    column = np.array(mount.position[:2]) + behind[:2]
    plate_top = height - 0.01
    return [([0.09, plate_top / 2, 0.0], [*column, plate_top / 2], [1.0, 0.0, 0.0, 0.0]),
            ([0.12 / 2 + 0.09, 0.09, 0.01],
             [*(np.array(mount.position[:2]) + behind[:2] / 2), plate_top], list(mount.quat()))]


def test_the_pedestal_from_the_robot_file_is_where_python_built_it(alone):
    model, _ = alone
    for name, (size, pos, quat) in zip(("sawyer/pedestal", "sawyer/pedestal_plate"),
                                       old_pedestal(Mount.facing_workspace()), strict=True):
        geom = model.geom(name)
        # bit for bit: a last-bit move of a geom the arm can touch changes the physics
        assert geom.size.tolist() == size and geom.pos.tolist() == pos
        assert geom.quat.tolist() == quat
        assert model.geom_bodyid[geom.id] == 0  # static, in the world body
        assert (model.geom_contype[geom.id], model.geom_conaffinity[geom.id]) == (1, 1)


def test_the_pedestal_reaches_the_table_from_another_mount_height():
    model = sawyer_world(Mount((0.0, 0.0, 0.5), 0.3))
    column, plate = model.geom("sawyer/pedestal"), model.geom("sawyer/pedestal_plate")
    assert column.pos[2] - column.size[1] == pytest.approx(0.0, abs=1e-12)  # on the table
    assert column.pos[2] + column.size[1] == pytest.approx(plate.pos[2])  # up to the plate
    assert plate.pos[2] + plate.size[2] == pytest.approx(0.49)  # 1 cm under the base


def test_the_scene_compiles_and_holds_the_arm_on_its_pedestal():
    model = mujoco.MjModel.from_xml_path(str(FOLDER / "scene.xml"))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    for _ in range(round(0.5 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    assert np.abs(data.qpos[:7] - model.key("home").qpos[:7]).max() < 1e-6
    table, column = model.geom("table"), model.geom("pedestal")
    # the column stands on the table: its lowest point is the table top
    lowest = column.pos[2] - abs(column.size[1] * data.geom_xmat[column.id].reshape(3, 3)[2, 2])
    assert lowest == pytest.approx(table.pos[2], abs=1e-9)


def test_the_folder_says_what_it_derives_from_and_its_licence():
    notice = (FOLDER / "NOTICE").read_text()
    assert "Apache License, Version 2.0" in notice and "Rethink Robotics" in notice
    assert "sawyer_description" in notice
    readme = (FOLDER / "README.md").read_text()
    assert "scene.xml" in readme and "keyframe" in readme and "NOTICE" in readme
