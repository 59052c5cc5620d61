"""Shared test inputs for the calibration tests (no pytest import: the SDK-oracle script
``make_sdk_reference.py`` runs in another virtual environment and imports this too)."""

from __future__ import annotations

import json
from pathlib import Path

# A real Azure Kinect's factory calibration, kept in the repository (tests/fixtures/k4a/README.md)
REAL_CALIBRATION = Path(__file__).parents[1] / "fixtures" / "k4a" / "calibration.json"
SDK_REFERENCE = Path(__file__).parent / "data" / "sdk_reference.json"


def _camera(params, location, purpose, metric_radius, rotation, translation, width, height):
    return {
        "Intrinsics": {
            "ModelParameterCount": 14,
            "ModelParameters": params,
            "ModelType": "CALIBRATION_LensDistortionModelBrownConrady",
        },
        "Location": location,
        "Purpose": purpose,
        "MetricRadius": metric_radius,
        "Rt": {"Rotation": rotation, "Translation": translation},
        "SensorHeight": height,
        "SensorWidth": width,
        "Shutter": "CALIBRATION_ShutterTypeUndefined",
        "ThermalAdjustmentParams": {"Params": [0] * 12},
    }


def _imu(sensor_type, mask):
    identity = [1, 0, 0, 0, 1, 0, 0, 0, 1]
    mixing = [0.0] * 36
    mixing[0] = mixing[16] = mixing[32] = 1.0
    return {
        "BiasTemperatureModel": [0] * 12,
        "BiasUncertainty": [1e-4] * 3,
        "Id": "CALIBRATION_InertialSensorId_LSM6DSM",
        "MixingMatrixTemperatureModel": mixing,
        "ModelTypeMask": mask,
        "Noise": [0] * 6,
        "Rt": {"Rotation": identity, "Translation": [0, 0, 0]},
        "SecondOrderScaling": [0] * 9,
        "SensorType": sensor_type,
        "TemperatureBounds": [5, 60],
        "TemperatureC": 0,
    }


# The camera part of the calibration in the Azure Kinect SDK's unit tests
# (tests/UnitTests/utcommon/inc/ut_calibration_data.h). Its colour camera is a *legacy 16:9*
# calibration (3840x2160), so it also exercises the 16:9 -> 4:3 conversion. The IMU entries
# are placeholders (the SDK insists on them; paintlabel ignores them).
SDK_UT_CALIBRATION = json.dumps(
    {
        "CalibrationInformation": {
            "Cameras": [
                _camera(
                    [
                        0.50218582153320313,
                        0.50179535150527954,
                        0.49281969666481018,
                        0.49292713403701782,
                        0.58251643180847168,
                        0.0061361165717244148,
                        -0.0013186802389100194,
                        0.92561346292495728,
                        0.12568977475166321,
                        -0.0065302476286888123,
                        0,
                        0,
                        -0.000020833556845900603,
                        -0.00012877916742581874,
                    ],
                    "CALIBRATION_CameraLocationD0",
                    "CALIBRATION_CameraPurposeDepth",
                    1.737323045730591,
                    [1, 0, 0, 0, 1, 0, 0, 0, 1],
                    [0, 0, 0],
                    1024,
                    1024,
                ),
                _camera(
                    [
                        0.49626153707504272,
                        0.50453948974609375,
                        0.48109495639801025,
                        0.85502892732620239,
                        -1.05756676197052,
                        -1.3993426561355591,
                        1.7508856058120728,
                        -1.1485179662704468,
                        -1.1924415826797485,
                        1.6220585107803345,
                        0,
                        0,
                        -0.000012259531104064081,
                        0.00069101608823984861,
                    ],
                    "CALIBRATION_CameraLocationPV0",
                    "CALIBRATION_CameraPurposePhotoVideo",
                    0.65614030566253234,
                    [
                        0.99999475479125977,
                        0.000089527980890125036,
                        -0.0032330064568668604,
                        0.0001289974752580747,
                        0.99771732091903687,
                        0.0675286054611206,
                        0.00323167210444808,
                        -0.067528672516345978,
                        0.99771207571029663,
                    ],
                    [-0.031942266970872879, -0.0024762286338955164, 0.0036488529294729233],
                    3840,
                    2160,
                ),
            ],
            "InertialSensors": [
                _imu("CALIBRATION_InertialSensorType_Gyro", 16),
                _imu("CALIBRATION_InertialSensorType_Accelerometer", 56),
            ],
            "Metadata": {"SerialId": "000019484312"},
        }
    }
)


def as_rational_6kt(text: str) -> str:
    """A Rational6KT variant of a calibration, for the early-device lens model.

    Both cameras get a non-zero centre of distortion and tangential terms 20x larger, so the
    differences from Brown-Conrady (codx/cody, no factor 2 on cross terms) are visible.
    """
    document = json.loads(text)
    for i, camera in enumerate(document["CalibrationInformation"]["Cameras"]):
        intrinsics = camera["Intrinsics"]
        intrinsics["ModelType"] = "CALIBRATION_LensDistortionModelRational6KT"
        params = intrinsics["ModelParameters"]
        params[10] = 0.004 if i == 0 else -0.003  # codx
        params[11] = -0.002 if i == 0 else 0.005  # cody
        params[12] *= 20.0  # p2
        params[13] *= 20.0  # p1
    return json.dumps(document)


def opencv_undistort(pixels, camera_matrix, dist_coeffs):
    """Normalised coordinates of (N, 2) pixels by OpenCV: an independent lens-model inverse.

    ``cv2.undistortPoints`` runs a fixed 5 iterations by default (pixels of error towards the
    corners), so we pass a convergence criterion; OpenCV 5 takes it as a keyword of
    ``undistortPoints``, OpenCV 4 only through ``undistortPointsIter``.
    """
    import cv2
    import numpy as np

    src = np.asarray(pixels, dtype=np.float64).reshape(-1, 1, 2)
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 50, 1e-12)
    if hasattr(cv2, "undistortPointsIter"):  # OpenCV 4.x
        out = cv2.undistortPointsIter(src, camera_matrix, dist_coeffs, None, None, criteria)
    else:  # OpenCV 5.x
        out = cv2.undistortPoints(src, camera_matrix, dist_coeffs, criteria=criteria)
    return out.reshape(-1, 2)
