"""Each default of the grasp execution is written once: the modules that use it share the one
constant (or read the robot model), and the values that differ on purpose are named apart."""

import dataclasses
import re

import mujoco
import pytest

from paintlabel.errors import PaintlabelError
from paintlabel.eval_grasp.config import EvalGraspConfig, ExecutionConfig
from paintlabel.grasp.poses import SlideSettings
from paintlabel.simulate.config import SimulateConfig
from sim_robot.cloth import MAX_VERTICES, MIN_VERTICES, ClothConfig
from sim_robot.gl import check_gl
from sim_robot.grasp_execution import CLOSE_TARGET_M
from sim_robot.grasp_settings import PREGRASP_HEIGHT_M, ExecutionSettings
from sim_robot.robot import SAWYER_XML, PadShape, Sawyer, sawyer_world
from tests.conftest import REPO


def test_the_pregrasp_height_is_one_constant_and_the_evaluation_descends_less():
    assert SlideSettings().approach_height_m is PREGRASP_HEIGHT_M
    assert ExecutionSettings().approach_height_m is PREGRASP_HEIGHT_M
    # the evaluation's own, a field of its [execution] table: placed, not moved there
    assert ExecutionConfig().approach_height_m < PREGRASP_HEIGHT_M
    assert EvalGraspConfig().execution_settings().approach_height_m == \
        ExecutionConfig().approach_height_m


def test_the_gripper_targets_come_from_the_model_and_one_named_constant():
    model = sawyer_world()
    arm = Sawyer(model)
    low, high = model.actuator_ctrlrange[arm.gripper_actuator]
    assert arm.close_ctrl == low == -0.005  # written once, in sawyer.xml
    data = mujoco.MjData(model)
    arm.close_gripper(data)
    assert data.ctrl[arm.gripper_actuator] == arm.close_ctrl
    # the execution's close target lies past closed, inside the servo's range, and saturates
    # the servo at the forces the execution uses
    assert arm.close_ctrl <= CLOSE_TARGET_M < 0.0
    kp = model.actuator_gainprm[arm.gripper_actuator, 0]
    settings = ExecutionSettings()
    assert kp * -CLOSE_TARGET_M > max(settings.grip_force_n, settings.hold_force_n)


def test_the_vertex_bounds_are_the_cloths_in_every_config():
    for config in (SimulateConfig, EvalGraspConfig):
        field = {f.name: f for f in dataclasses.fields(config)}["vertices"]
        assert (field.metadata["ge"], field.metadata["le"]) == (MIN_VERTICES, MAX_VERTICES)
    assert ClothConfig(vertices=MIN_VERTICES).validate() == []
    assert ClothConfig(vertices=MAX_VERTICES).validate() == []
    assert ClothConfig(vertices=MIN_VERTICES - 1).validate()
    assert ClothConfig(vertices=MAX_VERTICES + 1).validate()


def test_one_gl_check_with_one_message(monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "no-such-backend")
    with pytest.raises(PaintlabelError, match="MUJOCO_GL=no-such-backend") as error:
        check_gl()
    assert "libegl1" in str(error.value)
    # no other module opens its own GL context to check, or words its own install hint
    others = [path.relative_to(REPO).as_posix()
              for package in ("paintlabel", "sim_robot") for path in (REPO / package).rglob("*.py")
              if path.name != "gl.py"
              and re.search(r"GLContext|libegl|libosmesa", path.read_text())]
    assert others == []


def test_the_pad_shape_is_read_from_the_model():
    # the model's pads as sawyer.xml defines them: 3 mm thick, 2 cm wide, 7 cm long
    assert Sawyer(sawyer_world()).pad_shape == PadShape(0.003, 0.01, 0.07)
    # and another model's pads, not numbers of its own
    spec = mujoco.MjSpec.from_file(str(SAWYER_XML))
    for name in ("pad_pos", "pad_neg"):
        spec.geom(name).size = [0.002, 0.012, 0.03]
    assert Sawyer(spec.compile(), prefix="").pad_shape == PadShape(0.004, 0.012, 0.06)


def test_the_slide_geometry_is_written_once():
    """The grasp poses, a hand-placed grasp and the evaluation's executor share the paper's
    slide: 4 cm finger gap, 45 deg tilt, 2 cm before and 4 cm past the edge point."""
    import inspect
    import math

    from paintlabel.eval_grasp import attempt
    from sim_robot import grasp_settings, grasp_world
    from sim_robot.grasp_settings import SlideGrasp

    settings = SlideSettings()
    assert settings.finger_gap_m is grasp_settings.FINGER_GAP_M
    assert settings.tilt_deg is grasp_settings.SLIDE_TILT_DEG
    assert settings.before_m is grasp_settings.BEFORE_EDGE_M
    assert settings.past_m is grasp_settings.PAST_EDGE_M
    defaults = inspect.signature(SlideGrasp.toward).parameters
    assert defaults["finger_gap_m"].default is grasp_settings.FINGER_GAP_M
    assert defaults["tilt_rad"].default == math.radians(grasp_settings.SLIDE_TILT_DEG)
    assert defaults["before_m"].default is grasp_settings.BEFORE_EDGE_M
    assert defaults["past_m"].default is grasp_settings.PAST_EDGE_M
    for module in (attempt, grasp_world):  # no literal of their own left in them
        source = inspect.getsource(module)
        assert "radians(45" not in source and "gripper(scene.data, 0.04)" not in source
