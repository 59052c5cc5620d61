"""An Azure Kinect's two cameras as a viewer draws them: the depth camera at the origin of
its own 3-D space (OpenCV axes, metres) and the color camera where the calibration puts it.

A depth image logged under the depth camera is then drawn in 3-D where it was seen, and the
color image under the color camera sits in that camera's frustum, so a misregistration
between them shows as a visible offset. The viewer's pinhole has no lens distortion: on a
real device's wide-angle depth lens the image corners are drawn up to a few pixels off.
"""

from __future__ import annotations

import numpy as np

from paintlabel.calibration.model import DeviceCalibration

FRUSTUM_M = 0.15  # how far out the frustums are drawn: visible beside a table 0.7 m away


def log_kinect_cameras(log, root: str, calibration: DeviceCalibration | None,
                       camera_pose=None) -> None:
    """``root/depth`` and ``root/color`` pinholes (the color one posed from the extrinsics).
    ``root`` is the world (z up) where the depth camera's pose is known (``camera_pose``: 4 x 4
    camera -> world, metres: a simulated recording's), else the depth camera's own frame.
    No cameras without a calibration."""
    depth_rotation, depth_position = space_of(log, root, camera_pose)
    if calibration is None:
        return
    log.camera(f"{root}/depth", calibration.depth.intrinsics.camera_matrix(),
               calibration.depth.intrinsics.size, depth_rotation, depth_position,
               frustum_m=FRUSTUM_M)
    if calibration.color is not None:
        rotation, position = color_pose(calibration)
        log.camera(f"{root}/color", calibration.color.intrinsics.camera_matrix(),
                   calibration.color.intrinsics.size, depth_rotation @ rotation,
                   depth_position + depth_rotation @ position, frustum_m=FRUSTUM_M)


def space_of(log, root: str, camera_pose) -> tuple[np.ndarray, np.ndarray]:
    """Declare ``root``'s axes; the depth camera's (rotation, position) in it."""
    if camera_pose is None:
        log.axes(root, "camera")
        return np.eye(3), np.zeros(3)
    pose = np.asarray(camera_pose, float)
    log.axes(root, "z_up")
    return pose[:3, :3], pose[:3, 3]


def eye_over(camera_pose, target_camera: np.ndarray | None = None, scale: float = 1.0
             ) -> tuple[tuple[float, ...], ...]:
    """Where a 3-D view of what the depth camera saw opens: in front of, beside and above the
    point it looks at (``target_camera``, in camera coordinates; default 0.65 m ahead), at
    ``scale`` times the distance that shows a whole 0.6 m table."""
    target = np.array([0.0, 0.0, 0.65]) if target_camera is None else np.asarray(
        target_camera, float)
    if camera_pose is None:  # camera axes: y down, so up is -y
        eye = target + scale * np.array([0.4, -0.3, -0.45])
        return tuple(eye), tuple(target), (0.0, -1.0, 0.0)
    pose = np.asarray(camera_pose, float)
    world = pose[:3, :3] @ target + pose[:3, 3]
    eye = world + scale * np.array([0.3, -0.75, 0.55])
    return tuple(eye), tuple(world), (0.0, 0.0, 1.0)


def color_pose(calibration: DeviceCalibration) -> tuple[np.ndarray, np.ndarray]:
    """(rotation, position in metres) of the color camera in depth-camera coordinates."""
    to_color = calibration.depth_to_color  # p_color = R p_depth + t (mm)
    rotation = to_color.rotation.T
    return rotation, -rotation @ to_color.translation_mm / 1000.0


def depth_points(depth_mm: np.ndarray, camera_matrix: np.ndarray, every: int = 1
                 ) -> tuple[np.ndarray, np.ndarray]:
    """(N x 3 points in metres, their flat pixel indices) of the valid depth pixels on a
    grid of ``every`` pixels, back-projected through the pinhole the viewer draws (so the
    points lie on the viewer's own projection of the depth image)."""
    height, width = depth_mm.shape
    v, u = np.mgrid[0:height:every, 0:width:every]
    z = depth_mm[v, u].astype(np.float64) / 1000.0
    valid = z > 0
    u, v, z = u[valid], v[valid], z[valid]
    fx, fy = camera_matrix[0, 0], camera_matrix[1, 1]
    cx, cy = camera_matrix[0, 2], camera_matrix[1, 2]
    points = np.stack([(u - cx) / fx * z, (v - cy) / fy * z, z], axis=1)
    return points, v * width + u
