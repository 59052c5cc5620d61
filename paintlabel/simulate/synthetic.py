"""Small synthetic Azure Kinect recordings, written with paintlabel's own Matroska writer.

A painted square cloth (red corners, yellow outer band, green inner band) drifting and
rippling 0.7 m above a table, seen by the depth camera (NFOV_UNBINNED geometry) and a color
camera. The pictures are drawn in 2-D, not rendered — ``paintlabel simulate`` makes the
physically simulated kind — but the files are real k4arecorder-layout recordings, so they
exercise ``extract`` end to end in the tests and feed ``bench/bench_extract.py`` in
seconds, without MuJoCo. (It lives with the simulate stage: it draws the simulator's paint
and writes a calibration, which the file-format package must not depend on.)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from paintlabel.k4a import modes
from paintlabel.k4a.mkv_writer import K4ARecordingWriter, RecordingLayout


def default_calibration_text() -> str:
    """A made-up but complete Azure Kinect calibration (the SDK's parser accepts it): round
    intrinsics with mild distortion, the color camera 32 mm beside the depth camera and
    tilted 5 degrees, as on the device. Compact JSON, as a recording's attachment holds it."""
    from paintlabel.calibration import Extrinsics
    from paintlabel.calibration.device_json import PinholeLens, device_calibration_json

    tilt = np.deg2rad(5.0)
    rotation = np.array([[1.0, 0.0, 0.0], [0.0, np.cos(tilt), np.sin(tilt)],
                         [0.0, -np.sin(tilt), np.cos(tilt)]])
    depth = PinholeLens(504.0, 504.0, 319.5, 331.5, (0.5, -0.02, 0.0, 0.85, 0.08, -0.01, 0, 0))
    color = PinholeLens(614.4, 614.4, 639.5, 359.5, (0.1, -0.1, 0.05, 0, 0, 0, 0, 0),
                        metric_radius=0.0)
    return device_calibration_json(depth, color, Extrinsics(rotation, np.array([-32.0, -2.0,
                                                                                4.0])))


@dataclass
class SyntheticSpec:
    captures: int = 30
    layout: RecordingLayout = field(default_factory=lambda: RecordingLayout(
        calibration=default_calibration_text()))
    seed: int = 0
    start_us: int = 200_000  # first device timestamp, like a real recording's start offset
    drop_color: tuple[int, ...] = ()  # capture numbers whose color frame is dropped
    drop_depth: tuple[int, ...] = ()


def _painted_cloth(size: int) -> np.ndarray:
    """The paper's paint on a square cloth, as a BGR texture of ``size`` pixels (the same
    paint the simulator uses)."""
    from sim_robot.paint import Paint, paint_classes, paint_texture

    paint = Paint()
    classes = paint_classes(0.305, paint, size)
    return np.ascontiguousarray(paint_texture(classes, paint, (235, 235, 235))[:, :, ::-1])


def _frame(index: int, rng: np.random.Generator, color_size: tuple[int, int],
           depth_size: tuple[int, int], texture: np.ndarray):
    width, height = depth_size
    t = index / 30.0
    center = np.array([width / 2 + 40 * np.sin(0.4 * t), height / 2 + 25 * np.cos(0.3 * t)])
    side = 0.305 * 500  # cloth side in depth pixels at 0.7 m (f ~ 500 px)
    angle = 0.2 * np.sin(0.25 * t)
    rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * side / 2 @ rotation.T + center

    depth = np.full((height, width), 700.0, np.float32)
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float32)
    mask = np.zeros((height, width), np.uint8)
    cv2.fillConvexPoly(mask, np.round(corners).astype(np.int32), 1)
    ripple = 12 * np.sin(xx / 23 + 2 * t) * np.cos(yy / 31 - t)
    depth = np.where(mask > 0, 695 - np.abs(ripple), depth)
    depth += rng.normal(0, 1.2, depth.shape)
    depth[rng.random(depth.shape) < 0.01] = 0
    depth_image = np.clip(depth, 0, 65535).astype(np.uint16)
    ir_image = np.clip(2000 - depth * 2 + rng.normal(0, 30, depth.shape), 0,
                       65535).astype(np.uint16)

    color_width, color_height = color_size
    scale = np.array([color_width / width, color_height / height])
    target = (corners * scale).astype(np.float32)
    source = np.array([[0, 0], [texture.shape[1], 0], [texture.shape[1], texture.shape[0]],
                       [0, texture.shape[0]]], np.float32)
    warp = cv2.getPerspectiveTransform(source, target)
    background = np.full((color_height, color_width, 3), (35, 32, 30), np.uint8)
    color = cv2.warpPerspective(texture, warp, (color_width, color_height), dst=background,
                                borderMode=cv2.BORDER_TRANSPARENT)
    shade = (0.9 + 0.1 * np.sin(0.5 * t)) * np.ones(1, np.float32)
    color = np.clip(color * shade, 0, 255).astype(np.uint8)
    return color, depth_image, ir_image


def write_synthetic_recording(path: str | Path, spec: SyntheticSpec | None = None) -> Path:
    """Write a synthetic recording; same spec, same bytes."""
    spec = spec or SyntheticSpec()
    layout = spec.layout
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(spec.seed)
    color_size = modes.COLOR_RESOLUTIONS[layout.color_resolution].output_size
    depth_size = modes.DEPTH_MODES[layout.depth_mode or "NFOV_UNBINNED"].output_size
    texture = _painted_cloth(512)
    period_us = 1_000_000 // layout.fps
    with K4ARecordingWriter(path, layout) as writer:
        for index in range(spec.captures):
            color, depth, ir = _frame(index, rng, color_size, depth_size, texture)
            has_depth = layout.depth_mode not in (None, "PASSIVE_IR")
            timestamp_us = spec.start_us + index * period_us
            # the IMU runs at ~1.6 kHz on the device; a few samples per frame is plenty here
            imu = [(timestamp_us + k * period_us // 4, (0.0, 0.0, -9.81), (0.001, 0.0, 0.0))
                   for k in range(4)] if writer.has_track("imu") else []
            writer.write_capture(
                timestamp_us, imu=imu,
                color=None if layout.color_format is None or index in spec.drop_color else color,
                depth=depth if has_depth and index not in spec.drop_depth else None,
                ir=ir if writer.has_track("ir") and index not in spec.drop_depth else None,
            )
    return path
