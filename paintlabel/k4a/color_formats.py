"""Azure Kinect image payloads <-> numpy images, for every format a recording can hold.

Color images in numpy are BGR uint8 (OpenCV's order); depth and IR are uint16 millimetres
(IR: raw intensity). In the file, 16-bit images are big-endian (``b16g``), except very old
recordings that stored little-endian data under the ``YUY2`` code.
"""

from __future__ import annotations

import cv2
import numpy as np

JPEG_QUALITY = 90


def decode_color(payload: bytes, fourcc: str, width: int, height: int) -> np.ndarray:
    """A BGR uint8 image from a color payload; ValueError when the payload is malformed."""
    data = np.frombuffer(payload, dtype=np.uint8)
    if fourcc == "MJPG":
        image = cv2.imdecode(data, cv2.IMREAD_COLOR)
        if image is None or image.shape[:2] != (height, width):
            raise ValueError("MJPG frame does not decode to the track's size")
        return image
    expected = {"NV12": width * height * 3 // 2, "YUY2": width * height * 2,
                "BGRA": width * height * 4}[fourcc]
    if data.size != expected:
        raise ValueError(f"{fourcc} frame has {data.size} bytes, expected {expected}")
    if fourcc == "NV12":
        return cv2.cvtColor(data.reshape(height * 3 // 2, width), cv2.COLOR_YUV2BGR_NV12)
    if fourcc == "YUY2":
        return cv2.cvtColor(data.reshape(height, width, 2), cv2.COLOR_YUV2BGR_YUY2)
    return np.ascontiguousarray(data.reshape(height, width, 4)[:, :, :3])


def encode_color(bgr: np.ndarray, fourcc: str) -> bytes:
    """The payload a recording stores for a BGR image in ``fourcc``."""
    bgr = np.ascontiguousarray(bgr, dtype=np.uint8)
    height, width = bgr.shape[:2]
    if fourcc == "MJPG":
        ok, jpeg = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
        if not ok:
            raise ValueError("JPEG encoding failed")
        return jpeg.tobytes()
    if fourcc == "NV12":
        i420 = cv2.cvtColor(bgr, cv2.COLOR_BGR2YUV_I420)
        y = i420[:height]
        chroma = i420[height:].reshape(2, height // 2, width // 2)
        uv = np.stack([chroma[0], chroma[1]], axis=-1).reshape(height // 2, width)
        return np.concatenate([y, uv]).tobytes()
    if fourcc == "YUY2":
        return cv2.cvtColor(bgr, cv2.COLOR_BGR2YUV_YUY2).tobytes()
    if fourcc == "BGRA":
        return cv2.cvtColor(bgr, cv2.COLOR_BGR2BGRA).tobytes()
    raise ValueError(f"unknown color format {fourcc!r}")


def decode_depth(payload: bytes, fourcc: str, width: int, height: int) -> np.ndarray:
    """uint16 image (native byte order) from a depth or IR payload."""
    if len(payload) != width * height * 2:
        raise ValueError(f"16-bit frame has {len(payload)} bytes, expected {width * height * 2}")
    dtype = ">u2" if fourcc == "b16g" else "<u2"
    return np.frombuffer(payload, dtype=dtype).reshape(height, width).astype(np.uint16)


def depth_big_endian(payload: bytes, fourcc: str, width: int, height: int) -> np.ndarray:
    """The same image as big-endian uint16 without a copy where possible (PNG's byte order)."""
    if len(payload) != width * height * 2:
        raise ValueError(f"16-bit frame has {len(payload)} bytes, expected {width * height * 2}")
    if fourcc == "b16g":
        return np.frombuffer(payload, dtype=">u2").reshape(height, width)
    return np.frombuffer(payload, dtype="<u2").reshape(height, width).astype(">u2")


def encode_depth(image: np.ndarray, fourcc: str = "b16g") -> bytes:
    image = np.asarray(image)
    if image.dtype != np.uint16 or image.ndim != 2:
        raise ValueError("depth/IR images must be 2-D uint16")
    return image.astype(">u2" if fourcc == "b16g" else "<u2").tobytes()
