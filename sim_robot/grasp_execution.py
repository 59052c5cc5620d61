"""Executing a sliding pinch grasp with the Sawyer in the cloth scene, and what came of it.

The grasp arrives as arrays (the poses of ``paintlabel.grasp.poses``, which this package does
not import): the tilted pre-slide and slide-end poses of the tool centre point (TCP, site
``grasp``), 4 x 4 with the gripper axes as columns (z approach, x the closing line, the lower
fingertip on the -x jaw). The executor plans every pose by IK first (an unreachable one is
reported and never driven into), then drives the arm with speed-limited joint trajectories:
park -> above the pre-slide pose -> pre-slide (the lower fingertip just above the table, before
the edge) -> slide under the edge -> close slowly, stopping when the cloth presses both pads'
inner faces -> lift. After the lift it reports which cloth vertices lie between the pads,
whether the cloth left the table, and whether the simulation stayed sane.

``mode``: "friction" (the default, ``FRICTION``) lifts by pad contact and friction alone (9 of
10 measured edge grasps, sim_robot/README.md), at a 1 ms step from the close on. "attached"
(``ATTACHED``, the SoftGym-style fallback, at the scene's 4 ms step: about 3 times cheaper)
pins the vertices lying between the pads to the fingers' frame for the lift, only when both
closing pads press cloth with the pads still apart — the slide, the contacts and the choice of
vertices stay physical.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import cv2
import mujoco
import numpy as np

from sim_robot.grasp_outcome import GraspOutcome, GraspStatus
from sim_robot.grasp_plan import free_plan
from sim_robot.grasp_settings import ATTACHED, FRICTION, ExecutionSettings, SlideGrasp
from sim_robot.pinch import (
    PadSettings,
    PinchedPoints,
    between_pads,
    edge_pinch,
    pad_contacts,
    pinched_points,
)
from sim_robot.robot import JOINT_SPEED_LIMITS, Sawyer
from sim_robot.scene import ClothScene

__all__ = ["ATTACHED", "FRICTION", "ExecutionSettings", "GraspOutcome", "GraspStatus",
           "SlideGrasp", "between_pads", "edge_pinch", "execute_grasp", "pad_contacts",
           "pinched_points"]

Observer = Callable[[str, float], None]

# The servo target (pad distance, m) the close ramps down to and, with ``hold_force_n``,
# squeezes at: 4 mm past closed, so the servo saturates at its force limit (kp 10^4 N/m x 4 mm
# = 40 N, far past the default 1 N hold and 5 N grip). Not the model's -5 mm (Sawyer.close_ctrl),
# which is sized for the WSG-32's full 50 N: -4 mm is what every evaluation so far ran with,
# and it decides when a close that never meets the cloth ends (so, bit for bit, its results).
CLOSE_TARGET_M = -0.004


class _Driver:
    """Steps the scene while the arm's servos follow a joint trajectory."""

    def __init__(self, scene: ClothScene, arm: Sawyer, settings: ExecutionSettings,
                 observer: Observer | None = None):
        self.scene, self.arm, self.settings = scene, arm, settings
        self.observer, self.phase, self.time_s, self._next_observation = observer, "start", 0.0, 0.0
        model = scene.model
        # the servos' velocity term lags a moving target by kv/kp x speed: feed it forward
        gains = model.actuator_gainprm[arm.arm_actuators, 0]
        self._lead = -model.actuator_biasprm[arm.arm_actuators, 2] / gains
        self.attach: tuple[np.ndarray, np.ndarray] | None = None  # vertices, TCP-frame offsets
        self.problem: str | None = None
        self._renderer: mujoco.Renderer | None = None
        self.images: dict[str, Path] = {}

    def step(self, n: int = 1) -> bool:
        for _ in range(n):
            if self.attach is not None:
                self._pin()
            self.scene.step()
            if self.attach is not None:
                self._pin()
            self.time_s += self.scene.model.opt.timestep
            if self.observer is not None and self.time_s >= self._next_observation:
                self.observer(self.phase, self.time_s)
                self._next_observation += self.settings.observe_every_s
        self.problem = self.problem or self.scene.instability()
        return self.problem is None

    def _pin(self) -> None:
        vertices, offsets = self.attach
        tcp, rotation = self.arm.grasp_pose(self.scene.data)
        velocity = np.zeros(6)
        mujoco.mj_objectVelocity(self.scene.model, self.scene.data, mujoco.mjtObj.mjOBJ_SITE,
                                 self.arm.grasp_site, velocity, 0)
        targets = tcp + offsets @ rotation.T
        spin = np.cross(velocity[:3], targets - tcp)
        self.scene.pin(vertices, targets, velocity[3:] + spin)

    def follow(self, times: np.ndarray, qs: np.ndarray) -> bool:
        """Servo along joint waypoints ``qs`` at ``times`` (linear between them)."""
        dt = self.scene.model.opt.timestep
        for t in np.arange(0.0, times[-1] + dt / 2, dt):
            i = int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2))
            a = (t - times[i]) / (times[i + 1] - times[i])
            qdot = (qs[i + 1] - qs[i]) / (times[i + 1] - times[i])
            self.arm.command(self.scene.data, qs[i] + a * (qs[i + 1] - qs[i])
                             + self._lead * qdot)
            if not self.step():
                return False
        self.arm.command(self.scene.data, qs[-1])
        return self.step(int(self.settings.settle_s / dt))  # servos settle on the last point

    def on_track(self, position: np.ndarray, phase: str) -> bool:
        """Did the TCP get where the plan put it? A link pressed against the pedestal or the
        table stops the arm short of poses IK reached (IK ignores collisions)."""
        error = np.linalg.norm(self.arm.grasp_pose(self.scene.data)[0] - position)
        if error > self.settings.track_tolerance_m:
            self.problem = f"arm blocked: {error * 1000:.0f} mm short at the end of the {phase}"
        return self.problem is None

    def move(self, q_from: np.ndarray, q_to: np.ndarray) -> bool:
        """A free joint move, smoothstep-timed so the peak speed keeps to the limits."""
        speed = self.settings.speed_fraction * JOINT_SPEED_LIMITS
        duration = max(1.5 * float(np.max(np.abs(q_to - q_from) / speed)), 0.2)
        s = np.linspace(0.0, 1.0, 41)
        ease = s * s * (3 - 2 * s)
        return self.follow(s * duration, q_from + ease[:, None] * (q_to - q_from))

    def snapshot(self, phase: str) -> None:
        directory = self.settings.record_dir
        if directory is None:
            return
        model, data = self.scene.model, self.scene.data
        if self._renderer is None:
            self._renderer = mujoco.Renderer(model, 480, 640)
        tcp, rotation = self.arm.grasp_pose(data)
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        # look along the gripper's y: the closing line and the slide lie in the picture
        side = rotation[:, 1]
        camera.azimuth = math.degrees(math.atan2(side[1], side[0]))
        # from just above the table top, so the flat cloth in front hides little
        camera.elevation, camera.distance = -2.0, 0.16
        camera.lookat[:] = tcp - 0.015 * rotation[:, 2]
        option = mujoco.MjvOption()
        self._renderer.update_scene(data, camera, option)
        path = Path(directory) / f"{len(self.images):02d}_{phase}.png"
        path.parent.mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(path), self._renderer.render()[:, :, ::-1])
        self.images[phase] = path

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()


def _timed(qs: np.ndarray, length_m: float, speed_m_s: float, fraction: float) -> np.ndarray:
    """Waypoint times for a Cartesian segment: its speed, or slower where a joint would exceed
    its limit; then eased (smoothstep in time, the same duration), so the segment starts and
    ends at rest. At constant speed the servo's fed-forward lead (kv/kp x speed, 0.1 s) was
    dropped at once at the last waypoint and the arm overshot by about that: 1 cm into the
    table at the end of the descent, the fingertip then pressing the cloth into it. Eased, the
    peak speed is 1.5 times the nominal one, still within 0.75 of the joint limits."""
    nominal = length_m / speed_m_s / (len(qs) - 1)
    steps = np.abs(np.diff(qs, axis=0)) / (fraction * JOINT_SPEED_LIMITS)
    times = np.concatenate([[0.0], np.cumsum(np.maximum(steps.max(axis=1), nominal))])
    duration = times[-1]
    # the time at which smoothstep(t / duration) reaches each waypoint's share of the path
    share = np.clip(times / duration, 0.0, 1.0)
    eased = 0.5 - np.sin(np.arcsin(1.0 - 2.0 * share) / 3.0)
    eased[0], eased[-1] = 0.0, 1.0
    return eased * duration


def execute_grasp(scene: ClothScene, arm: Sawyer, grasp: SlideGrasp,
                  settings: ExecutionSettings = ExecutionSettings(),
                  observer: Observer | None = None) -> GraspOutcome:
    """Run one sliding pinch grasp in ``scene`` (its cloth already placed) and judge it.
    ``observer(phase, simulated_seconds)`` is called every ``settings.observe_every_s`` of
    simulated time while the arm moves (e.g. to log the scene to Rerun)."""
    if settings.mode not in ("friction", "attached"):
        raise ValueError(f"mode must be 'friction' or 'attached', not {settings.mode!r}")
    # the mode that held the cloth: "attached" only once vertices were attached
    outcome = GraspOutcome(mode="friction", reached=False, status=GraspStatus.UNREACHABLE)
    pre, post = np.asarray(grasp.pre_slide, float), np.asarray(grasp.post_slide, float)
    (start, rotation), (end, end_rotation) = (pre[:3, 3].copy(), pre[:3, :3]), \
        (post[:3, 3].copy(), post[:3, :3])
    # the poses put the inner fingertip at the grasp point; the outer corner hangs lower, so
    # both poses are shifted to put that corner ``tip_clearance`` over the table
    lowest = start[2] - (grasp.finger_gap_m / 2 + arm.pad_shape.thickness_m) * rotation[2, 0]
    lift = settings.table_z_m + settings.tip_clearance_m - lowest
    start[2] += lift
    end[2] += lift
    above = start + np.array([0.0, 0.0, settings.approach_height_m])
    top = end + np.array([0.0, 0.0, settings.lift_m])

    # plan everything before moving anything
    q_above = arm.solve_ik(above, rotation)
    if not q_above.reached:
        outcome.unreachable = "above the pre-slide pose"
        return outcome
    plans = free_plan(arm, q_above.q, (above, start, end, top), (rotation, end_rotation),
                       settings.waypoint_m, outcome)
    if plans is None:
        return outcome
    q_above = plans.pop("above")
    outcome.reached, outcome.status = True, GraspStatus.UNSTABLE

    driver = _Driver(scene, arm, settings, observer)
    saved = PadSettings(scene.model, arm)
    try:
        driver.phase = "approach"
        ok = _start(driver, q_above[0], grasp.finger_gap_m)
        driver.snapshot("above")
        for name, goal, speed, length in (
                ("descend", start, settings.descend_speed_m_s, settings.approach_height_m),
                ("slide", end, settings.slide_speed_m_s, float(np.linalg.norm(end - start)))):
            qs, driver.phase = plans[name], name
            ok = ok and driver.follow(_timed(qs, length, speed, settings.speed_fraction), qs)
            ok = ok and driver.on_track(goal, name)
            driver.snapshot(name)
        if not ok:
            return _finish(outcome, driver, scene, arm, settings)
        if settings.stiff_pads:
            saved.stiffen(settings.grasp_timestep_s or scene.model.opt.timestep)
        if settings.grasp_timestep_s is not None:
            scene.model.opt.timestep = settings.grasp_timestep_s
        driver.phase = "close"
        ok = _close(driver, outcome, settings, grasp.finger_gap_m)
        driver.snapshot("closed")
        if ok and settings.mode == "attached" and outcome.pinched:
            _attach(driver, outcome)
        qs, driver.phase = plans["lift"], "lift"
        ok = ok and driver.follow(_timed(qs, settings.lift_m, settings.lift_speed_m_s,
                                         settings.speed_fraction), qs)
        driver.phase = "hold"
        hold = int(settings.hold_s / scene.model.opt.timestep)
        window = min(_window_steps(scene.model.opt.timestep), hold)
        ok = ok and driver.step(hold - window)
        held = _sampled_points(driver, window) if ok else None
        driver.snapshot("lifted")
        return _finish(outcome, driver, scene, arm, settings, held)
    finally:
        saved.restore()
        driver.close()


def _start(driver: _Driver, q_above: np.ndarray, gap: float) -> bool:
    """From the park pose to above the pre-slide pose, or placed there (fast tests)."""
    scene, arm, data = driver.scene, driver.arm, driver.scene.data
    arm.set_grip_force(driver.settings.grip_force_n)
    arm.command_gripper(data, gap)
    if driver.settings.start_from_park:
        arm.set_arm_q(data, arm.park_q)
        driver.snapshot("park")
        return driver.move(arm.park_q, q_above)
    arm.set_arm_q(data, q_above)
    for jaw in ("jaw_pos", "jaw_neg"):
        data.qpos[arm.model.jnt_qposadr[arm.model.joint(arm.prefix + jaw).id]] = gap / 2
    return driver.step(int(0.2 / scene.model.opt.timestep))


def _attach(driver: _Driver, outcome: GraspOutcome) -> None:
    """The fallback: the vertices between the pads, and those of elements pressed by both
    pads, follow the fingers' frame from now on."""
    scene, arm = driver.scene, driver.arm
    touching, _ = pad_contacts(scene, arm)
    vertices = np.union1d(between_pads(scene, arm),
                          np.array(sorted(touching[0] & touching[1]), np.intp))
    tcp, rotation = arm.grasp_pose(scene.data)
    driver.attach = (vertices, (scene.positions()[vertices] - tcp) @ rotation)
    outcome.attached, outcome.mode = vertices, "attached"


def _close(driver: _Driver, outcome: GraspOutcome, settings: ExecutionSettings,
           gap: float) -> bool:
    """Ramp the servo's pad-distance target down (fast through air, ``free_close_speed_m_s``,
    until both pads touch cloth) until the cloth pushes back on BOTH pads with
    ``contact_force_n`` (or the pads meet), then hold that target (or ``hold_force_n``): the
    grip is a fraction of a newton, as a 30 g cloth needs, not the grip force limit slammed
    onto 0.2 g vertices that the soft contacts would then let through the pads."""
    scene, arm, data = driver.scene, driver.arm, driver.scene.data
    dt = scene.model.opt.timestep
    target, fast = gap, settings.free_close_speed_m_s is not None
    while target > CLOSE_TARGET_M:
        target -= (settings.free_close_speed_m_s if fast else settings.close_speed_m_s) * dt
        data.ctrl[arm.gripper_actuator] = target
        if not driver.step():
            return False
        _, force = pad_contacts(scene, arm)
        if fast and min(force) > 0.0:
            # both pads on the cloth: from here on slowly, the servo target brought back to
            # the pads' opening so the fast ramp's lead does not slam them together
            fast, target = False, max(target, arm.gripper_opening(data))
        if (min(force) >= settings.contact_force_n
                and arm.gripper_opening(data) <= settings.pinch_opening_m):
            break
    if settings.hold_force_n is not None:
        # from here on a constant squeeze: the servo aims past closed and saturates at the
        # hold force (below the WSG-32's 5 N, which the soft contacts let through 0.2 g vertices)
        scene.model.actuator_forcerange[arm.gripper_actuator] = (-settings.hold_force_n,
                                                                 settings.hold_force_n)
        data.ctrl[arm.gripper_actuator] = CLOSE_TARGET_M
    window = _window_steps(dt)
    ok = driver.step(int(0.3 / dt) - window)
    outcome.closed_points = _sampled_points(driver, window)
    ok = ok and driver.problem is None
    outcome.pads_touched = tuple(bool((outcome.closed_points.pad == side).any())
                                 for side in (0, 1))
    # pads closer than the cloth is thick met through it: whatever they touch is not pinched
    outcome.pinched = all(outcome.pads_touched) and _apart(scene, arm, settings)
    return ok


# what the pads touch is sampled over the last 0.1 s of the settle after the close and of the
# hold after the lift, every step: a contact that flickers on and off between steps (a vertex
# resting on a pad at the contact's threshold) is still seen, so the verdict does not hang on
# which side of the threshold the final step's last bits fall
CONTACT_WINDOW_S = 0.1


def _window_steps(dt: float) -> int:
    return max(int(round(CONTACT_WINDOW_S / dt)), 1)


def _sampled_points(driver: _Driver, steps: int) -> PinchedPoints:
    """Step ``steps`` times (0: the present only) and return every point the pads' inner
    faces touched at the end of any of them, each once."""
    scene, arm = driver.scene, driver.arm
    samples = [pinched_points(scene, arm)]
    for _ in range(steps):
        if not driver.step():
            break
        samples.append(pinched_points(scene, arm))
    return PinchedPoints.union(samples)


def _apart(scene: ClothScene, arm: Sawyer, settings: ExecutionSettings) -> bool:
    """Pads closed onto cloth between them: not met through it, not stopped on a ridge."""
    opening = arm.gripper_opening(scene.data)
    return scene.config.cloth.radius_m <= opening <= settings.pinch_opening_m + 0.001


def _finish(outcome: GraspOutcome, driver: _Driver, scene: ClothScene, arm: Sawyer,
            settings: ExecutionSettings, held: PinchedPoints | None = None) -> GraspOutcome:
    outcome.instability = driver.problem
    outcome.images = dict(driver.images)
    outcome.simulated_s = driver.time_s
    outcome.opening_m = arm.gripper_opening(scene.data)
    outcome.lowest_z_m = float(np.nanmin(scene.positions()[:, 2]))
    if driver.problem is not None:
        outcome.status = (GraspStatus.BLOCKED if driver.problem.startswith("arm blocked")
                          else GraspStatus.UNSTABLE)
        return outcome
    touching, _ = pad_contacts(scene, arm)
    outcome.pinched_points = held if held is not None else pinched_points(scene, arm)
    # between the pads: vertices in the slab, and those of elements pressed by both pads
    # (a pressed element's vertices can lie outside the 2 cm pads on the 2.5 cm grid)
    outcome.between = np.union1d(between_pads(scene, arm),
                                 np.array(sorted(touching[0] & touching[1]), np.intp))
    # vertices resting on the table sit a radius (1 mm) up, on another layer 3 mm: "off the
    # table" is well above both
    outcome.off_table = bool(outcome.lowest_z_m > 0.006 + scene.config.cloth.radius_m)
    # held: cloth between the pads, closed onto it, and either attached or pressed by both
    # (off the table is reported apart: from an edge a 30 cm cloth hangs up to 32 cm)
    touched = len(outcome.attached) > 0 or {0, 1} <= set(outcome.pinched_points.pad.tolist())
    # a cloth held from a point hangs well below it; one bunched up around the fingers does not
    hanging = arm.grasp_pose(scene.data)[0][2] - outcome.lowest_z_m > 0.4 * \
        scene.config.cloth.side_m
    if touched and len(outcome.between) and _apart(scene, arm, settings):
        outcome.status = GraspStatus.LIFTED if hanging else GraspStatus.TANGLED
    elif any(outcome.pads_touched):
        outcome.status = GraspStatus.DROPPED
    else:
        outcome.status = GraspStatus.MISSED
    return outcome
