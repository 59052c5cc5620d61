"""Azure Kinect calibration without the SDK: parse calibration.json, project, register.

Numbers follow the SDK's conventions (pixel (0, 0) is the centre of the top-left pixel, points
in millimetres, extrinsics map depth-camera coordinates into each camera) and reproduce its
results; see ``tests/calibration`` for the SDK reference values they are checked against.

    cal = load_calibration("calibration.json", "NFOV_UNBINNED", "MJPG_720P")
    color_in_depth, valid = register_color_to_depth(color, depth, cal)
"""

from .lens import project, undistort, unproject
from .model import (
    LENS_MODELS,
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
    ModeInfo,
    color_resolution_from_tag,
    normalize_color_resolution,
    normalize_depth_mode,
)
from .parse import load_calibration, parse_calibration
from .raster import register_depth_to_color
from .registration import (
    depth_pixels_in_color,
    depth_to_point_cloud,
    pixel_rays,
    register_color_to_depth,
)

__all__ = [
    "COLOR_RESOLUTIONS",
    "DEPTH_MODES",
    "LENS_MODELS",
    "MODEL_BROWN_CONRADY",
    "MODEL_RATIONAL_6KT",
    "CameraCalibration",
    "DeviceCalibration",
    "Extrinsics",
    "Intrinsics",
    "ModeInfo",
    "color_resolution_from_tag",
    "depth_pixels_in_color",
    "depth_to_point_cloud",
    "load_calibration",
    "normalize_color_resolution",
    "normalize_depth_mode",
    "parse_calibration",
    "pixel_rays",
    "project",
    "register_color_to_depth",
    "register_depth_to_color",
    "undistort",
    "unproject",
]
