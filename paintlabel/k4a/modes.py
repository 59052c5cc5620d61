"""Azure Kinect camera modes as recordings name them (tag values of k4arecorder).

The one table of modes: sizes for the recording code, sensor crops for the calibration code.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ModeInfo:
    """Binned sensor size, crop offset within it, and output image size (all in pixels)."""

    binned_size: tuple[int, int]
    crop_offset: tuple[int, int]
    output_size: tuple[int, int]


# K4A_DEPTH_MODE tag values. The depth sensor is 1024x1024; NFOV modes crop its centre, WFOV
# modes use all of it. output_size is the size of the DEPTH and IR tracks.
DEPTH_MODES: dict[str, ModeInfo] = {
    "NFOV_2X2BINNED": ModeInfo((512, 512), (96, 90), (320, 288)),
    "NFOV_UNBINNED": ModeInfo((1024, 1024), (192, 180), (640, 576)),
    "WFOV_2X2BINNED": ModeInfo((512, 512), (0, 0), (512, 512)),
    "WFOV_UNBINNED": ModeInfo((1024, 1024), (0, 0), (1024, 1024)),
    "PASSIVE_IR": ModeInfo((1024, 1024), (0, 0), (1024, 1024)),
}
# Early SDK versions spelled the binned modes with a lower-case x; the SDK still reads them.
LEGACY_DEPTH_MODES = {"NFOV_2x2BINNED": "NFOV_2X2BINNED", "WFOV_2x2BINNED": "WFOV_2X2BINNED"}

# Colour resolutions, found by the SDK from the COLOR track's pixel size. The colour sensor
# is 4096x3072 (4:3); 16:9 modes crop rows from it.
COLOR_RESOLUTIONS: dict[str, ModeInfo] = {
    "720P": ModeInfo((1280, 960), (0, 120), (1280, 720)),
    "1080P": ModeInfo((1920, 1440), (0, 180), (1920, 1080)),
    "1440P": ModeInfo((2560, 1920), (0, 240), (2560, 1440)),
    "1536P": ModeInfo((2048, 1536), (0, 0), (2048, 1536)),
    "2160P": ModeInfo((3840, 2880), (0, 360), (3840, 2160)),
    "3072P": ModeInfo((4096, 3072), (0, 0), (4096, 3072)),
}

COLOR_FORMATS = ("MJPG", "NV12", "YUY2", "BGRA")

# BITMAPINFOHEADER biCompression codes (little-endian FOURCC) used by k4arecorder
FOURCC_CODES: dict[int, str] = {
    0x47504A4D: "MJPG",
    0x3231564E: "NV12",
    0x32595559: "YUY2",
    0x41524742: "BGRA",
    0x67363162: "b16g",
}
FOURCC_BY_NAME = {name: code for code, name in FOURCC_CODES.items()}
# biBitCount k4arecorder writes for each format
BIT_COUNTS = {"MJPG": 24, "NV12": 12, "YUY2": 16, "BGRA": 32, "b16g": 16}

SUPPORTED_FPS = (5, 15, 30)


def normalise_depth_mode(tag_value: str) -> str | None:
    """The canonical depth mode for a K4A_DEPTH_MODE tag value, or None if unknown."""
    if tag_value in DEPTH_MODES:
        return tag_value
    return LEGACY_DEPTH_MODES.get(tag_value)


def color_resolution_for_size(width: int, height: int) -> str | None:
    for name, info in COLOR_RESOLUTIONS.items():
        if info.output_size == (width, height):
            return name
    return None


def image_bytes(fourcc: str, width: int, height: int) -> int | None:
    """Exact payload size of one uncompressed frame, None for MJPG (variable)."""
    if fourcc == "NV12":
        return width * height * 3 // 2
    if fourcc in ("YUY2", "b16g"):
        return width * height * 2
    if fourcc == "BGRA":
        return width * height * 4
    return None
