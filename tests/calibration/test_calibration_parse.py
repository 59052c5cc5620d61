"""Parsing calibration.json, mode names, the data model, and bad input."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from paintlabel.calibration import (
    COLOR_RESOLUTIONS,
    DEPTH_MODES,
    Extrinsics,
    color_resolution_from_tag,
    load_calibration,
    normalize_color_resolution,
    parse_calibration,
    project,
)
from paintlabel.errors import CalibrationError
from tests.calibration.calibration_helpers import (
    REAL_CALIBRATION,
    SDK_UT_CALIBRATION,
    as_rational_6kt,
)


def _doc() -> dict:
    return json.loads(SDK_UT_CALIBRATION)


def _parse(doc: dict, depth_mode="NFOV_UNBINNED", color="720P"):
    return parse_calibration(json.dumps(doc), depth_mode, color)


def test_mode_sizes_and_intrinsics_formula():
    doc = _doc()
    cx, cy, fx, fy = doc["CalibrationInformation"]["Cameras"][0]["Intrinsics"]["ModelParameters"][
        :4
    ]
    for name, info in DEPTH_MODES.items():
        intr = _parse(doc, name, None).depth.intrinsics
        assert (intr.width, intr.height) == info.output_size
        # scale by the binned sensor, subtract the crop, move the origin to the pixel centre
        bw, bh = info.binned_size
        assert intr.fx == pytest.approx(fx * bw, rel=1e-6)
        assert intr.fy == pytest.approx(fy * bh, rel=1e-6)
        assert intr.cx == pytest.approx(cx * bw - info.crop_offset[0] - 0.5, abs=1e-4)
        assert intr.cy == pytest.approx(cy * bh - info.crop_offset[1] - 0.5, abs=1e-4)
    for name, info in COLOR_RESOLUTIONS.items():
        intr = _parse(doc, "NFOV_UNBINNED", name).color.intrinsics
        assert (intr.width, intr.height) == info.output_size


def test_nfov_unbinned_example_from_design():
    # docs/recordings.md: NFOV_UNBINNED is a 640x576 crop at (192, 180) of the 1024² sensor.
    info = DEPTH_MODES["NFOV_UNBINNED"]
    assert info.binned_size == (1024, 1024) and info.crop_offset == (192, 180)
    assert COLOR_RESOLUTIONS["720P"].binned_size == (1280, 960)
    assert COLOR_RESOLUTIONS["720P"].crop_offset == (0, 120)


@pytest.mark.parametrize(
    "name, expected",
    [
        ("720P", "720P"),
        ("720p", "720P"),
        ("1280x720", "720P"),
        ("4096X3072", "3072P"),
        ("MJPG_720P", "720P"),
        ("NV12_720P", "720P"),
        ("BGRA_1080P", "1080P"),
        ("YUY2_720P", "720P"),
        ("K4A_COLOR_RESOLUTION_1536P", "1536P"),
        ("OFF", None),
        (None, None),
    ],
)
def test_color_resolution_names(name, expected):
    assert normalize_color_resolution(name) == expected


def test_color_resolution_from_tag():
    assert color_resolution_from_tag("MJPG_2160P") == "2160P"
    assert color_resolution_from_tag("OFF") is None
    with pytest.raises(CalibrationError, match="K4A_COLOR_MODE"):
        color_resolution_from_tag("MJPG_999P")
    assert color_resolution_from_tag("garbage", strict=False) is None


def test_parse_keeps_raw_serial_and_accepts_nul_terminated_bytes():
    text = SDK_UT_CALIBRATION
    cal = parse_calibration(text, "K4A_DEPTH_MODE_WFOV_2X2BINNED", "2160P")
    assert cal.raw == text
    assert cal.serial == "000019484312"
    assert cal.depth_mode == "WFOV_2X2BINNED" and cal.color_resolution == "2160P"
    # The device (and k4arecorder's attachment) store the JSON NUL-terminated.
    again = parse_calibration(text.encode() + b"\x00", "WFOV_2X2BINNED", "2160P")
    assert again.depth == cal.depth and again.color == cal.color
    pretty = parse_calibration(json.dumps(json.loads(text), indent=2), "WFOV_2X2BINNED", "2160P")
    assert pretty.color == cal.color


def test_color_off_gives_none():
    cal = parse_calibration(SDK_UT_CALIBRATION, "NFOV_UNBINNED", None)
    assert cal.color is None and cal.color_resolution is None
    with pytest.raises(CalibrationError, match="colour"):
        _ = cal.depth_to_color


def test_real_fixture_loads():
    cal = load_calibration(REAL_CALIBRATION, "NFOV_UNBINNED", "MJPG_720P")
    assert cal.serial == "001514394512"
    assert cal.raw == REAL_CALIBRATION.read_text()
    # MetricRadius 0 in the file means 1.7 (the SDK's default).
    assert cal.color.intrinsics.metric_radius == pytest.approx(1.7)
    assert cal.depth.intrinsics.metric_radius == pytest.approx(1.74, abs=1e-4)
    # ~32 mm baseline between the depth and colour cameras, in millimetres
    assert np.linalg.norm(cal.depth_to_color.translation_mm) == pytest.approx(32.4, abs=0.5)


def test_extrinsics_apply_inverse_compose_hash():
    cal = parse_calibration(SDK_UT_CALIBRATION, "NFOV_UNBINNED", "720P")
    d2c = cal.depth_to_color
    points = np.random.default_rng(0).uniform(-500, 1500, size=(50, 3))
    # The inverse uses R^T (as the SDK does); the float32 rotation is orthonormal to ~1e-7.
    np.testing.assert_allclose(d2c.inverse().apply(d2c.apply(points)), points, atol=1e-4)
    identity = d2c.inverse().compose(d2c)
    np.testing.assert_allclose(identity.rotation, np.eye(3), atol=1e-6)
    np.testing.assert_allclose(identity.translation_mm, 0, atol=1e-4)
    assert d2c.apply(points[0]).shape == (3,)
    assert d2c == Extrinsics(d2c.rotation.copy(), d2c.translation_mm.copy())
    assert hash(d2c) == hash(Extrinsics(d2c.rotation.copy(), d2c.translation_mm.copy()))
    assert not d2c.rotation.flags.writeable
    # translation in the file is metres; ours is millimetres
    raw_t = _doc()["CalibrationInformation"]["Cameras"][1]["Rt"]["Translation"]
    t_mm = cal.color.extrinsics_from_depth.translation_mm
    np.testing.assert_allclose(t_mm, np.array(raw_t) * 1000, rtol=1e-6)  # float32, like the SDK


def test_camera_matrix_and_distortion_match_opencv():
    cal = parse_calibration(SDK_UT_CALIBRATION, "NFOV_UNBINNED", "1080P")
    for intr in (cal.depth.intrinsics, cal.color.intrinsics):
        rng = np.random.default_rng(1)
        points = np.column_stack(
            [rng.uniform(-600, 600, 200), rng.uniform(-400, 400, 200), rng.uniform(800, 3000, 200)]
        )
        ours, valid = project(points, intr)
        ref, _ = cv2.projectPoints(
            points.reshape(-1, 1, 3),
            np.zeros(3),
            np.zeros(3),
            intr.camera_matrix(),
            intr.distortion(),
        )
        np.testing.assert_allclose(ours[valid], ref.reshape(-1, 2)[valid], atol=1e-6)
    sixkt = parse_calibration(as_rational_6kt(SDK_UT_CALIBRATION), "NFOV_UNBINNED", "720P")
    with pytest.raises(CalibrationError, match="OpenCV"):
        sixkt.depth.intrinsics.distortion()


# --- bad input ------------------------------------------------------------------------------


def _cam(doc, i):
    return doc["CalibrationInformation"]["Cameras"][i]


def _mutations():
    def missing_params(d):
        del _cam(d, 0)["Intrinsics"]["ModelParameters"]

    def missing_rt(d):
        del _cam(d, 1)["Rt"]

    def missing_cal_info(d):
        d["Calibration"] = d.pop("CalibrationInformation")

    def width_is_string(d):
        _cam(d, 0)["SensorWidth"] = "1024"

    def param_is_bool(d):
        _cam(d, 0)["Intrinsics"]["ModelParameters"][4] = True

    def cameras_not_list(d):
        d["CalibrationInformation"]["Cameras"] = {}

    def no_depth_camera(d):
        _cam(d, 0)["Location"] = "CALIBRATION_CameraLocationD1"

    def no_color_camera(d):
        del d["CalibrationInformation"]["Cameras"][1]

    def unknown_model(d):
        _cam(d, 1)["Intrinsics"]["ModelType"] = "CALIBRATION_LensDistortionModelTheta"

    def too_few_params(d):
        _cam(d, 0)["Intrinsics"]["ModelParameters"] = [0.5] * 10

    def short_rotation(d):
        _cam(d, 1)["Rt"]["Rotation"] = [1, 0, 0]

    def bad_depth_sensor(d):
        _cam(d, 0)["SensorWidth"] = 640

    def bad_color_aspect(d):
        _cam(d, 1)["SensorHeight"] = 2000

    def zero_focal(d):
        _cam(d, 0)["Intrinsics"]["ModelParameters"][2] = 0

    return [
        (
            missing_params,
            r"missing key CalibrationInformation\.Cameras\[0\]\.Intrinsics\.ModelParameters",
        ),
        (missing_rt, r"missing key CalibrationInformation\.Cameras\[1\]\.Rt"),
        (missing_cal_info, r"missing key calibration\.CalibrationInformation"),
        (width_is_string, r"Cameras\[0\]\.SensorWidth must be a number, got str"),
        (param_is_bool, r"ModelParameters\[4\] must be a finite number"),
        (cameras_not_list, r"Cameras must be a list"),
        (no_depth_camera, r"no depth camera \(Location CALIBRATION_CameraLocationD0\)"),
        (no_color_camera, r"no colour camera \(Location CALIBRATION_CameraLocationPV0\)"),
        (unknown_model, r"unsupported lens model .*LensDistortionModelTheta"),
        (too_few_params, r"ModelParameters has 10 values, expected at least 14"),
        (short_rotation, r"Rt\.Rotation has 3 values, expected at least 9"),
        (bad_depth_sensor, r"depth sensor is 640x1024, expected 1024x1024"),
        (bad_color_aspect, r"colour sensor 3840x2000 is neither 4:3 nor 16:9"),
        (zero_focal, r"non-positive focal lengths"),
    ]


@pytest.mark.parametrize("mutate, message", _mutations(), ids=lambda v: getattr(v, "__name__", ""))
def test_bad_calibration_raises_named_error(mutate, message):
    doc = _doc()
    mutate(doc)
    with pytest.raises(CalibrationError, match=message) as info:
        parse_calibration(json.dumps(doc), "NFOV_UNBINNED", "720P", source="rec.mkv")
    text = str(info.value)
    assert text.startswith("rec.mkv: ") and "\n" not in text
    assert str(info.value.path) == "rec.mkv"


def test_bad_json_modes_and_files(tmp_path):
    with pytest.raises(CalibrationError, match="not valid JSON"):
        parse_calibration("{not json", "NFOV_UNBINNED", None)
    with pytest.raises(CalibrationError, match="unknown depth mode 'NFOV'"):
        parse_calibration(SDK_UT_CALIBRATION, "NFOV", None)
    with pytest.raises(CalibrationError, match="unknown colour resolution '1280x721'"):
        parse_calibration(SDK_UT_CALIBRATION, "NFOV_UNBINNED", "1280x721")
    with pytest.raises(CalibrationError, match="not UTF-8"):
        parse_calibration(b"\xff\xfe", "NFOV_UNBINNED", None)
    missing = tmp_path / "nope.json"
    with pytest.raises(CalibrationError, match="cannot read calibration") as info:
        load_calibration(missing, "NFOV_UNBINNED", None)
    assert info.value.path == missing
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"CalibrationInformation": {}}))
    with pytest.raises(
        CalibrationError, match="missing key CalibrationInformation.Cameras"
    ) as info:
        load_calibration(bad, "NFOV_UNBINNED", None)
    assert str(info.value).startswith(str(bad))
