"""What extract shows in Rerun: each capture's color and depth image under its own camera,
on the ``capture`` and ``device_time`` timelines.

Entities (metres; the world, z up, where the recording carries the depth camera's pose, as a
simulated one does; else the depth camera's own frame)::

    world/depth, world/color                  pinholes from the recording's calibration
    world/depth/image, world/color/image      the images, each in its own pixel space

The layout: color and depth in separate 2-D views (they are different sizes and cameras:
drawn in one view, the depth lands half-transparent over a corner of the color image) and a
3-D view where the depth is back-projected and both frustums are drawn.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from paintlabel.calibration.model import DeviceCalibration
from paintlabel.rerun.cameras import eye_over, log_kinect_cameras
from paintlabel.rerun.layout import Layout, View, column, row, table_depth_range
from paintlabel.rerun.log import CAPTURE_TIMELINE, RerunLog

COLOR = "world/color/image"
DEPTH = "world/depth/image"


def frames_layout(camera_pose=None) -> Layout:
    images = column(View("2d", "color camera", "world/color"),
                    View("2d", "depth camera", "world/depth"))
    # beside what the depth camera saw, looking at it obliquely, so depth relief shows
    scene = View("3d", "cameras and depth", "world", eye=eye_over(camera_pose))
    return Layout(row(images, scene, shares=(1.0, 1.0)), CAPTURE_TIMELINE)


class FramesRerun:
    """One recording's captures; ``capture`` takes the frames/2 row's encoded color."""

    def __init__(self, path: Path, name: str, calibration: DeviceCalibration | None,
                 camera_pose=None):
        self.log = RerunLog(path, application_id="paintlabel-extract",
                            recording_id=f"extract-{name}")
        self.log.layout(frames_layout(camera_pose))
        log_kinect_cameras(self.log, "world", calibration, camera_pose)
        self.depth_range: tuple[float, float] | None = None

    def capture(self, capture_index: int, timestamp_us: int | None, color: bytes | None,
                color_media: str, depth_mm: np.ndarray | None) -> None:
        log = self.log
        log.set_capture(capture_index, timestamp_us)
        if color is not None:
            log.encoded_image(COLOR, color, color_media)
        if depth_mm is not None:
            if self.depth_range is None:  # fixed from the first depth: a steady grayscale
                self.depth_range = table_depth_range(depth_mm)
            log.depth_image(DEPTH, depth_mm, self.depth_range)

    def close(self) -> None:
        self.log.close()
