"""From a grasp pixel to the sliding pinch grasp's poses in the world (docs/algorithm.md).

Conventions (world z up). Every pose is a 4 x 4 matrix of the gripper's tool centre point
(TCP: the midpoint between the fingertips) with the gripper frame's axes as columns:
z = approach (out of the palm, through the fingertips), x = the line from one fingertip to
the other, y = z × x.

* ``pregrasp`` — top-down (z pointing straight down), x along the slide direction: the
  top-down frame rotated about world z by the grasp angle; TCP ``approach_height`` above
  the grasp point.
* ``tilted`` — ``pregrasp`` turned by ``tilt`` about its own y axis (horizontal, across the
  slide), so the approach leans forward and one fingertip sits lower and behind the other;
  the TCP is raised by half the finger gap times sin(tilt) — the z offset that puts that
  lower fingertip, not the TCP, at the grasp point, on the table under the cloth's edge.
* ``pre_slide`` / ``post_slide`` — ``tilted`` moved 2 cm back / 4 cm forward along the
  slide direction: the lower fingertip slides under the cloth from 2 cm before the edge to
  4 cm past it, then the gripper closes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from paintlabel.grasp.inputs import Camera
from paintlabel.grasp.record import Grasp, GraspPoses
from sim_robot.grasp_settings import (
    BEFORE_EDGE_M,
    FINGER_GAP_M,
    PAST_EDGE_M,
    PREGRASP_HEIGHT_M,
    SLIDE_TILT_DEG,
)


@dataclass(frozen=True)
class SlideSettings:
    finger_gap_m: float = FINGER_GAP_M  # fingertip distance before closing
    tilt_deg: float = SLIDE_TILT_DEG
    approach_height_m: float = PREGRASP_HEIGHT_M  # the pregrasp pose's TCP above the point
    before_m: float = BEFORE_EDGE_M
    past_m: float = PAST_EDGE_M


def _pose(rotation: np.ndarray, position: np.ndarray) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3] = rotation
    pose[:3, 3] = position
    return pose


def depth_at(depth_m: np.ndarray, row: int, col: int, window: int = 2) -> float | None:
    """Depth (m) at a pixel, or the median of the valid depths within ``window`` pixels
    (the Kinect has no return exactly at many edges); None if there is none."""
    value = float(depth_m[row, col])
    if math.isfinite(value) and value > 0:
        return value
    patch = depth_m[max(row - window, 0):row + window + 1, max(col - window, 0):col + window + 1]
    valid = patch[np.isfinite(patch) & (patch > 0)]
    return float(np.median(valid)) if valid.size else None


def slide_direction(camera: Camera, row: int, col: int, alpha: float,
                    point_world: np.ndarray) -> np.ndarray | None:
    """The image direction alpha at the pixel, as a horizontal unit vector in the world: the
    point one pixel further along alpha, where its ray meets the horizontal plane through
    the grasp point."""
    pose = np.asarray(camera.camera_to_world, np.float64)
    K = np.asarray(camera.K, np.float64)
    u = col + math.cos(alpha)
    v = row + math.sin(alpha)
    ray = pose[:3, :3] @ np.array([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], 1.0])
    origin = pose[:3, 3]
    if abs(ray[2]) < 1e-9:
        return None
    along = (point_world[2] - origin[2]) / ray[2]
    step = origin + along * ray - point_world
    step[2] = 0.0
    length = np.linalg.norm(step)
    return None if length == 0 else step / length


def grasp_poses(grasp: Grasp, depth_m: np.ndarray, camera: Camera,
                settings: SlideSettings = SlideSettings()) -> GraspPoses | str:
    """The poses of a found grasp, or the reason there are none (a string)."""
    if camera is None or camera.camera_to_world is None:
        return "no camera pose: cannot place the grasp in the world"
    depth = depth_at(depth_m, grasp.v, grasp.u)
    if depth is None:
        return "no valid depth at the grasp pixel"
    pose = np.asarray(camera.camera_to_world, np.float64)
    point = pose[:3, :3] @ camera.back_project(grasp.v, grasp.u, depth)[0] + pose[:3, 3]
    direction = slide_direction(camera, grasp.v, grasp.u, grasp.alpha, point)
    if direction is None:
        return "the camera looks along the table: no slide direction"
    theta = math.atan2(direction[1], direction[0])
    # top-down: x along the slide, z straight down, y = z x x
    x_axis = np.array([math.cos(theta), math.sin(theta), 0.0])
    z_axis = np.array([0.0, 0.0, -1.0])
    top_down = np.column_stack([x_axis, np.cross(z_axis, x_axis), z_axis])
    tilt = math.radians(settings.tilt_deg)
    about_y = np.array([[math.cos(tilt), 0.0, math.sin(tilt)], [0.0, 1.0, 0.0],
                        [-math.sin(tilt), 0.0, math.cos(tilt)]])
    tilted = top_down @ about_y
    # the lower fingertip is half the gap from the TCP along -x of the tilted frame
    to_tcp = 0.5 * settings.finger_gap_m * tilted[:, 0]
    return GraspPoses(
        point=point, direction=direction,
        pregrasp=_pose(top_down, point + np.array([0.0, 0.0, settings.approach_height_m])),
        tilted=_pose(tilted, point + to_tcp),
        pre_slide=_pose(tilted, point - settings.before_m * direction + to_tcp),
        post_slide=_pose(tilted, point + settings.past_m * direction + to_tcp),
    )


def with_poses(grasp: Grasp, depth_m: np.ndarray | None, camera: Camera | None,
               settings: SlideSettings = SlideSettings()) -> Grasp:
    """``grasp`` with its poses when depth and a posed camera are given; a grasp whose
    pixel has no depth becomes "no grasp" (a robot cannot reach it)."""
    if not grasp.found or depth_m is None or camera is None or camera.camera_to_world is None:
        return grasp
    poses = grasp_poses(grasp, depth_m, camera, settings)
    if isinstance(poses, str):
        return Grasp.none(grasp.method, poses)
    return replace(grasp, poses=poses)
