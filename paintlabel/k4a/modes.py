"""Azure Kinect camera modes as recordings name them (tag values of k4arecorder)."""

from __future__ import annotations

# K4A_DEPTH_MODE tag value -> image size (width, height) of the DEPTH and IR tracks
DEPTH_MODES: dict[str, tuple[int, int]] = {
    "NFOV_2X2BINNED": (320, 288),
    "NFOV_UNBINNED": (640, 576),
    "WFOV_2X2BINNED": (512, 512),
    "WFOV_UNBINNED": (1024, 1024),
    "PASSIVE_IR": (1024, 1024),
}
# Early SDK versions spelled the binned modes with a lower-case x; the SDK still reads them.
LEGACY_DEPTH_MODES = {"NFOV_2x2BINNED": "NFOV_2X2BINNED", "WFOV_2x2BINNED": "WFOV_2X2BINNED"}

# color resolution name -> image size; the SDK finds it from the COLOR track's pixel size
COLOR_RESOLUTIONS: dict[str, tuple[int, int]] = {
    "720P": (1280, 720),
    "1080P": (1920, 1080),
    "1440P": (2560, 1440),
    "1536P": (2048, 1536),
    "2160P": (3840, 2160),
    "3072P": (4096, 3072),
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
    for name, size in COLOR_RESOLUTIONS.items():
        if size == (width, height):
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
