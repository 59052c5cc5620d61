"""A sliding pinch grasp as arrays (:class:`SlideGrasp`) and how the arm executes it
(:class:`ExecutionSettings`, with the two modes ``FRICTION`` and ``ATTACHED``; see
:mod:`sim_robot.grasp_execution`). Importing it does not load MuJoCo."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["ATTACHED", "BEFORE_EDGE_M", "FINGER_GAP_M", "FRICTION", "PAST_EDGE_M",
           "PREGRASP_HEIGHT_M", "SLIDE_TILT_DEG", "ExecutionSettings", "SlideGrasp"]

# The pre-grasp clearance: how far above the grasp the tool centre point stops before the
# straight descent. The grasp poses' top-down ``pregrasp`` (paintlabel.grasp.poses) and the
# executor's default approach (a free move from the park pose) both use it. The evaluation
# descends from 4 cm instead (paintlabel.eval_grasp.config.ExecutionConfig): it places the arm
# there, so no free move has to clear the cloth on the way.
PREGRASP_HEIGHT_M = 0.10
# The slide's geometry, the paper's (Qian et al. 2020, Sec. IV-C): the open fingertips 4 cm
# apart, tilted 45 deg from vertical, starting 2 cm before the edge point and sliding to 4 cm
# past it. The grasp poses (paintlabel.grasp.poses), hand-placed grasps and the executor all
# read these.
FINGER_GAP_M = 0.04
SLIDE_TILT_DEG = 45.0
BEFORE_EDGE_M = 0.02
PAST_EDGE_M = 0.04


@dataclass(frozen=True)
class SlideGrasp:
    """The poses of one sliding grasp, world frame (metres)."""

    pre_slide: np.ndarray  # 4 x 4 TCP pose: lower fingertip before the edge
    post_slide: np.ndarray  # 4 x 4 TCP pose at the end of the slide
    tilt_rad: float  # approach tilt from vertical (informative: the rotations carry it)
    finger_gap_m: float = FINGER_GAP_M  # pad distance during the slide

    @classmethod
    def toward(cls, point: np.ndarray, direction: np.ndarray,
               tilt_rad: float = math.radians(SLIDE_TILT_DEG),
               finger_gap_m: float = FINGER_GAP_M, before_m: float = BEFORE_EDGE_M,
               past_m: float = PAST_EDGE_M) -> SlideGrasp:
        """A hand-placed grasp in the grasp poses' convention: the lower fingertip at
        ``point`` (on the cloth's edge), sliding along the horizontal ``direction``."""
        direction = np.array([direction[0], direction[1], 0.0], float)
        direction /= np.linalg.norm(direction)
        down = np.array([0.0, 0.0, -1.0])
        top_down = np.column_stack([direction, np.cross(down, direction), down])
        c, s = math.cos(tilt_rad), math.sin(tilt_rad)
        rotation = top_down @ np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
        tcp = np.asarray(point, float) + 0.5 * finger_gap_m * rotation[:, 0]
        poses = []
        for offset in (-before_m, past_m):
            pose = np.eye(4)
            pose[:3, :3], pose[:3, 3] = rotation, tcp + offset * direction
            poses.append(pose)
        return cls(poses[0], poses[1], tilt_rad, finger_gap_m)


@dataclass(frozen=True)
class ExecutionSettings:
    mode: str = "friction"  # or "attached" (see ATTACHED)
    approach_height_m: float = PREGRASP_HEIGHT_M  # above the pre-slide pose, before descending
    # the lower fingertip's lowest point (its nose's bottom face) above the table top: well
    # below the centres of the cloth's vertices (a radius, 1 mm, up), so the cloth's edge meets
    # the nose's ramp, never its leading edge head-on (sim_robot/robots/sawyer/README.md)
    tip_clearance_m: float = 0.0003
    table_z_m: float = 0.0
    speed_fraction: float = 0.5  # of the URDF joint speed limits, for free moves
    descend_speed_m_s: float = 0.05
    slide_speed_m_s: float = 0.03
    lift_speed_m_s: float = 0.10
    lift_m: float = 0.30
    close_speed_m_s: float = 0.02  # pad distance per second while closing onto the cloth
    # ... and before both pads touch it: a gripper closes fast through air and slows down on
    # contact (the WSG-32 grasps at up to 0.42 m/s); the last millimetres onto the cloth are
    # closed at close_speed_m_s as before. From the 4 cm opening onto one layer of cloth this
    # is 0.4 s of closing instead of 1.8 s. None: close_speed_m_s all the way
    free_close_speed_m_s: float | None = 0.1
    contact_force_n: float = 0.2  # cloth on each pad's inner face: stop closing there,
    pinch_opening_m: float = 0.008  # once the pads are this close (a ridge pushes back early)
    # then squeeze with this constant force (None: hold the servo target where it stopped);
    # 1 N: below the WSG-32's 5 N minimum, as 30 g of cloth needs a fraction of a newton
    hold_force_n: float | None = 1.0
    grip_force_n: float = 5.0  # the servo's force limit (the WSG-32's lowest)
    hold_s: float = 1.0  # held still after the lift, before judging
    grasp_timestep_s: float | None = 0.001  # a finer step from closing to the end (None: 4 ms)
    start_from_park: bool = True  # False: start above the pre-slide pose (fast tests)
    record_dir: Path | None = None  # side-view PNG per phase
    waypoint_m: float = 0.005  # Cartesian segments: IK every 5 mm
    track_tolerance_m: float = 0.005  # TCP this far off the plan: the arm is blocked
    # hard, stiff, prioritised pad contacts and elliptic cones from the close on: with the
    # model's soft pads the 0.2 g vertices are pushed through a closing pad
    stiff_pads: bool = True
    settle_s: float = 0.3  # held still at the end of each move, before the next one
    observe_every_s: float = 0.1  # how often execute_grasp's observer is called


# the physical pinch (the default; 9/10 in sim_robot/README.md): stiff pads at a 1 ms step from
# the close on, a constant 1 N squeeze once both pads press the cloth
FRICTION = ExecutionSettings()
# the SoftGym-style fallback at the scene's 4 ms step (also 9/10, about 3 times cheaper)
ATTACHED = ExecutionSettings(mode="attached", grasp_timestep_s=None, hold_force_n=None)
