"""Parse the ``calibration.json`` attachment of k4arecorder files into a DeviceCalibration.

The format (``CalibrationInformation.Cameras[]``) is the device's factory calibration. We read
only the two cameras; the IMU entries are ignored. Numbers are rounded to float32 as they are
read, because the SDK stores them that way: reproducing its results to 1e-3 px at 4K needs the
same rounding, not better precision.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from paintlabel.errors import CalibrationError

from .model import (
    MODEL_BROWN_CONRADY,
    MODEL_RATIONAL_6KT,
    CameraCalibration,
    DeviceCalibration,
    Extrinsics,
    Intrinsics,
)
from .modes import (
    COLOR_RESOLUTIONS,
    DEPTH_MODES,
    color_sensor_to_4_3,
    normalize_color_resolution,
    normalize_depth_mode,
    scale_to_mode,
)

DEPTH_LOCATION = "CALIBRATION_CameraLocationD0"
COLOR_LOCATION = "CALIBRATION_CameraLocationPV0"
_MODEL_TYPES = {
    "CALIBRATION_LensDistortionModelBrownConrady": MODEL_BROWN_CONRADY,
    "CALIBRATION_LensDistortionModelRational6KT": MODEL_RATIONAL_6KT,
}
# A MetricRadius of (about) zero means the factory fit did not estimate it; the SDK then uses
# 1.7, which corresponds to a field of view of roughly 120 degrees.
_DEFAULT_METRIC_RADIUS = 1.7
_DEPTH_SENSOR_SIZE = (1024, 1024)


class _Reader:
    """Typed access to the JSON tree that names the full key path in every error."""

    def __init__(self, source: str | Path | None):
        self.source = source

    def fail(self, message: str) -> CalibrationError:
        return CalibrationError(message, path=self.source)

    def get(self, obj: dict[str, Any], key: str, where: str) -> Any:
        if not isinstance(obj, dict):
            raise self.fail(f"{where} must be an object, got {type(obj).__name__}")
        if key not in obj:
            raise self.fail(f"missing key {where}.{key}")
        return obj[key]

    def number(self, obj: dict[str, Any], key: str, where: str) -> float:
        value = self.get(obj, key, where)
        # bool is an int in Python but never a valid calibration number
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(f"{where}.{key} must be a number, got {type(value).__name__}")
        if not np.isfinite(value):
            raise self.fail(f"{where}.{key} must be finite, got {value}")
        return float(np.float32(value))

    def numbers(self, obj: dict[str, Any], key: str, where: str, at_least: int) -> list[float]:
        value = self.get(obj, key, where)
        if not isinstance(value, list):
            raise self.fail(f"{where}.{key} must be a list of numbers, got {type(value).__name__}")
        if len(value) < at_least:
            raise self.fail(f"{where}.{key} has {len(value)} values, expected at least {at_least}")
        out = []
        for i, item in enumerate(value):
            if isinstance(item, bool) or not isinstance(item, int | float) or not np.isfinite(item):
                raise self.fail(f"{where}.{key}[{i}] must be a finite number, got {item!r}")
            out.append(float(np.float32(item)))
        return out

    def string(self, obj: dict[str, Any], key: str, where: str) -> str:
        value = self.get(obj, key, where)
        if not isinstance(value, str):
            raise self.fail(f"{where}.{key} must be a string, got {type(value).__name__}")
        return value


def _find_camera(reader: _Reader, cameras: list[Any], location: str) -> tuple[dict, str] | None:
    for i, camera in enumerate(cameras):
        where = f"CalibrationInformation.Cameras[{i}]"
        if not isinstance(camera, dict):
            raise reader.fail(f"{where} must be an object, got {type(camera).__name__}")
        if reader.string(camera, "Location", where) == location:
            return camera, where
    return None


def _read_extrinsics(reader: _Reader, camera: dict, where: str) -> Extrinsics:
    rt = reader.get(camera, "Rt", where)
    rotation = reader.numbers(rt, "Rotation", f"{where}.Rt", 9)
    translation = reader.numbers(rt, "Translation", f"{where}.Rt", 3)
    if len(rotation) != 9 or len(translation) != 3:
        raise reader.fail(f"{where}.Rt must have 9 rotation and 3 translation values")
    # Metres in the file, millimetres everywhere else (depth images are in mm); float32 like
    # the SDK so transformed points agree with it to the last digit it prints.
    translation_mm = np.asarray(translation, dtype=np.float32) * np.float32(1000.0)
    return Extrinsics(np.asarray(rotation).reshape(3, 3), translation_mm.astype(np.float64))


def _read_camera(
    reader: _Reader, camera: dict, where: str, mode_name: str, is_color: bool
) -> CameraCalibration:
    intrinsics = reader.get(camera, "Intrinsics", where)
    iwhere = f"{where}.Intrinsics"
    model_type = reader.string(intrinsics, "ModelType", iwhere)
    if model_type not in _MODEL_TYPES:
        raise reader.fail(
            f"unsupported lens model {iwhere}.ModelType={model_type!r} "
            f"(expected one of {', '.join(_MODEL_TYPES)})"
        )
    if "ModelParameterCount" in intrinsics:
        count = reader.number(intrinsics, "ModelParameterCount", iwhere)
        if count < 14:
            raise reader.fail(f"{iwhere}.ModelParameterCount is {count:g}, expected 14")
    params = reader.numbers(intrinsics, "ModelParameters", iwhere, 14)
    # Stored order: cx, cy, fx, fy, k1..k6, codx, cody, p2, p1 (p2 *before* p1).
    cx, cy, fx, fy, k1, k2, k3, k4, k5, k6, codx, cody, p2, p1 = params[:14]
    if not (fx > 0 and fy > 0):
        raise reader.fail(f"{iwhere}.ModelParameters has non-positive focal lengths ({fx}, {fy})")

    width = reader.number(camera, "SensorWidth", where)
    height = reader.number(camera, "SensorHeight", where)
    metric_radius = reader.number(camera, "MetricRadius", where)
    if metric_radius <= 1e-4:
        metric_radius = float(np.float32(_DEFAULT_METRIC_RADIUS))

    if is_color:
        try:
            cx, cy, fx, fy = color_sensor_to_4_3(cx, cy, fx, fy, int(width), int(height))
        except CalibrationError as exc:
            raise reader.fail(f"{where}: {exc}") from None
        mode = COLOR_RESOLUTIONS[mode_name]
    else:
        if (int(width), int(height)) != _DEPTH_SENSOR_SIZE:
            raise reader.fail(
                f"{where} depth sensor is {int(width)}x{int(height)}, expected 1024x1024"
            )
        mode = DEPTH_MODES[mode_name]
    cx, cy, fx, fy = scale_to_mode(cx, cy, fx, fy, mode, pixelized=True)

    return CameraCalibration(
        intrinsics=Intrinsics(
            width=mode.output_size[0],
            height=mode.output_size[1],
            fx=fx,
            fy=fy,
            cx=cx,
            cy=cy,
            k1=k1,
            k2=k2,
            k3=k3,
            k4=k4,
            k5=k5,
            k6=k6,
            codx=codx,
            cody=cody,
            p1=p1,
            p2=p2,
            metric_radius=metric_radius,
            model=_MODEL_TYPES[model_type],
        ),
        extrinsics_from_depth=_read_extrinsics(reader, camera, where),
    )


def parse_calibration(
    text: str | bytes,
    depth_mode: str,
    color_resolution: str | None,
    source: str | Path | None = None,
) -> DeviceCalibration:
    """Parse calibration.json text for one depth mode and colour resolution.

    ``color_resolution`` may be ``"720P"``, ``"1280x720"``, a ``K4A_COLOR_MODE`` tag value
    (``"MJPG_720P"``) or None/``"OFF"`` for no colour camera (then ``color`` is None).
    ``source`` (a path or name) only decorates error messages.
    """
    reader = _Reader(source)
    if isinstance(text, bytes | bytearray):
        try:
            text = bytes(text).decode("utf-8")
        except UnicodeDecodeError as exc:
            raise reader.fail(f"calibration is not UTF-8 text ({exc.reason})") from None
    if not isinstance(text, str):
        raise reader.fail(f"calibration must be text, got {type(text).__name__}")
    try:
        mode_name = normalize_depth_mode(depth_mode)
        color_name = normalize_color_resolution(color_resolution)
    except CalibrationError as exc:
        raise reader.fail(str(exc)) from None

    # The device stores the JSON NUL-terminated and k4arecorder keeps the NUL; json rejects it.
    try:
        document = json.loads(text.rstrip("\x00 \t\r\n"))
    except json.JSONDecodeError as exc:
        raise reader.fail(
            f"calibration is not valid JSON: {exc.msg} at line {exc.lineno}"
        ) from None
    info = reader.get(document, "CalibrationInformation", "calibration")
    cameras = reader.get(info, "Cameras", "CalibrationInformation")
    if not isinstance(cameras, list):
        raise reader.fail(
            f"CalibrationInformation.Cameras must be a list, got {type(cameras).__name__}"
        )

    found = _find_camera(reader, cameras, DEPTH_LOCATION)
    if found is None:
        raise reader.fail(
            f"no depth camera (Location {DEPTH_LOCATION}) in CalibrationInformation.Cameras"
        )
    depth = _read_camera(reader, *found, mode_name, is_color=False)

    color = None
    if color_name is not None:
        found = _find_camera(reader, cameras, COLOR_LOCATION)
        if found is None:
            raise reader.fail(
                f"no colour camera (Location {COLOR_LOCATION}) in CalibrationInformation.Cameras"
            )
        color = _read_camera(reader, *found, color_name, is_color=True)

    serial = None
    metadata = info.get("Metadata") if isinstance(info, dict) else None
    if isinstance(metadata, dict) and isinstance(metadata.get("SerialId"), str):
        serial = metadata["SerialId"]

    return DeviceCalibration(
        depth_mode=mode_name,
        color_resolution=color_name,
        depth=depth,
        color=color,
        raw=text,
        serial=serial,
    )


def load_calibration(
    path: str | Path, depth_mode: str, color_resolution: str | None
) -> DeviceCalibration:
    """Read and parse a calibration.json file (see :func:`parse_calibration`)."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise CalibrationError(f"cannot read calibration: {exc.strerror}", path=path) from None
    return parse_calibration(data, depth_mode, color_resolution, source=path)
