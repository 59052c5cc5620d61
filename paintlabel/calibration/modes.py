"""Camera modes and the SDK's rule for turning a factory calibration into per-mode intrinsics.

The factory calibration describes each sensor once, normalised by the sensor size, with (0, 0)
at the corner of the top-left pixel. Every output mode is a (possibly binned) crop of the
sensor, so its intrinsics are: scale by the binned sensor size, subtract the crop offset, then
move the origin to the centre of the top-left pixel (-0.5). The SDK does this in float32; we do
the same so our numbers match its numbers bit for bit rather than to 1e-7.
"""

from __future__ import annotations

import re

import numpy as np

from paintlabel.errors import CalibrationError
from paintlabel.k4a.modes import COLOR_RESOLUTIONS, DEPTH_MODES, ModeInfo

__all__ = ["COLOR_RESOLUTIONS", "DEPTH_MODES", "ModeInfo"]  # the tables live in k4a.modes


# Early devices were calibrated on a 16:9 (4096x2304) view of the colour sensor. The SDK first
# re-expresses such a calibration on the full 4:3 sensor, still normalised: the 2304 rows sit
# 384 rows below the top of the 3072-row sensor.
LEGACY_16_9_TO_4_3 = ModeInfo((4096, 2304), (0, -384), (4096, 3072))

_SIZE_TO_RESOLUTION = {
    f"{info.output_size[0]}X{info.output_size[1]}": name for name, info in COLOR_RESOLUTIONS.items()
}
_OFF = {"", "OFF", "NONE"}


def normalize_depth_mode(depth_mode: str) -> str:
    """Canonical depth-mode name; accepts ``NFOV_UNBINNED`` or ``K4A_DEPTH_MODE_NFOV_UNBINNED``."""
    if not isinstance(depth_mode, str):
        raise CalibrationError(f"depth mode must be a string, got {type(depth_mode).__name__}")
    name = depth_mode.strip().upper().removeprefix("K4A_DEPTH_MODE_")
    if name not in DEPTH_MODES:
        raise CalibrationError(
            f"unknown depth mode {depth_mode!r} (expected one of {', '.join(DEPTH_MODES)})"
        )
    return name


def normalize_color_resolution(color_resolution: str | None) -> str | None:
    """Canonical colour resolution (``"720P"``…) or None when the colour camera is off.

    Accepts ``720P``/``720p``, ``1280x720``, ``K4A_COLOR_RESOLUTION_720P`` and k4arecorder's
    ``K4A_COLOR_MODE`` tag values such as ``MJPG_720P`` or ``BGRA_1080P``; None, ``""`` and
    ``OFF`` mean no colour camera. Anything else is an error: a typo must not quietly turn
    registration off.
    """
    if color_resolution is None:
        return None
    if not isinstance(color_resolution, str):
        raise CalibrationError(
            f"colour resolution must be a string, got {type(color_resolution).__name__}"
        )
    name = color_resolution.strip().upper().removeprefix("K4A_COLOR_RESOLUTION_")
    if name in _OFF:
        return None
    if name in COLOR_RESOLUTIONS:
        return name
    if name in _SIZE_TO_RESOLUTION:
        return _SIZE_TO_RESOLUTION[name]
    tagged = color_resolution_from_tag(color_resolution, strict=False)
    if tagged is not None:
        return tagged
    raise CalibrationError(
        f"unknown colour resolution {color_resolution!r} "
        f"(expected one of {', '.join(COLOR_RESOLUTIONS)}, e.g. '720P', '1280x720' or 'MJPG_720P')"
    )


_TAG_RE = re.compile(r"^(?:MJPG|NV12|YUY2|BGRA|BGRA32)_(\d+P)$")


def color_resolution_from_tag(tag: str, strict: bool = True) -> str | None:
    """Resolution named by a ``K4A_COLOR_MODE`` tag value: ``MJPG_720P`` -> ``"720P"``.

    ``OFF`` gives None. With ``strict`` an unrecognised tag raises; otherwise it gives None.
    """
    name = tag.strip().upper() if isinstance(tag, str) else ""
    if name in _OFF and isinstance(tag, str):
        return None
    match = _TAG_RE.match(name)
    if match and match.group(1) in COLOR_RESOLUTIONS:
        return match.group(1)
    if strict:
        raise CalibrationError(
            f"unrecognised K4A_COLOR_MODE tag {tag!r} (expected e.g. 'MJPG_720P' or 'BGRA_1080P')"
        )
    return None


def scale_to_mode(
    cx: float, cy: float, fx: float, fy: float, mode: ModeInfo, pixelized: bool
) -> tuple[float, float, float, float]:
    """Principal point and focal lengths of ``mode`` from normalised, corner-origin values.

    ``pixelized`` gives pixels with (0, 0) at the centre of the top-left pixel (what every
    user of intrinsics wants); otherwise the result stays normalised by the output size, which
    the legacy 16:9 conversion needs as an intermediate step.
    """
    f32 = np.float32
    bw, bh = f32(mode.binned_size[0]), f32(mode.binned_size[1])
    ox, oy = f32(mode.crop_offset[0]), f32(mode.crop_offset[1])
    pcx = f32(cx) * bw - ox
    pcy = f32(cy) * bh - oy
    pfx = f32(fx) * bw
    pfy = f32(fy) * bh
    if pixelized:
        half = f32(0.5)
        return float(pcx - half), float(pcy - half), float(pfx), float(pfy)
    ow, oh = f32(mode.output_size[0]), f32(mode.output_size[1])
    return float(pcx / ow), float(pcy / oh), float(pfx / ow), float(pfy / oh)


def color_sensor_to_4_3(
    cx: float, cy: float, fx: float, fy: float, sensor_width: int, sensor_height: int
) -> tuple[float, float, float, float]:
    """Bring a colour calibration to the 4:3 sensor frame the colour modes are defined on."""
    # Integer arithmetic on purpose: this is the SDK's own aspect test.
    if sensor_width * 9 // 16 == sensor_height:
        return scale_to_mode(cx, cy, fx, fy, LEGACY_16_9_TO_4_3, pixelized=False)
    if sensor_width * 3 // 4 == sensor_height:
        return cx, cy, fx, fy
    raise CalibrationError(f"colour sensor {sensor_width}x{sensor_height} is neither 4:3 nor 16:9")
