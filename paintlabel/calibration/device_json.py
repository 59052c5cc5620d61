"""Write a ``calibration.json`` in the Azure Kinect's own format, from mode intrinsics.

The simulator (and paintlabel's synthetic recordings) know their cameras in pixels of one
output mode — NFOV_UNBINNED depth, 720P color. The device format stores each camera once,
normalised by its (4:3) sensor, with (0, 0) at the corner of the top-left pixel; this module
inverts the SDK's per-mode rule (``modes.scale_to_mode``) so that ``parse_calibration`` of
the result gives back the same intrinsics (to float32 precision). IMU entries are written
too, because the SDK's parser refuses a calibration without them.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from paintlabel.k4a.modes import COLOR_RESOLUTIONS, DEPTH_MODES, ModeInfo

from .model import Extrinsics

DEPTH_SENSOR = (1024, 1024)
COLOR_SENSOR = (4096, 3072)


@dataclass(frozen=True)
class PinholeLens:
    """A camera in one output mode, in pixels (centre-of-pixel convention), with optional
    Brown-Conrady distortion [k1..k6, p1, p2]."""

    fx: float
    fy: float
    cx: float
    cy: float
    distortion: tuple[float, ...] = (0.0,) * 8  # k1, k2, k3, k4, k5, k6, p1, p2
    metric_radius: float = 1.74


def _normalised(lens: PinholeLens, mode: ModeInfo) -> list[float]:
    """The 14 ModelParameters (cx, cy, fx, fy, k1..k6, codx, cody, p2, p1) for ``lens``."""
    width, height = mode.binned_size
    ox, oy = mode.crop_offset
    k1, k2, k3, k4, k5, k6, p1, p2 = lens.distortion
    return [(lens.cx + 0.5 + ox) / width, (lens.cy + 0.5 + oy) / height,
            lens.fx / width, lens.fy / height, k1, k2, k3, k4, k5, k6, 0.0, 0.0, p2, p1]


def _camera(location: str, purpose: str, parameters: list[float], rt: Extrinsics,
            sensor: tuple[int, int], metric_radius: float) -> dict:
    return {
        "Intrinsics": {"ModelParameterCount": 14,
                       "ModelParameters": [float(v) for v in parameters],
                       "ModelType": "CALIBRATION_LensDistortionModelBrownConrady"},
        "Location": location, "Purpose": purpose, "MetricRadius": float(metric_radius),
        "Rt": {"Rotation": [float(v) for v in np.asarray(rt.rotation).ravel()],
               "Translation": [float(v) / 1000.0 for v in np.asarray(rt.translation_mm)]},
        "SensorHeight": sensor[1], "SensorWidth": sensor[0],
        "Shutter": "CALIBRATION_ShutterTypeUndefined",
        "ThermalAdjustmentParams": {"Params": [0.0] * 12},
    }


def _inertial(sensor_type: str, translation: list[float]) -> dict:
    identity_model = [v for i in range(9) for v in (1.0 if i in (0, 4, 8) else 0.0, 0, 0, 0)]
    return {
        "BiasTemperatureModel": [0.0] * 12, "BiasUncertainty": [1e-4] * 3,
        "Id": "CALIBRATION_InertialSensorId_LSM6DSM",
        "MixingMatrixTemperatureModel": identity_model,
        "ModelTypeMask": 16, "Noise": [1e-3] * 3 + [0.0] * 3,
        "Rt": {"Rotation": [0, 0.1, -1, -1, 0, 0, 0, 1, 0.1], "Translation": translation},
        "SecondOrderScaling": [0.0] * 9, "SensorType": sensor_type,
        "TemperatureBounds": [5, 60], "TemperatureC": 0,
    }


def device_calibration_json(depth: PinholeLens, color: PinholeLens,
                            depth_to_color: Extrinsics, serial: str = "000000000000",
                            depth_mode: str = "NFOV_UNBINNED",
                            color_resolution: str = "720P") -> str:
    """Compact calibration.json text (as a recording's attachment holds it)."""
    document = {"CalibrationInformation": {
        "Cameras": [
            _camera("CALIBRATION_CameraLocationD0", "CALIBRATION_CameraPurposeDepth",
                    _normalised(depth, DEPTH_MODES[depth_mode]), Extrinsics.identity(),
                    DEPTH_SENSOR, depth.metric_radius),
            _camera("CALIBRATION_CameraLocationPV0", "CALIBRATION_CameraPurposePhotoVideo",
                    _normalised(color, COLOR_RESOLUTIONS[color_resolution]), depth_to_color,
                    COLOR_SENSOR, color.metric_radius),
        ],
        "InertialSensors": [_inertial("CALIBRATION_InertialSensorType_Gyro", [0, 0, 0]),
                            _inertial("CALIBRATION_InertialSensorType_Accelerometer",
                                      [-0.05, 0.0035, 0.0013])],
        "Metadata": {"SerialId": serial, "DeviceName": "paintlabel-synthetic",
                     "Version": {"Major": 1, "Minor": 2}},
    }}
    return json.dumps(document, separators=(",", ":"))
