"""The MuJoCo scene: a dark matte table, the cloth, the Kinect rig — and, later, a robot.

``ClothScene`` owns one compiled model and its data. It knows the cloth's vertices (their
world positions and their UV on the flat cloth), places the cloth, pins vertices to scripted
"hands" (kinematic constraints: a held vertex follows the hand exactly), steps the physics
and notices when it goes unstable. Rendering lives in ``render.py`` and works from a bare
``qpos``, so frames can be rendered in other processes than the one simulating.
"""

from __future__ import annotations

import os
import tempfile
import zlib
from pathlib import Path

import cv2
import mujoco
import numpy as np

from paintlabel.errors import PaintlabelError
from sim_robot.camera import COLOR_SIZE
from sim_robot.config import SceneConfig
from sim_robot.paint import Paint, label_texture, paint_classes, paint_texture

__all__ = ["PERTURB_ENV", "ClothScene", "SceneConfig", "perturb_cloth", "scene_xml"]

# The robustness check (tests, .ci/run): with this set to a length in metres (e.g. 1e-9), every
# cloth state a scene starts from (placed flat, or restored) gets seeded noise of that size on
# its vertices: a stand-in for another CPU's last bits, so an assertion that hangs on one
# marginal physical outcome fails where it is written, not on the next machine.
PERTURB_ENV = "PAINTLABEL_SIM_PERTURB_M"

TABLE_GROUP = 1  # hidden in the ground-truth render
ROBOT_GROUP = 2  # the arm, its gripper and pedestal (robots/sawyer): hidden there too
TEXTURE_PX = 512
# The cloth's friction on the table: the fabric of sim_robot.cloth on a smooth hard surface
# (Kan & Lam 2013, KES-FB4 MIU 0.20 against the tester's steel contactor). The table's
# priority makes this the coefficient of every cloth-table contact (MuJoCo otherwise takes
# the larger of the two geoms' coefficients); the cloth's own is for cloth on cloth.
TABLE_FRICTION = 0.2


def _rgba(rgb: tuple[int, int, int]) -> str:
    return " ".join(f"{c / 255:.4f}" for c in rgb) + " 1"


def scene_xml(config: SceneConfig, texture_dir: Path) -> str:
    classes = paint_classes(config.cloth.side_m, config.paint, TEXTURE_PX)
    # the ground truth keeps the paper's regions on an unpainted cloth too: the grasp
    # evaluation's oracle segments the plain white cloth by them
    regions = classes if config.paint is not None else paint_classes(
        config.cloth.side_m, Paint(), TEXTURE_PX)
    paint_png, label_png = texture_dir / "paint.png", texture_dir / "label.png"
    # MuJoCo reads PNG rows top-down like everyone else; only their RGB order matters here
    cv2.imwrite(str(paint_png), paint_texture(classes, config.paint, config.cloth_rgb)[:, :, ::-1])
    cv2.imwrite(str(label_png), label_texture(regions)[:, :, ::-1])
    table = 2.4  # wider than both cameras see at the table, so every depth pixel hits it
    return f"""
<mujoco model="paintlabel-cloth">
  <compiler autolimits="true"/>
  <option timestep="{config.timestep_s:.9g}" solver="{config.solver}"
          iterations="{config.solver_iterations}" tolerance="{config.solver_tolerance:.6g}"
          integrator="discrete"{_sleep_xml(config)}
  <visual>
    <global offwidth="{COLOR_SIZE[0]}" offheight="{COLOR_SIZE[1]}"/>
    <quality shadowsize="0"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.25 0.25 0.25" specular="0 0 0"/>
    <rgba haze="0 0 0 1"/>
  </visual>
  <asset>
    <texture name="paint" type="2d" file="{paint_png}"/>
    <texture name="label" type="2d" file="{label_png}"/>
    <material name="cloth" texture="paint" rgba="1 1 1 1" specular="0" shininess="0"/>
    <material name="label" texture="label" rgba="1 1 1 1" emission="1" specular="0"
              shininess="0"/>
    <material name="table" rgba="{_rgba(config.table_rgb)}" specular="0" shininess="0"/>
  </asset>
  <worldbody>
    <light name="overhead" pos="0 0 1.6" dir="0 0 -1" directional="true" castshadow="false"
           diffuse="0.55 0.55 0.55" specular="0 0 0"/>
    <geom name="table" type="box" size="{table / 2:.4f} {table / 2:.4f} 0.05" pos="0 0 -0.05"
          material="table" group="{TABLE_GROUP}" friction="{TABLE_FRICTION} 0.005 0.0001"
          priority="1"/>
    {config.cloth.flexcomp_xml("cloth", config.cloth.radius_m)}
    {config.rig.mujoco_cameras_xml()}
    {config.extra_worldbody_xml}
  </worldbody>
</mujoco>"""


def _sleep_xml(config: SceneConfig) -> str:
    """The rest of the option element: sleeping enabled where the config asks for it (it must
    be in the model before any MjData is made: IK's and the clearance check's scratch data
    too, which otherwise take the arm for asleep)."""
    if config.sleep_tolerance_m_s is None:
        return "/>"
    return (f' sleep_tolerance="{config.sleep_tolerance_m_s:.6g}">'
            '<flag sleep="enable"/></option>')


class ClothScene:
    """One compiled scene and its simulation state."""

    def __init__(self, config: SceneConfig, model: mujoco.MjModel | None = None):
        """``model``: a prebuilt model of this config's world with more in it (the robot:
        ``robot.cloth_world_with_sawyer``); its cloth must be the first flex and its bodies'
        qpos come first, as they do when the extra bodies are attached after the cloth."""
        self.config = config
        if model is None:
            with tempfile.TemporaryDirectory(prefix="paintlabel-scene-") as tmp:
                model = mujoco.MjModel.from_xml_string(scene_xml(config, Path(tmp)))
        self.model = model
        self.data = mujoco.MjData(self.model)
        model = self.model
        vertex_bodies = model.flex_vertbodyid[: model.flex_vertnum[0]]
        joints = model.body_jntadr[vertex_bodies]
        self._qpos_index = (model.jnt_qposadr[joints][:, None] + np.arange(3)).astype(np.intp)
        self._qvel_index = (model.jnt_dofadr[joints][:, None] + np.arange(3)).astype(np.intp)
        self._rest = model.body_pos[vertex_bodies].copy()  # qpos = 0 puts a vertex here
        self.vertex_uv = config.cloth.vertex_uv()
        self.material_ids = {name: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_MATERIAL, name)
                             for name in ("cloth", "label")}
        self.base_light = model.light_diffuse.copy()
        self._perturb_m = perturbation_m()
        mujoco.mj_forward(model, self.data)
        self._warnings = self._warning_count()

    @property
    def n_vertices(self) -> int:
        return len(self._rest)

    def positions(self) -> np.ndarray:
        """(N, 3) world positions of the cloth's vertices (metres)."""
        return self.data.qpos[self._qpos_index] + self._rest

    def velocities(self) -> np.ndarray:
        return self.data.qvel[self._qvel_index]

    def set_positions(self, positions: np.ndarray, velocities: np.ndarray | None = None) -> None:
        self.data.qpos[self._qpos_index] = positions - self._rest
        self.data.qvel[self._qvel_index] = 0.0 if velocities is None else velocities

    def place_flat(self, center_xy: np.ndarray, angle_rad: float, perturb: bool = True) -> None:
        """The cloth flat on the table, centred at ``center_xy``, rotated by ``angle_rad``.
        ``perturb=False``: never perturbed under ``PERTURB_ENV`` (the start of a seeded drop,
        which agrees across CPUs as measured in docs/reproducibility.md)."""
        side = self.config.cloth.side_m
        local = self.vertex_uv - side / 2
        c, s = np.cos(angle_rad), np.sin(angle_rad)
        xy = local @ np.array([[c, s], [-s, c]]) + center_xy
        height = np.full((len(xy), 1), self.config.cloth.radius_m)
        mujoco.mj_resetData(self.model, self.data)
        self.set_positions(np.hstack([xy, height]))
        mujoco.mj_forward(self.model, self.data)
        self.accept_state(perturb)

    def pin(self, vertices: np.ndarray, targets: np.ndarray, velocity: np.ndarray) -> None:
        """Held vertices follow their hand: position and velocity set before a step."""
        self.data.qpos[self._qpos_index[vertices]] = targets - self._rest[vertices]
        self.data.qvel[self._qvel_index[vertices]] = velocity

    def step(self) -> None:
        mujoco.mj_step(self.model, self.data)

    def asleep(self) -> bool:
        """MuJoCo has put the cloth to sleep (``SceneConfig.sleep_tolerance_m_s``): the flex
        sleeps and wakes as a whole, so its first vertex's body tells."""
        return not self.data.body_awake[self.model.flex_vertbodyid[0]]

    def get_state(self) -> np.ndarray:
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        state = np.empty(mujoco.mj_stateSize(self.model, spec))
        mujoco.mj_getState(self.model, self.data, state, spec)
        return state

    def set_state(self, state: np.ndarray) -> None:
        mujoco.mj_setState(self.model, self.data, state, mujoco.mjtState.mjSTATE_INTEGRATION)
        mujoco.mj_forward(self.model, self.data)
        self.accept_state()

    def accept_state(self, perturb: bool = True) -> None:
        """The current state (placed, set, or restored from outside with the warm start) is
        the new start: the baseline of :meth:`instability`, perturbed under ``PERTURB_ENV``."""
        if self._perturb_m and perturb:
            # seeded by the state itself: the same start gets the same noise whichever process
            # or order reaches it
            perturb_cloth(self, self._perturb_m, zlib.crc32(self.data.qpos.tobytes()))
        self._warnings = self._warning_count()

    def set_light(self, gain: float) -> None:
        """Scale the overhead light: the mild lighting variation between episodes."""
        self.model.light_diffuse[:] = self.base_light * gain

    def _warning_count(self) -> int:
        return int(sum(w.number for w in self.data.warning))

    def instability(self) -> str | None:
        """Why the simulation can no longer be trusted, or None."""
        positions = self.positions()
        if not np.all(np.isfinite(self.data.qpos)) or not np.all(np.isfinite(self.data.qvel)):
            return "NaN in the state"
        if self._warning_count() > self._warnings:
            return "MuJoCo reported a warning (bad acceleration or too many contacts)"
        if positions[:, 2].min() < -0.02:  # 2 cm into the table top: through it, not a dent
            return "cloth passed through the table"
        if np.abs(positions[:, :2]).max() > 1.0 or positions[:, 2].max() > 1.0:
            return "cloth left the scene"
        if np.abs(self.velocities()).max() > 20.0:
            return "cloth vertices moving faster than 20 m/s"
        return None


def perturbation_m() -> float:
    """``PERTURB_ENV``'s length in metres (0 when unset), or a clear error."""
    text = os.environ.get(PERTURB_ENV) or "0"
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not 0.0 <= value < 1e-3:
        raise PaintlabelError(f"{PERTURB_ENV} must be a length in metres from 0 to 1e-3 (e.g. "
                              f"1e-9), not {text!r}")
    return value


def perturb_cloth(scene: ClothScene, scale_m: float, seed: int) -> None:
    """Move every cloth vertex by seeded noise uniform in +-``scale_m`` per axis (velocities
    kept): a start state that differs from the given one by about what another CPU's rounding
    makes of it after a few steps."""
    noise = np.random.default_rng([seed, 0x9E37]).uniform(-scale_m, scale_m,
                                                           (scene.n_vertices, 3))
    scene.data.qpos[scene._qpos_index] += noise
    mujoco.mj_forward(scene.model, scene.data)
