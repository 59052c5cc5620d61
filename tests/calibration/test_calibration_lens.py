"""Projection / unprojection: round trips in every mode and lens model, validity rules."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from paintlabel.calibration import (
    COLOR_RESOLUTIONS,
    DEPTH_MODES,
    MODEL_RATIONAL_6KT,
    Intrinsics,
    parse_calibration,
    pixel_rays,
    project,
    undistort,
    unproject,
)
from paintlabel.calibration.lens import distort
from paintlabel.errors import CalibrationError
from tests.calibration.calibration_helpers import (
    REAL_CALIBRATION,
    as_rational_6kt,
)


def _texts() -> dict[str, str]:
    base = REAL_CALIBRATION.read_text()
    return {"brown_conrady": base, "rational_6kt": as_rational_6kt(base)}


TEXTS = _texts()
CASES = [(model, "depth", mode) for model in TEXTS for mode in DEPTH_MODES] + [
    (model, "color", res) for model in TEXTS for res in COLOR_RESOLUTIONS
]


@pytest.mark.parametrize("model, camera, mode", CASES)
def test_round_trip_grid(model, camera, mode):
    """unproject then project returns every valid pixel of a grid to within 1e-6 px."""
    if camera == "depth":
        intr = parse_calibration(TEXTS[model], mode, None).depth.intrinsics
    else:
        intr = parse_calibration(TEXTS[model], "NFOV_UNBINNED", mode).color.intrinsics
    assert (intr.model == MODEL_RATIONAL_6KT) == (model == "rational_6kt")
    # 41 x 41 points spanning the whole image, corners included
    us = np.linspace(0, intr.width - 1, 41)
    vs = np.linspace(0, intr.height - 1, 41)
    pixels = np.stack(np.meshgrid(us, vs), axis=-1).reshape(-1, 2)
    depth = np.linspace(300, 5000, len(pixels))
    points, valid = unproject(pixels, depth, intr)
    # Wide-field depth modes lose their corners to the metric radius; the rest must survive,
    # or the round trip would prove little.
    assert valid[len(valid) // 2] and valid.mean() > 0.4
    if not mode.startswith(("WFOV", "PASS")):
        assert valid.mean() > 0.97
    np.testing.assert_allclose(points[valid, 2], depth[valid])
    back, ok = project(points[valid], intr)
    assert ok.all()
    np.testing.assert_allclose(back, pixels[valid], rtol=0, atol=1e-6)
    assert np.all(points[~valid] == 0)


def _intr(**overrides) -> Intrinsics:
    base = dict(
        width=640, height=576, fx=504.0, fy=505.0, cx=320.0, cy=330.0,
        k1=0.5, k2=-0.02, k3=0.0, k4=0.9, k5=0.08, k6=-0.01,
        codx=0.0, cody=0.0, p1=2e-5, p2=-7e-5, metric_radius=1.74,
    )  # fmt: skip
    base.update(overrides)
    return Intrinsics(**base)


def test_rational_6kt_formula_differs_from_brown_conrady_as_documented():
    """6KT: no factor 2 on the tangential cross terms, distortion centred on (codx, cody)."""
    kw = dict(k1=0.1, k2=0.0, k3=0.0, k4=0.0, k5=0.0, k6=0.0, p1=0.01, p2=0.02)
    bc = _intr(**kw)
    kt = _intr(**kw, model=MODEL_RATIONAL_6KT)
    x, y = np.array([0.3]), np.array([-0.2])
    rs = 0.3**2 + 0.2**2
    d = 1 + 0.1 * rs
    xy = 0.3 * -0.2
    u_bc = (0.3 * d + (rs + 2 * 0.09) * 0.02 + 2 * xy * 0.01) * 504 + 320
    u_kt = (0.3 * d + (rs + 2 * 0.09) * 0.02 + xy * 0.01) * 504 + 320
    assert distort(x, y, bc)[0][0] == pytest.approx(u_bc, abs=1e-9)
    assert distort(x, y, kt)[0][0] == pytest.approx(u_kt, abs=1e-9)
    # With a centre of distortion, the undistorted centre maps to (cx + codx·fx, cy + cody·fy).
    shifted = _intr(**kw, model=MODEL_RATIONAL_6KT, codx=0.01, cody=-0.02)
    u, v, ok = distort(np.array([0.01]), np.array([-0.02]), shifted)
    assert (
        ok[0]
        and u[0] == pytest.approx(320 + 0.01 * 504)
        and v[0] == pytest.approx(330 - 0.02 * 505)
    )


def test_metric_radius_rule_in_projection():
    intr = _intr(metric_radius=1.0)
    # radius² measured from the centre of distortion, compared with metric_radius²
    points = np.array([[0.99, 0, 1], [1.01, 0, 1], [0.7, 0.7, 1], [0.71, 0.71, 1]]) * 1000
    _, valid = project(points, intr)
    assert valid.tolist() == [True, False, True, False]
    shifted = dataclasses.replace(intr, codx=0.05, model=MODEL_RATIONAL_6KT)
    _, valid = project(np.array([[1.04, 0, 1], [-0.96, 0, 1]]) * 1000, shifted)
    assert valid.tolist() == [True, False]


def test_invalid_inputs_are_flagged_not_nan():
    intr = _intr()
    pixels, valid = project(np.array([[0, 0, 0], [10, 10, -5], [10, 10, 500]]), intr)
    assert valid.tolist() == [False, False, True]
    assert np.all(pixels[:2] == 0) and np.all(np.isfinite(pixels))
    points, valid = unproject(np.array([[320, 330], [320, 330]]), np.array([0, 800]), intr)
    assert valid.tolist() == [False, True]
    assert np.all(points[0] == 0)
    np.testing.assert_allclose(points[1], [0, 0, 800], atol=1e-9)
    # a pixel far outside the image cannot be unprojected within the metric radius
    _, _, ok = undistort(np.array([[-3000.0, -3000.0]]), intr)
    assert not ok[0]


def test_metric_radius_bounds_unprojection():
    """Every valid unprojected ray lies within the metric radius; the rim does not."""
    cal = parse_calibration(TEXTS["brown_conrady"], "WFOV_UNBINNED", None)
    intr = cal.depth.intrinsics
    x, y, valid = pixel_rays(intr)
    radius2 = x**2 + y**2
    assert radius2[valid].max() <= intr.metric_radius**2
    assert not valid[0, 0] and valid[512, 512]


def test_pixel_rays_are_cached_and_read_only():
    intr = parse_calibration(TEXTS["brown_conrady"], "NFOV_2X2BINNED", None).depth.intrinsics
    first = pixel_rays(intr)
    assert pixel_rays(dataclasses.replace(intr)) is first  # equal intrinsics share the cache
    assert not first[0].flags.writeable


def test_intrinsics_validation():
    with pytest.raises(CalibrationError, match="unknown lens model"):
        _intr(model="theta")
    with pytest.raises(CalibrationError, match="focal lengths"):
        _intr(fx=0.0)
