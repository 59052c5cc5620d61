"""The Sawyer model: it matches the published numbers, its IK reaches the workspace (and says
so when it cannot), its servos hold a pose, its gripper opens and closes, and its park pose
keeps it out of the Kinect's view.

The published numbers are copied here from Rethink's URDF (not read from the model), so a
wrong quaternion, limit or mass in sawyer.xml fails these tests.
"""

import math

import mujoco
import numpy as np
import pytest

from sim_robot.camera import COLOR_SIZE, DEPTH_SIZE
from sim_robot.robot import (
    SAWYER_XML,
    Mount,
    Sawyer,
    UnreachablePose,
    cloth_world_with_sawyer,
    sawyer_world,
)
from sim_robot.scene import ClothScene, SceneConfig

PI = math.pi
# joint: parent->child origin xyz, rpy, limits, effort, child mass (sawyer_description v5.3.0)
URDF = {
    "j0": ((0, 0, 0.08), (0, 0, 0), (-3.0503, 3.0503), 80, 5.3213),
    "j1": ((0.081, 0.05, 0.237), (-PI / 2, PI / 2, 0), (-3.8095, 2.2736), 80, 4.505),
    "j2": ((0, -0.14, 0.1425), (PI / 2, 0, 0), (-3.0426, 3.0426), 40, 1.745),
    "j3": ((0, -0.042, 0.26), (-PI / 2, 0, 0), (-3.0439, 3.0439), 40, 2.5097),
    "j4": ((0, -0.125, -0.1265), (PI / 2, 0, 0), (-2.9761, 2.9761), 9, 1.1136),
    "j5": ((0, 0.031, 0.275), (-PI / 2, 0, 0), (-2.9761, 2.9761), 9, 1.5625),
    "j6": ((0, -0.11, 0.1053), (-PI / 2, -0.17453, PI), (-4.7124, 4.7124), 9, 0.3292),
}
BASE_MASS = 2.0687


def rpy_matrix(roll, pitch, yaw):
    """URDF fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def quat_matrix(quat):
    matrix = np.empty(9)
    mujoco.mju_quat2Mat(matrix, quat)
    return matrix.reshape(3, 3)


@pytest.fixture(scope="module")
def alone():
    model = sawyer_world()
    return model, Sawyer(model)


@pytest.fixture(scope="module")
def cloth_world():
    model = cloth_world_with_sawyer(SceneConfig())
    return model, Sawyer(model)


def test_the_model_file_compiles_on_its_own_and_inside_the_cloth_world(cloth_world):
    model = mujoco.MjModel.from_xml_path(str(SAWYER_XML))
    assert (model.nq, model.nu, model.neq) == (9, 8, 1)  # 7 arm joints + 2 jaws; 1 coupling
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    combined, _ = cloth_world
    cloth_only = ClothScene(SceneConfig()).model
    assert combined.opt.integrator == cloth_only.opt.integrator  # the scene's options win
    assert combined.nq == cloth_only.nq + 9
    # the cloth's joints keep their qpos addresses, so ClothScene's indexing still holds
    assert np.array_equal(combined.jnt_qposadr[:cloth_only.njnt], cloth_only.jnt_qposadr)


def test_joint_origins_limits_efforts_and_masses_match_the_urdf(alone):
    model, _ = alone
    parent = "base"
    for index, (joint, (xyz, rpy, limits, effort, mass)) in enumerate(URDF.items()):
        body = model.body(f"sawyer/l{index}")
        assert model.body(body.parentid[0]).name == f"sawyer/{parent}"
        np.testing.assert_allclose(body.pos, xyz, atol=1e-9)
        np.testing.assert_allclose(quat_matrix(body.quat), rpy_matrix(*rpy), atol=1e-9)
        np.testing.assert_allclose(model.joint(f"sawyer/{joint}").range, limits)
        np.testing.assert_allclose(model.actuator(f"sawyer/a{index}").forcerange,
                                   (-effort, effort))
        np.testing.assert_allclose(model.actuator(f"sawyer/a{index}").ctrlrange, limits)
        assert body.mass[0] == pytest.approx(mass)
        parent = f"l{index}"
    arm = sum(model.body(f"sawyer/l{i}").mass[0] for i in range(7))
    assert arm == pytest.approx(17.09, abs=0.01)
    assert model.body("sawyer/base").mass[0] == pytest.approx(BASE_MASS)
    gripper = sum(model.body(f"sawyer/{name}").mass[0]
                  for name in ("gripper", "finger_pos", "finger_neg"))
    assert gripper == pytest.approx(0.55)
    robot = [b for b in range(model.nbody) if model.body(b).name.startswith("sawyer/")]
    assert np.all(model.body_gravcomp[robot] == 1.0)
    kp = model.actuator_gainprm[:7, 0]
    np.testing.assert_allclose(kp, [800] * 4 + [500] * 3)
    np.testing.assert_allclose(model.actuator_biasprm[:7, 1:3], np.column_stack([-kp, -kp / 10]))


def test_the_home_pose_puts_the_flange_where_rethink_says(alone):
    model, sawyer = alone
    data = mujoco.MjData(model)
    sawyer.set_arm_q(data, sawyer.home_q)
    mount = Mount.facing_workspace()
    flange = mount.to_base(data.site_xpos[sawyer.flange_site])
    np.testing.assert_allclose(flange, (0.45, 0.16, 0.216), atol=0.003)
    pointing = mount.rotation().T @ data.site_xmat[sawyer.flange_site].reshape(3, 3)[:, 2]
    assert math.degrees(math.acos(-pointing[2])) < 1.0  # straight down


def test_the_mount_puts_the_workspace_ahead_of_the_base():
    config = SceneConfig()
    mount = Mount.facing_workspace(config.rig.center_xy, config.workspace_m)
    near = mount.to_base([*config.rig.center_xy, 0.0]) - [config.workspace_m / 2, 0, 0]
    assert 0.10 <= near[0] <= 0.16  # near edge in front of the base axis
    assert near[1] == pytest.approx(0.0, abs=1e-12)  # centred sideways
    assert 0.0 <= -near[2] <= 0.3  # table top below the arm base


def grasp_rotation(tilt_deg: float) -> np.ndarray:
    """Top-down with the closing line (x) pointing away from the robot (world +y), turned
    about its own y so that the approach leans away from the robot."""
    x_axis, z_axis = np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, -1.0])
    top_down = np.column_stack([x_axis, np.cross(z_axis, x_axis), z_axis])
    c, s = math.cos(math.radians(tilt_deg)), math.sin(math.radians(tilt_deg))
    return top_down @ np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


WORKSPACE_POINTS = [(-0.3, -0.3), (0.3, -0.3), (-0.3, 0.3), (0.3, 0.3), (0.0, 0.0)]


@pytest.mark.parametrize("height", [0.02, 0.30])
@pytest.mark.parametrize("tilt_deg", [0.0, 45.0])
def test_ik_reaches_the_corners_and_centre_of_the_workspace(alone, height, tilt_deg):
    model, sawyer = alone
    data = mujoco.MjData(model)
    rotation = grasp_rotation(tilt_deg)
    for x, y in WORKSPACE_POINTS:
        target = np.array([x, y, height])
        result = sawyer.solve_ik(target, rotation)
        assert result.reached, (x, y, result)
        assert np.all(result.q >= sawyer.lower) and np.all(result.q <= sawyer.upper)
        sawyer.set_arm_q(data, result.q)  # check with the model itself, not IK's own numbers
        position, reached_rotation = sawyer.grasp_pose(data)
        assert np.linalg.norm(position - target) < 0.002
        turn = np.clip((np.trace(rotation.T @ reached_rotation) - 1) / 2, -1, 1)
        assert math.degrees(math.acos(turn)) < 2.0


def test_ik_takes_a_quaternion_too(alone):
    _, sawyer = alone
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, grasp_rotation(45.0).ravel())
    assert sawyer.solve_ik([0.1, 0.1, 0.05], quat).reached


def test_an_unreachable_pose_is_reported_not_returned(alone):
    _, sawyer = alone
    result = sawyer.solve_ik([2.0, 0.0, 0.3], grasp_rotation(0.0))
    assert not result.reached
    assert result.position_error_m > 0.5
    with pytest.raises(UnreachablePose, match="out of reach"):
        result.require()


@pytest.mark.parametrize("world", ["alone", "cloth_world"])
def test_the_servos_hold_a_pose_under_gravity_while_the_gripper_closes(world, request):
    model, sawyer = request.getfixturevalue(world)
    data = mujoco.MjData(model)
    sawyer.set_arm_q(data, sawyer.solve_ik([0.3, 0.3, 0.05], grasp_rotation(45.0)).require())
    start = sawyer.grasp_pose(data)[0]
    sawyer.close_gripper(data)  # the jaws' reaction must not move the arm either
    for _ in range(round(1.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    assert np.linalg.norm(sawyer.grasp_pose(data)[0] - start) < 0.001
    assert np.abs(data.qvel[sawyer.dof_index]).max() < 1e-3


def test_the_lower_fingertips_nose_runs_flat_and_lowest_under_a_cloths_edge(alone):
    # the sliding grasp's pose: tilted 45 degrees, sliding along +x. The nose's bottom face is
    # then horizontal and the gripper's lowest point; its leading edge is 8 mm ahead of the
    # pad's tip, and its top face rises at about 20 degrees (the ramp the cloth's edge meets)
    from sim_robot.grasp_settings import SlideGrasp

    model, sawyer = alone
    data = mujoco.MjData(model)
    grasp = SlideGrasp.toward(np.array([0.0, 0.0, 0.02]), np.array([1.0, 0.0]))
    pose = grasp.pre_slide
    sawyer.set_arm_q(data, sawyer.solve_ik(pose[:3, 3], pose[:3, :3]).require())
    geom = model.geom(sawyer.prefix + "nose_neg")
    mesh = model.mesh(geom.dataid[0])
    local = model.mesh_vert[mesh.vertadr[0]:mesh.vertadr[0] + mesh.vertnum[0]]
    world = data.geom_xpos[geom.id] + local @ data.geom_xmat[geom.id].reshape(3, 3).T
    bottom = world[np.argsort(world[:, 2])[:4]]
    assert np.ptp(bottom[:, 2]) < 2e-5  # horizontal (to the IK residual: microns over 8 mm)
    fingers = {model.body(sawyer.prefix + n).id for n in ("finger_pos", "finger_neg")}
    signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
    for box in (i for i in range(model.ngeom) if model.geom_bodyid[i] in fingers
                and model.geom_type[i] == mujoco.mjtGeom.mjGEOM_BOX):  # pads and fingers
        corners = data.geom_xpos[box] + (signs * model.geom_size[box]) @ \
            data.geom_xmat[box].reshape(3, 3).T
        assert bottom[:, 2].max() <= corners[:, 2].min() + 2e-5
    lead = bottom[:, 0].max()
    pad = data.geom_xpos[model.geom(sawyer.prefix + "pad_neg").id]
    assert lead - bottom[:, 0].min() == pytest.approx(0.008, abs=1e-6)  # 8 mm ahead
    top = world[np.argmax(world[:, 2])]
    ramp = math.degrees(math.atan2(top[2] - bottom[0, 2], lead - top[0]))
    assert 17 < ramp < 23 and lead > pad[0]


def test_a_servo_move_settles_on_the_ik_pose(alone):
    model, sawyer = alone
    data = mujoco.MjData(model)
    sawyer.set_arm_q(data, sawyer.park_q)
    target = np.array([0.0, 0.0, 0.1])
    sawyer.command(data, sawyer.solve_ik(target, grasp_rotation(0.0)).require())
    for _ in range(round(3.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    assert np.linalg.norm(sawyer.grasp_pose(data)[0] - target) < 0.001


def test_the_gripper_opens_to_68_mm_and_closes_with_its_force_limit():
    model = sawyer_world()  # its own: the grip force is set on the model
    sawyer = Sawyer(model)
    data = mujoco.MjData(model)
    sawyer.set_arm_q(data, sawyer.home_q)
    jaws = [model.jnt_qposadr[model.joint(f"sawyer/jaw_{side}").id] for side in ("pos", "neg")]
    sawyer.command_gripper(data, 0.068)
    for _ in range(round(0.5 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    assert sawyer.gripper_opening(data) == pytest.approx(0.068, abs=0.001)
    assert abs(data.qpos[jaws[0]] - data.qpos[jaws[1]]) < 0.0005  # symmetric
    sawyer.set_grip_force(30.0)
    sawyer.close_gripper(data)
    for _ in range(round(0.5 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    assert abs(sawyer.gripper_opening(data)) < 0.001
    assert data.actuator_force[sawyer.gripper_actuator] == pytest.approx(-30.0)
    with pytest.raises(ValueError, match="5.0..50.0"):
        sawyer.set_grip_force(80.0)


def robot_pixels(model, data, sawyer, camera, size, widen_deg=0.0):
    """Pixels of the arm (pedestal and fixed base excluded) in a camera's segmentation."""
    arm = [g for g in range(model.ngeom) if model.geom_bodyid[g] in sawyer.body_ids
           and model.geom_bodyid[g] != sawyer.base_body]
    camera_id = model.camera(camera).id
    fovy = model.cam_fovy[camera_id]
    model.cam_fovy[camera_id] = fovy + widen_deg
    renderer = mujoco.Renderer(model, size[1], size[0])
    try:
        renderer.enable_segmentation_rendering()
        renderer.update_scene(data, camera)
        segmentation = renderer.render()
    finally:
        renderer.close()
        model.cam_fovy[camera_id] = fovy
    geoms = segmentation[:, :, 0][segmentation[:, :, 1] == mujoco.mjtObj.mjOBJ_GEOM]
    return int(np.isin(geoms, arm).sum())


def test_the_park_pose_keeps_the_arm_out_of_the_kinects_view(cloth_world):
    model, sawyer = cloth_world
    data = mujoco.MjData(model)
    sawyer.set_arm_q(data, sawyer.home_q)
    assert robot_pixels(model, data, sawyer, "depth", DEPTH_SIZE) > 1000  # it can be seen
    sawyer.set_arm_q(data, sawyer.park_q)
    assert robot_pixels(model, data, sawyer, "depth", DEPTH_SIZE, widen_deg=20.0) == 0
    assert robot_pixels(model, data, sawyer, "color", COLOR_SIZE) == 0
