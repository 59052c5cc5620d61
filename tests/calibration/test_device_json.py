"""calibration.json written from mode intrinsics parses back to the same intrinsics."""

import json

import numpy as np
import pytest

from paintlabel.calibration import Extrinsics, parse_calibration, project
from paintlabel.calibration.device_json import PinholeLens, device_calibration_json


@pytest.mark.parametrize("distortion", [(0.0,) * 8, (0.4, -0.02, 0.001, 0.7, 0.05, -0.01, 1e-4,
                                                      -2e-4)])
def test_round_trip_through_the_device_format(distortion):
    depth = PinholeLens(452.25, 452.25, 319.5, 287.5, distortion)
    color = PinholeLens(636.0, 636.0, 639.5, 359.5, distortion, metric_radius=0.0)
    rotation = np.array([[1, 0, 0], [0, np.cos(0.08), np.sin(0.08)],
                         [0, -np.sin(0.08), np.cos(0.08)]])
    text = device_calibration_json(depth, color, Extrinsics(rotation, np.array([-32.0, -2, 4])),
                                   serial="sim0001")
    parsed = parse_calibration(text, "NFOV_UNBINNED", "720P")
    for lens, camera in ((depth, parsed.depth), (color, parsed.color)):
        intr = camera.intrinsics
        assert (intr.width, intr.height) in ((640, 576), (1280, 720))
        np.testing.assert_allclose([intr.fx, intr.fy, intr.cx, intr.cy],
                                   [lens.fx, lens.fy, lens.cx, lens.cy], atol=2e-4)
        np.testing.assert_allclose([intr.k1, intr.k2, intr.k3, intr.k4, intr.k5, intr.k6,
                                    intr.p1, intr.p2], distortion, atol=1e-7)
    np.testing.assert_allclose(parsed.depth_to_color.translation_mm, [-32, -2, 4], atol=1e-4)
    assert json.loads(text)["CalibrationInformation"]["Metadata"]["SerialId"] == "sim0001"
    # a point straight ahead of the depth camera lands on its principal point
    pixels, valid = project(np.array([[0.0, 0.0, 700.0]]), parsed.depth.intrinsics)
    assert valid[0] and np.allclose(pixels[0], [319.5, 287.5], atol=1e-3)
