"""A fast lossless PNG encoder for depth (16-bit gray) and color (8-bit RGB / gray) images.

Encoding 16-bit depth is the floor of ``paintlabel extract``: libpng through OpenCV takes
~13 ms for a 640x576 frame at zlib level 1. PNG is just filtered rows in a zlib stream, so
this module applies the Sub filter with numpy (depth varies smoothly along a row, so the
Sub residues are small) and deflates with ISA-L (``isal``) at level 1: ~2 ms for a frame
that comes out smaller than OpenCV's. Without ``isal`` it falls back to stdlib ``zlib``.
The output is a standard PNG that OpenCV, Pillow and Hugging Face ``datasets`` decode.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

try:  # ISA-L's deflate is 3-4x faster than zlib's at level 1
    from isal import isal_zlib as _deflate

    _LEVEL = 1
except ImportError:  # pragma: no cover - exercised only where isal has no wheel
    _deflate = zlib
    _LEVEL = 1

_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_IEND = struct.pack(">I", 0) + b"IEND" + struct.pack(">I", zlib.crc32(b"IEND"))
_SUB_FILTER = 1


def _chunk(kind: bytes, data: bytes) -> bytes:
    crc = zlib.crc32(data, zlib.crc32(kind))
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)


def encode_png(image: np.ndarray) -> bytes:
    """PNG bytes for a uint16 (H, W) image, or a uint8 (H, W) / (H, W, 3) image in RGB order.

    16-bit images may be given big-endian (``>u2``, PNG's own byte order, no copy needed) or
    native. For OpenCV's BGR images use :func:`encode_png_bgr`.
    """
    image = np.asarray(image)
    if image.ndim == 2:
        height, width = image.shape
        channels = 1
    elif image.ndim == 3 and image.shape[2] in (3, 4):
        height, width, channels = image.shape
    else:
        raise ValueError(f"cannot PNG-encode an array of shape {image.shape}")
    if image.dtype.kind == "u" and image.dtype.itemsize == 2:
        bit_depth = 16
        rows = np.ascontiguousarray(image, dtype=">u2").view(np.uint8)
    elif image.dtype == np.uint8:
        bit_depth = 8
        rows = np.ascontiguousarray(image)
    else:
        raise ValueError(f"cannot PNG-encode dtype {image.dtype}")
    color_type = {1: 0, 3: 2, 4: 6}[channels]
    bytes_per_pixel = channels * bit_depth // 8
    rows = rows.reshape(height, width * bytes_per_pixel)

    filtered = np.empty((height, 1 + rows.shape[1]), dtype=np.uint8)
    filtered[:, 0] = _SUB_FILTER
    filtered[:, 1 : 1 + bytes_per_pixel] = rows[:, :bytes_per_pixel]
    # Sub filter: each byte minus the byte one pixel to the left, modulo 256
    np.subtract(rows[:, bytes_per_pixel:], rows[:, :-bytes_per_pixel],
                out=filtered[:, 1 + bytes_per_pixel :])
    compressed = _deflate.compress(filtered, _LEVEL)
    header = struct.pack(">IIBBBBB", width, height, bit_depth, color_type, 0, 0, 0)
    return b"".join([_SIGNATURE, _chunk(b"IHDR", header), _chunk(b"IDAT", compressed), _IEND])


def encode_png_bgr(image: np.ndarray) -> bytes:
    """PNG bytes for an OpenCV-style BGR uint8 image (stored as RGB, as PNG requires)."""
    return encode_png(np.ascontiguousarray(image[:, :, 2::-1]))


_CHANNELS = {0: 1, 2: 3, 6: 4}  # PNG color type -> channels (gray, RGB, RGBA)


def decode_png(data: bytes) -> np.ndarray | None:
    """Decode a PNG: uint16 (H, W) or uint8 (H, W) / (H, W, 3|4) in RGB order; None if broken.

    PNGs this module wrote (every row Sub- or un-filtered, not interlaced) are decoded here
    with ISA-L's inflate and one cumulative sum per row: Sub filtering adds each byte to the
    byte one pixel to its left modulo 256, which is a cumsum over uint8 with stride
    ``bytes_per_pixel``. That is ~3x faster than libpng for a 640x576 depth image. Any other
    PNG goes through OpenCV.
    """
    fast = _decode_sub_filtered(data)
    if fast is not None:
        return fast
    import cv2

    try:
        image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    except cv2.error:
        return None
    if image is not None and image.ndim == 3:
        image = np.ascontiguousarray(image[:, :, 2::-1] if image.shape[2] == 3
                                     else image[:, :, [2, 1, 0, 3]])
    return image


def _decode_sub_filtered(data: bytes) -> np.ndarray | None:
    if len(data) < 33 or data[:8] != _SIGNATURE or data[12:16] != b"IHDR":
        return None
    width, height, bit_depth, color_type, _, _, interlace = struct.unpack(
        ">IIBBBBB", data[16:29])
    channels = _CHANNELS.get(color_type)
    if channels is None or bit_depth not in (8, 16) or interlace or not width or not height:
        return None
    idat = []
    offset = 8
    while offset + 8 <= len(data):
        length, kind = struct.unpack(">I4s", data[offset:offset + 8])
        if kind == b"IDAT":
            idat.append(data[offset + 8:offset + 8 + length])
        elif kind == b"IEND":
            break
        offset += 12 + length
    try:
        raw = _deflate.decompress(b"".join(idat))
    except Exception:  # zlib.error / isal's own error: a corrupt stream
        return None
    bytes_per_pixel = channels * bit_depth // 8
    stride = width * bytes_per_pixel
    if len(raw) != height * (stride + 1):
        return None
    rows = np.frombuffer(raw, np.uint8).reshape(height, stride + 1)
    filters = rows[:, 0]
    if filters.max() > _SUB_FILTER:
        return None  # Up/Average/Paeth rows: leave them to libpng
    pixels = rows[:, 1:].reshape(height, width, bytes_per_pixel)
    sub = filters == _SUB_FILTER
    if sub.all():
        pixels = np.cumsum(pixels, axis=1, dtype=np.uint8)
    elif sub.any():
        pixels = pixels.copy()
        pixels[sub] = np.cumsum(pixels[sub], axis=1, dtype=np.uint8)
    if bit_depth == 16:
        image = pixels.reshape(height, -1).view(">u2").astype(np.uint16)
    else:
        image = np.ascontiguousarray(pixels)
    return image.reshape(height, width) if channels == 1 else image.reshape(
        height, width, channels)
