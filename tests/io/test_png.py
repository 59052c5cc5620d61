import io

import cv2
import numpy as np
import pytest

from paintlabel.io.png import encode_png, encode_png_bgr


def decode(data: bytes) -> np.ndarray:
    return cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)


@pytest.mark.parametrize("shape", [(576, 640), (1, 1), (3, 7), (288, 320)])
def test_16_bit_depth_round_trips_exactly(shape):
    rng = np.random.default_rng(0)
    depth = rng.integers(0, 65536, shape, dtype=np.uint16)
    np.testing.assert_array_equal(decode(encode_png(depth)), depth)
    # a big-endian view (the recording's byte order) encodes to the same file
    assert encode_png(depth.astype(">u2")) == encode_png(depth)


def test_8_bit_rgb_gray_and_bgr():
    rng = np.random.default_rng(1)
    bgr = rng.integers(0, 256, (5, 9, 3), dtype=np.uint8)
    np.testing.assert_array_equal(decode(encode_png_bgr(bgr)), bgr)  # cv2 decodes to BGR
    gray = rng.integers(0, 256, (4, 6), dtype=np.uint8)
    np.testing.assert_array_equal(decode(encode_png(gray)), gray)


def test_pillow_reads_16_bit_as_I16():
    from PIL import Image

    depth = np.arange(12, dtype=np.uint16).reshape(3, 4) * 1000
    image = Image.open(io.BytesIO(encode_png(depth)))
    assert image.mode in ("I;16", "I;16B", "I")
    np.testing.assert_array_equal(np.asarray(image).astype(np.uint16), depth)


def test_rejects_unsupported_arrays():
    with pytest.raises(ValueError):
        encode_png(np.zeros((2, 2), np.float32))
    with pytest.raises(ValueError):
        encode_png(np.zeros((2, 2, 2), np.uint8))


def test_decode_reads_our_pngs_and_anyone_elses():
    import cv2

    from paintlabel.io.png import decode_png

    rng = np.random.default_rng(2)
    depth = rng.integers(0, 5000, (37, 53)).astype(np.uint16)
    rgb = rng.integers(0, 256, (37, 53, 3), dtype=np.uint8)
    gray = rng.integers(0, 256, (37, 53), dtype=np.uint8)
    for image in (depth, rgb, gray):
        decoded = decode_png(encode_png(image))  # our Sub-filtered PNGs: the fast path
        assert decoded.dtype == image.dtype and np.array_equal(decoded, image)
        # libpng's adaptive filters (Paeth, Up, ...) go through OpenCV, same result
        ok, other = cv2.imencode(".png", image[:, :, ::-1] if image.ndim == 3 else image)
        assert np.array_equal(decode_png(other.tobytes()), image)
    data = encode_png(depth)
    assert decode_png(data[:60]) is None and decode_png(b"not a png") is None
    broken = bytearray(data)
    broken[45:60] = bytes(15)  # inside the zlib stream
    assert decode_png(bytes(broken)) is None
