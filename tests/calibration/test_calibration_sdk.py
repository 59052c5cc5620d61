"""Agreement with the Azure Kinect SDK.

Two sources of truth:

* the SDK's own unit tests (tests/Transformation/transformation.cpp in
  microsoft/Azure-Kinect-Sensor-SDK): named reference points for the calibration in
  ut_calibration_data.h in WFOV_2X2BINNED + 2160P, checked there to 1e-3 (we use the same
  tolerance), and the mean-|xyz| checksum of its depth_image_to_point_cloud test;
* values the SDK 1.4.2 library returned for the real device calibration in
  ``tests/fixtures/k4a``, recorded by ``make_sdk_reference.py`` in ``data/sdk_reference.json``.

The SDK computes in float32; we compute in float64 from the same float32 parameters, so the
results differ by float32 rounding only. Recorded values are compared with
``assert_allclose(rtol=2e-6, atol=1e-3)``: 1e-3 px / 1e-3 mm absolute, plus float32's relative
precision for large values (a 2.3 m point at the corner of the image). Colour pixels of the
4K modes (2160P, 3072P) get atol 2.5e-3 px: float32 resolves only 2.4e-4 px there and the SDK
chains a dozen rounded operations (we measured up to 1.5e-3 px).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from paintlabel.calibration import (
    depth_to_point_cloud,
    parse_calibration,
    pixel_rays,
    project,
    unproject,
)
from tests.calibration.calibration_helpers import (
    REAL_CALIBRATION,
    SDK_REFERENCE,
    SDK_UT_CALIBRATION,
    as_rational_6kt,
)

RTOL, ATOL = 2e-6, 1e-3


def _px_atol(width: int) -> float:
    return ATOL if width <= 2048 else 2.5e-3


# --- the SDK's unit-test reference points (transformation.cpp, current version) -------------
DEPTH_2D = [256.0, 256.0]
DEPTH_3D = [-2.45376134, -1.66107690, 1000.0]
COLOR_2D = [1835.689453, 1206.290039]
COLOR_3D = [-37.6291695, 63.3947754, 1001.46521]
SDK_TEST_TOLERANCE = 1e-3  # the SDK test's ASSERT_EQ_FLT


@pytest.fixture(scope="module")
def ut_cal():
    return parse_calibration(SDK_UT_CALIBRATION, "WFOV_2X2BINNED", "2160P")


def test_sdk_ut_3d_to_3d(ut_cal):
    tol = SDK_TEST_TOLERANCE
    np.testing.assert_allclose(ut_cal.depth_to_color.apply(DEPTH_3D), COLOR_3D, rtol=0, atol=tol)
    np.testing.assert_allclose(ut_cal.color_to_depth.apply(COLOR_3D), DEPTH_3D, rtol=0, atol=tol)


def test_sdk_ut_2d_to_3d(ut_cal):
    tol = SDK_TEST_TOLERANCE
    depth_intr, color_intr = ut_cal.depth.intrinsics, ut_cal.color.intrinsics
    point, valid = unproject([DEPTH_2D], DEPTH_3D[2], depth_intr)
    assert valid.all()
    np.testing.assert_allclose(point[0], DEPTH_3D, rtol=0, atol=tol)
    np.testing.assert_allclose(ut_cal.depth_to_color.apply(point)[0], COLOR_3D, rtol=0, atol=tol)
    point, valid = unproject([COLOR_2D], COLOR_3D[2], color_intr)
    assert valid.all()
    np.testing.assert_allclose(point[0], COLOR_3D, rtol=0, atol=tol)
    np.testing.assert_allclose(ut_cal.color_to_depth.apply(point)[0], DEPTH_3D, rtol=0, atol=tol)


def test_sdk_ut_3d_to_2d(ut_cal):
    tol = SDK_TEST_TOLERANCE
    depth_intr, color_intr = ut_cal.depth.intrinsics, ut_cal.color.intrinsics
    for points, intr, expected in [
        ([DEPTH_3D], depth_intr, DEPTH_2D),
        ([COLOR_3D], color_intr, COLOR_2D),
        (ut_cal.depth_to_color.apply([DEPTH_3D]), color_intr, COLOR_2D),
        (ut_cal.color_to_depth.apply([COLOR_3D]), depth_intr, DEPTH_2D),
    ]:
        pixels, valid = project(points, intr)
        assert valid.all()
        np.testing.assert_allclose(pixels[0], expected, rtol=0, atol=tol)


def test_sdk_ut_2d_to_2d(ut_cal):
    tol = SDK_TEST_TOLERANCE
    point, _ = unproject([DEPTH_2D], DEPTH_3D[2], ut_cal.depth.intrinsics)
    pixels, valid = project(ut_cal.depth_to_color.apply(point), ut_cal.color.intrinsics)
    assert valid.all()
    np.testing.assert_allclose(pixels[0], COLOR_2D, rtol=0, atol=tol)
    point, _ = unproject([COLOR_2D], COLOR_3D[2], ut_cal.color.intrinsics)
    pixels, valid = project(ut_cal.color_to_depth.apply(point), ut_cal.depth.intrinsics)
    assert valid.all()
    np.testing.assert_allclose(pixels[0], DEPTH_2D, rtol=0, atol=tol)


def test_sdk_ut_point_cloud_checksum(ut_cal):
    """The SDK's depth_image_to_point_cloud test: depth 1000 everywhere, WFOV_2X2BINNED;
    mean |x|, |y|, |z| over the int16 point cloud (invalid pixels 0) is 562.20976003011071.

    This pins the validity mask of the whole wide-field image (metric radius, convergence)."""
    depth = np.full((512, 512), 1000, dtype=np.uint16)
    points, valid = depth_to_point_cloud(depth, ut_cal.depth.intrinsics)
    # The SDK rounds x_table * z to int16 with floor(v + 0.5), in float32.
    x, y, _ = pixel_rays(ut_cal.depth.intrinsics)
    z = np.float32(1000)
    xi = np.floor(x.astype(np.float32) * z + np.float32(0.5))
    yi = np.floor(y.astype(np.float32) * z + np.float32(0.5))
    total = np.abs(xi[valid]).sum() + np.abs(yi[valid]).sum() + 1000.0 * valid.sum()
    assert abs(total / (3 * 512 * 512) - 562.20976003011071) < 1e-3
    np.testing.assert_allclose(points[valid][:, 0], (x * 1000)[valid], rtol=1e-6, atol=1e-3)


def test_sdk_ut_legacy_16_9_color_intrinsics():
    """The SDK's test calibration has a 16:9 colour camera; the SDK converts it to 4:3 first."""
    reference = _reference()["sdk_ut_legacy_color_camera_matrix"]
    for resolution, matrix in reference.items():
        cal = parse_calibration(SDK_UT_CALIBRATION, "NFOV_UNBINNED", resolution)
        # Same float32 arithmetic as the SDK: equal to the last bit.
        np.testing.assert_array_equal(cal.color.intrinsics.camera_matrix(), matrix)


# --- recorded SDK outputs for the real device calibration -----------------------------------


def _reference() -> dict:
    return json.loads(SDK_REFERENCE.read_text())


@pytest.fixture(scope="module")
def real_text():
    return REAL_CALIBRATION.read_text()


def _check_mode(text: str, entry: dict) -> int:
    """Compare one recorded mode; returns how many rows the SDK called valid."""
    cal = parse_calibration(text, entry["depth_mode"], entry["color_resolution"])
    mode = f"{entry['depth_mode']}/{entry['color_resolution']}"
    np.testing.assert_array_equal(
        cal.depth.intrinsics.camera_matrix(), entry["depth_camera_matrix"]
    )
    np.testing.assert_array_equal(
        cal.color.intrinsics.camera_matrix(), entry["color_camera_matrix"]
    )
    n_valid = 0
    for row in entry["depth_2d"]:
        where = f"{mode} depth pixel {row['pixel']} at {row['depth']} mm"
        point, valid = unproject([row["pixel"]], row["depth"], cal.depth.intrinsics)
        assert bool(valid[0]) == (row["point"] is not None), where
        if row["point"] is None:
            continue
        n_valid += 1
        np.testing.assert_allclose(point[0], row["point"], rtol=RTOL, atol=ATOL, err_msg=where)
        color_point = cal.depth_to_color.apply(point)
        np.testing.assert_allclose(color_point[0], row["color_point"], rtol=RTOL, atol=ATOL)
        pixel, valid = project(color_point, cal.color.intrinsics)
        assert bool(valid[0]) == (row["color_pixel"] is not None), where
        if row["color_pixel"] is not None:
            atol = _px_atol(cal.color.intrinsics.width)
            np.testing.assert_allclose(pixel[0], row["color_pixel"], rtol=0, atol=atol)
    for row in entry["color_2d"]:
        where = f"{mode} colour pixel {row['pixel']}"
        point, valid = unproject([row["pixel"]], row["depth"], cal.color.intrinsics)
        if row["point"] is not None:
            assert valid[0], where
            np.testing.assert_allclose(point[0], row["point"], rtol=RTOL, atol=ATOL, err_msg=where)
        elif valid[0]:
            # Known, deliberate difference: at the far corners of this colour lens the SDK's
            # float32 Newton solve cannot reach its 1e-3 px bar (the rational term nearly
            # cancels there) and gives up; in float64 we converge. Accept only a true inverse.
            back, ok = project(point, cal.color.intrinsics)
            assert ok[0], where
            np.testing.assert_allclose(back[0], row["pixel"], rtol=0, atol=1e-6, err_msg=where)
    return n_valid


def test_real_calibration_matches_sdk_all_modes(real_text):
    for entry in _reference()["modes"]:
        assert _check_mode(real_text, entry) > 0


def test_rational_6kt_matches_sdk(real_text):
    text = as_rational_6kt(real_text)
    for entry in _reference()["rational_6kt_modes"]:
        assert _check_mode(text, entry) > 0


def test_metric_radius_matches_sdk(real_text):
    """Points just inside / outside MetricRadius (depth 1.74, colour 0 -> 1.7)."""
    section = _reference()["metric_radius"]
    cal = parse_calibration(real_text, section["depth_mode"], section["color_resolution"])
    n_invalid = 0
    for row in section["rows"]:
        intr = cal.depth.intrinsics if row["camera"] == "depth" else cal.color.intrinsics
        pixel, valid = project([row["point"]], intr)
        assert bool(valid[0]) == (row["pixel"] is not None), row
        if row["pixel"] is None:
            n_invalid += 1
        else:
            np.testing.assert_allclose(pixel[0], row["pixel"], rtol=0, atol=_px_atol(intr.width))
    assert 0 < n_invalid < len(section["rows"])


def test_wfov_validity_mask_matches_sdk(real_text):
    """Which WFOV_UNBINNED pixels the SDK can unproject (every 8th pixel), exactly."""
    section = _reference()["wfov_unbinned_valid_every_8th"]
    shape, step = tuple(section["shape"]), section["step"]
    bits = np.unpackbits(np.frombuffer(bytes.fromhex(section["packbits_hex"]), dtype=np.uint8))
    expected = bits[: shape[0] * shape[1]].reshape(shape).astype(bool)
    cal = parse_calibration(real_text, "WFOV_UNBINNED", None)
    _, _, valid = pixel_rays(cal.depth.intrinsics)
    ours = valid[::step, ::step]
    assert 0 < expected.sum() < expected.size
    np.testing.assert_array_equal(ours, expected)
