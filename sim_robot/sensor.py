"""What an Azure Kinect adds to a perfect rendering: noise, quantisation, holes, JPEG.

Depth: millimetre integers; Gaussian noise whose sigma grows with the square of the depth
(1.5 mm at 0.7 m, about what the NFOV mode shows on a matte surface); no return (0) where the
surface jumps by more than ``edge_jump_mm`` between neighbouring pixels — the time-of-flight
camera's mixed pixels at depth discontinuities, which it invalidates; and a sparse random
dropout. Color: a little sensor noise before the camera's own MJPG compression. IR: a
brightness falling off with distance, brighter on the cloth than on the dark table.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class SensorModel:
    depth_sigma_mm_at_0_7m: float = 1.5
    edge_jump_mm: float = 12.0
    dropout: float = 0.002
    color_noise: float = 1.5
    jpeg_quality: int = 90


def kinect_depth(depth_m: np.ndarray, rng: np.random.Generator,
                 model: SensorModel = SensorModel()) -> np.ndarray:
    """uint16 millimetres, 0 = invalid, from a metric z-buffer (0 = no surface)."""
    depth_mm = depth_m.astype(np.float32) * 1000.0
    valid = depth_mm > 0
    sigma = model.depth_sigma_mm_at_0_7m * (depth_mm / 700.0) ** 2
    noisy = depth_mm + rng.standard_normal(depth_mm.shape, dtype=np.float32) * sigma
    kernel = np.ones((3, 3), np.uint8)
    jump = cv2.dilate(depth_mm, kernel) - cv2.erode(depth_mm, kernel)
    valid &= jump <= model.edge_jump_mm
    valid &= rng.random(depth_mm.shape, dtype=np.float32) >= model.dropout
    out = np.where(valid, np.rint(noisy), 0.0)
    return np.clip(out, 0, 65535).astype(np.uint16)


def kinect_ir(depth_m: np.ndarray, visible: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A plausible active-IR image (uint16), for recordings that want an IR track."""
    depth = np.maximum(depth_m.astype(np.float32), 0.2)
    albedo = np.where(visible > 0, 1.0, 0.25).astype(np.float32)
    ir = 600.0 * albedo * (0.7 / depth) ** 2
    ir += rng.standard_normal(ir.shape, dtype=np.float32) * 8.0
    return np.clip(np.where(depth_m > 0, ir, 0.0), 0, 65535).astype(np.uint16)


def kinect_color_jpeg(color_rgb: np.ndarray, rng: np.random.Generator,
                      model: SensorModel = SensorModel()) -> bytes:
    """The MJPG frame the color camera would send for a rendered RGB image."""
    # +-2 levels of uniform noise (sigma ~1.4): a normal draw over 2.8 M values costs 4x more
    spread = max(int(round(model.color_noise * 1.4)), 1)
    noise = rng.integers(-spread, spread + 1, color_rgb.shape, dtype=np.int16)
    bgr = np.clip(color_rgb[:, :, ::-1] + noise, 0, 255).astype(np.uint8)
    # the Kinect's MJPG is YCbCr 4:2:2 (chroma at half width, full height), not OpenCV's
    # default 4:2:0: it decides how far paint colors bleed across region borders
    ok, jpeg = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, model.jpeg_quality,
                                          cv2.IMWRITE_JPEG_SAMPLING_FACTOR,
                                          cv2.IMWRITE_JPEG_SAMPLING_FACTOR_422])
    if not ok:
        raise RuntimeError("JPEG encoding failed")
    return jpeg.tobytes()
