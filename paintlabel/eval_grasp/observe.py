"""What a grasp method sees in an attempt: the dropped cloth through the simulated Kinect.

The same sensor model as ``paintlabel simulate`` (sim_robot.sensor: depth noise, edge
invalidation, dropout; the color camera's MJPG), and the same path to the depth camera's pixel
frame as ``paintlabel label`` (the registration of paintlabel.calibration with the rig's own
calibration.json), so the segmenter sees what it was trained on and the color baselines see
what they would on a recording. The oracle's maps are the simulator's ground truth of the
paper's regions on the unpainted cloth.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np

from paintlabel.grasp.inputs import Camera, Observation


@dataclass
class Seen:
    """One attempt's images (depth camera's pixel frame) and what the camera knows."""

    depth_mm: np.ndarray  # (576, 640) uint16, 0 = no return
    color: np.ndarray  # (576, 640, 3) uint8 RGB, registered to depth (0 where unseen)
    truth: np.ndarray  # (576, 640, 3) uint8 0/255: corner, outer edge, inner edge
    camera: Camera

    def observation(self, maps: np.ndarray | None = None) -> Observation:
        """The Observation a method runs on; ``maps`` (3, H, W) corner/outer/inner from a
        segmenter (None: no maps — the baselines need none)."""
        corner, outer, inner = (None, None, None) if maps is None else maps
        return Observation(depth_mm=self.depth_mm, color=self.color, corner=corner,
                           outer=outer, inner=inner, camera=self.camera)

    def oracle_maps(self) -> np.ndarray:
        return np.moveaxis(self.truth, 2, 0)


@lru_cache(maxsize=4)
def _rig_calibration(rig):
    from paintlabel.calibration import parse_calibration

    return parse_calibration(rig.calibration_json(), "NFOV_UNBINNED", "720P", "simulated rig")


@lru_cache(maxsize=4)
def rig_camera(rig) -> Camera:
    """The rig's depth camera, posed in the world, with its exact pixel rays."""
    from paintlabel.calibration import pixel_rays
    from paintlabel.simulate.stage import depth_camera_pose

    intrinsics = _rig_calibration(rig).depth.intrinsics
    K = np.array([[intrinsics.fx, 0, intrinsics.cx], [0, intrinsics.fy, intrinsics.cy],
                  [0, 0, 1]])
    x, y, _ = pixel_rays(intrinsics)
    return Camera(K=K, ray_table=(x, y), camera_to_world=depth_camera_pose(rig))


def see(world, seed: list[int]) -> Seen:
    """Render the world's current state through the rig and add the sensor's effects (noise
    drawn from ``seed``)."""
    from paintlabel.calibration import register_color_to_depth
    from sim_robot.sensor import kinect_color_jpeg, kinect_depth

    rendered = world.render()
    rng = np.random.default_rng(seed)
    depth = kinect_depth(rendered.depth_m, rng)
    jpeg = kinect_color_jpeg(rendered.color_rgb, rng)
    color = cv2.cvtColor(cv2.imdecode(np.frombuffer(jpeg, np.uint8), cv2.IMREAD_COLOR),
                         cv2.COLOR_BGR2RGB)
    rig = world.config.rig
    registered, _ = register_color_to_depth(color, depth, _rig_calibration(rig))
    return Seen(depth, registered, rendered.mask, rig_camera(rig))
