"""One capture's files in the authors' layout <-> its labels/1 images.

Depth: theirs is float metres (``np.save`` of a float32 H x W array; NaN = no return), labels/1
is 16-bit PNG millimetres with 0 = no return. Labels: theirs are three 8-bit single-channel
PNGs, 0 or 255 (their preprocessing writes ``mask * 255``; their loader divides by 255 and
trains on the value as it is), labels/1 is one RGB mask, channel 0 corner (red), 1 outer edge
(yellow), 2 inner edge (green). Color: their ``rgb_<id>.png`` is kept as it is where it is
already what labels/1 holds, an 8-bit RGB PNG.
"""

from __future__ import annotations

import io
import struct
import zlib
from pathlib import Path

import numpy as np

from paintlabel.errors import PaintlabelError
from paintlabel.io.png import decode_png, encode_png

_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}  # PNG color type -> samples per pixel
_RGB = 2
_MAX_MM = np.iinfo(np.uint16).max

# The two ways float32 metres are made from a Kinect's whole millimetres: the float32 nearest
# to mm / 1000 (numpy's float32 division, or float64 then cast), and mm times float32 0.001
# (OpenCV's convertTo with scale 1/1000, as the Azure Kinect ROS driver makes 32FC1 depth),
# which differ in the last bit for most millimetres. The import records which one a folder's
# depth matches, and the export uses it, so the folder's .npy files come back byte for byte.
METRES_FROM_MM = {
    "float32 nearest to mm / 1000": lambda mm: mm.astype(np.float32) / np.float32(1000),
    "float32 mm * 0.001f": lambda mm: mm.astype(np.float32) * np.float32(0.001),
}
NEAREST = next(iter(METRES_FROM_MM))


def png_problem(data: bytes) -> str | None:
    """What is wrong with a PNG, or None. Checked here, before any decoder sees it, because
    libpng prints its own complaint about a corrupt file on stderr (a second line beside
    the one-line error) and because its message would not name the file."""
    if data[:8] != _SIGNATURE:
        return "not a PNG file"
    offset, header, idat = 8, None, []
    while True:
        if offset + 12 > len(data):
            return "truncated PNG (it ends before its IEND chunk)"
        length, kind = struct.unpack(">I4s", data[offset:offset + 8])
        end = offset + 12 + length
        if end > len(data):
            return f"truncated PNG (in its {kind.decode('latin-1')} chunk)"
        body = data[offset + 8:end - 4]
        if zlib.crc32(body, zlib.crc32(kind)) != struct.unpack(">I", data[end - 4:end])[0]:
            return f"corrupt PNG (its {kind.decode('latin-1')} chunk fails its CRC)"
        if header is None and (kind != b"IHDR" or length != 13):
            return "corrupt PNG (it does not start with an IHDR chunk)"
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
        offset = end
    width, height, bit_depth, color_type, _, _, interlace = header
    if color_type not in _CHANNELS or bit_depth not in (1, 2, 4, 8, 16) or not width * height:
        return "corrupt PNG (an impossible image header)"
    try:
        raw = zlib.decompress(b"".join(idat))
    except zlib.error:
        return "corrupt PNG (its image data does not inflate)"
    row_bytes = (width * _CHANNELS[color_type] * bit_depth + 7) // 8
    if not interlace and len(raw) != height * (1 + row_bytes):
        return "corrupt PNG (its image data has the wrong size)"
    return None


def read_png(path: Path) -> tuple[bytes, np.ndarray]:
    """A PNG's bytes and pixels (RGB order); PaintlabelError naming the file."""
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise PaintlabelError(f"cannot read the file ({exc.strerror})", path) from None
    problem = png_problem(data)
    image = decode_png(data) if problem is None else None
    if image is None:
        raise PaintlabelError(f"unreadable image: {problem or 'a PNG OpenCV cannot decode'}",
                              path)
    return data, image


def color_png(data: bytes, image: np.ndarray, path: Path) -> bytes:
    """The labels/1 color: their bytes unchanged when they are an 8-bit RGB PNG (so the
    image round-trips byte for byte), else the pixels as one (alpha dropped, gray spread)."""
    if image.dtype != np.uint8:
        raise PaintlabelError(f"the color image is {image.dtype.itemsize * 8}-bit: labels/1 "
                              "color is 8-bit RGB", path)
    bit_depth, color_type = data[24], data[25]
    if bit_depth == 8 and color_type == _RGB:
        return data
    if image.ndim == 2:
        image = np.repeat(image[:, :, None], 3, axis=2)
    return encode_png(np.ascontiguousarray(image[:, :, :3]))


def read_depth(path: Path) -> np.ndarray:
    """Their depth: a 2-D float array of metres."""
    try:
        depth = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as exc:
        raise PaintlabelError(f"unreadable .npy file ({exc})", path) from None
    if not isinstance(depth, np.ndarray) or depth.dtype.kind != "f" or depth.ndim != 2:
        what = (f"a {depth.ndim}-D {depth.dtype} array" if isinstance(depth, np.ndarray)
                else "not one array")
        raise PaintlabelError(f"depth must be a 2-D float array of metres (this is {what})",
                              path)
    return depth


def depth_mm(metres: np.ndarray, path: Path) -> np.ndarray:
    """Metres -> labels/1 millimetres, rounded to the nearest; NaN, infinite and <= 0 (no
    return) -> 0. Computed in float64, so that a float32 of whole millimetres comes back as
    exactly those millimetres."""
    metres = metres.astype(np.float64)
    valid = np.isfinite(metres) & (metres > 0)
    mm = np.rint(np.where(valid, metres, 0.0) * 1000)
    if mm.max(initial=0) > _MAX_MM:
        row, column = np.unravel_index(int(np.argmax(mm)), mm.shape)
        raise PaintlabelError(f"depth {metres[row, column]:g} m at row {row}, column {column} "
                              f"is beyond 16-bit millimetres ({_MAX_MM / 1000} m)", path)
    return mm.astype(np.uint16)


def depth_metres(mm: np.ndarray, convention: str = NEAREST) -> np.ndarray:
    """labels/1 millimetres -> their float32 metres (one of :data:`METRES_FROM_MM`), 0 ->
    NaN; :func:`depth_mm` gives the millimetres back exactly from either."""
    metres = METRES_FROM_MM[convention](mm)
    metres[mm == 0] = np.nan
    return metres


def metres_conventions(metres: np.ndarray, mm: np.ndarray) -> set[str]:
    """The ways of :data:`METRES_FROM_MM` that give exactly this file's depth back from its
    millimetres (none: not float32 whole millimetres)."""
    valid = mm > 0
    if metres.dtype != np.float32:
        return set()
    return {name for name, convert in METRES_FROM_MM.items()
            if np.array_equal(convert(mm[valid]), metres[valid])}


def npy_bytes(array: np.ndarray) -> bytes:
    """What ``np.save`` writes for the array (format 1.0, C order, little-endian float32)."""
    buffer = io.BytesIO()
    np.save(buffer, np.ascontiguousarray(array, dtype="<f4"), allow_pickle=False)
    return buffer.getvalue()


def read_label(path: Path, shape: tuple[int, int]) -> np.ndarray:
    """One label PNG as on/off (values above 127: the nearer of their two targets is 1)."""
    _, image = read_png(path)
    if image.dtype != np.uint8 or image.ndim != 2:
        kind = f"{image.shape[2]}-channel " if image.ndim == 3 else ""
        raise PaintlabelError(f"a label PNG must be 8-bit single-channel, 0 or 255 (this is "
                              f"{kind}{image.dtype.itemsize * 8}-bit)", path)
    check_shape(image, shape, path)
    return image > 127


def mask_png(labels: list[np.ndarray]) -> bytes:
    return encode_png(np.stack(labels, axis=2).astype(np.uint8) * np.uint8(255))


def label_pngs(mask: np.ndarray) -> list[bytes]:
    """The three label PNGs of a labels/1 mask, encoded as the authors' OpenCV wrote theirs
    (``cv2.imwrite`` of a uint8 array, OpenCV's default PNG settings)."""
    import cv2

    return [cv2.imencode(".png", np.ascontiguousarray(mask[:, :, channel]))[1].tobytes()
            for channel in range(mask.shape[2])]


def check_shape(image: np.ndarray, shape: tuple[int, int], path: Path,
                other: str = "rgb image") -> None:
    if image.shape[:2] != shape:
        raise PaintlabelError(f"{image.shape[0]}x{image.shape[1]} pixels, but the {other} is "
                              f"{shape[0]}x{shape[1]} (height x width)", path)
