"""One capture's payloads -> one ``frames/1`` row. Pure: no file, no state, thread-safe."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from paintlabel.io.png import encode_png, encode_png_bgr
from paintlabel.k4a import color_formats


@dataclass(frozen=True)
class TrackFormat:
    fourcc: str
    width: int
    height: int


@dataclass
class RawCapture:
    """What the recording holds for one capture: per image, device time and payload."""

    recording: str
    capture_index: int
    images: dict[str, tuple[int, bytes]]  # key -> (device timestamp µs, payload)


@dataclass
class EncodedCapture:
    row: dict
    nbytes: int
    corrupt: list[str]  # images whose payload was malformed (left out of the row)
    depth: np.ndarray | None = None  # kept for visualisation (big-endian view, no copy)


def _image(data: bytes, path: str) -> dict:
    return {"bytes": data, "path": path}


def encode_capture(raw: RawCapture, formats: dict[str, TrackFormat],
                   keep_depth: bool = False) -> EncodedCapture:
    """MJPG color is passed through byte for byte; other color formats and 16-bit images
    become lossless PNG. A malformed payload drops that image, never the whole capture."""
    stem = f"{raw.recording}/{raw.capture_index:06d}"
    row = {"recording": raw.recording, "capture_index": raw.capture_index,
           "color_timestamp_us": None, "depth_timestamp_us": None,
           "color": None, "depth": None, "ir": None}
    corrupt: list[str] = []
    nbytes = 0
    depth_view = None
    for key, (timestamp_us, payload) in raw.images.items():
        fmt = formats[key]
        try:
            if key == "color":
                if fmt.fourcc == "MJPG":
                    data, suffix = payload, "jpg"
                else:
                    bgr = color_formats.decode_color(payload, fmt.fourcc, fmt.width, fmt.height)
                    data, suffix = encode_png_bgr(bgr), "png"
                row["color_timestamp_us"] = timestamp_us
            else:
                image = color_formats.depth_big_endian(payload, fmt.fourcc, fmt.width,
                                                       fmt.height)
                data, suffix = encode_png(image), "png"
                if key == "depth":
                    row["depth_timestamp_us"] = timestamp_us
                    depth_view = image if keep_depth else None
        except ValueError:
            corrupt.append(key)
            continue
        row[key] = _image(data, f"{stem}_{key}.{suffix}")
        nbytes += len(data)
    return EncodedCapture(row, nbytes, corrupt, depth_view)
