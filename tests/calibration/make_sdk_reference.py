"""Regenerate ``data/sdk_reference.json`` from the Azure Kinect SDK (development oracle only).

Not a test: it needs the SDK's native library, which paintlabel does not depend on. Run it with
a separate virtual environment holding ``pyk4a-bundle`` (numpy < 2):

    /work/k4avenv/bin/python tests/calibration/make_sdk_reference.py \
        tests/fixtures/k4a/calibration.json tests/calibration/data/sdk_reference.json

It records, for the real device calibration and several depth/colour modes, what the SDK
returns for 2-D -> 3-D, 3-D -> 2-D and depth-pixel -> colour-pixel conversions at points near
the image corners and the centre, including the points it calls invalid.
"""

import json
import sys

import numpy as np
import pyk4a
from calibration_helpers import SDK_UT_CALIBRATION, as_rational_6kt
from pyk4a.calibration import CalibrationType as CT

MODES = [
    ("NFOV_UNBINNED", "720P"),
    ("NFOV_2X2BINNED", "1080P"),
    ("WFOV_2X2BINNED", "1440P"),
    ("WFOV_UNBINNED", "1536P"),
    ("PASSIVE_IR", "2160P"),
    ("NFOV_UNBINNED", "3072P"),
]
DEPTH_SIZES = {
    "NFOV_UNBINNED": (640, 576),
    "NFOV_2X2BINNED": (320, 288),
    "WFOV_2X2BINNED": (512, 512),
    "WFOV_UNBINNED": (1024, 1024),
    "PASSIVE_IR": (1024, 1024),
}
COLOR_SIZES = {
    "720P": (1280, 720),
    "1080P": (1920, 1080),
    "1440P": (2560, 1440),
    "1536P": (2048, 1536),
    "2160P": (3840, 2160),
    "3072P": (4096, 3072),
}


def probe_pixels(w, h):
    """Corners, edge midpoints, points a little inside the corners, and the centre."""
    xs = [0.0, 0.25 * (w - 1), 0.5 * (w - 1), w - 1.0]
    ys = [0.0, 0.25 * (h - 1), 0.5 * (h - 1), h - 1.0]
    pts = [(x, y) for x in xs for y in ys]
    pts += [(7.5, 11.25), (w - 9.0, 13.5), (12.0, h - 10.5), (w - 15.5, h - 6.0)]
    pts += [(0.3 * w, 0.7 * h), (0.83 * w, 0.21 * h)]
    return pts


def call(fn, *args):
    try:
        return [float(v) for v in fn(*args)]
    except ValueError:  # pyk4a raises ValueError when the SDK reports valid == 0
        return None


def mode_rows(text, modes):
    out = []
    for depth_mode, color_res in modes:
        cal = pyk4a.Calibration.from_raw(
            text,
            getattr(pyk4a.DepthMode, depth_mode),
            getattr(pyk4a.ColorResolution, "RES_" + color_res),
        )
        entry = {"depth_mode": depth_mode, "color_resolution": color_res}
        entry["depth_camera_matrix"] = cal.get_camera_matrix(CT.DEPTH).tolist()
        entry["color_camera_matrix"] = cal.get_camera_matrix(CT.COLOR).tolist()
        rows = []
        for depth_mm in (1000.0, 2345.0):
            for px in probe_pixels(*DEPTH_SIZES[depth_mode]):
                rows.append(
                    {
                        "pixel": list(px),
                        "depth": depth_mm,
                        "point": call(cal.convert_2d_to_3d, px, depth_mm, CT.DEPTH),
                        "color_point": call(cal.convert_2d_to_3d, px, depth_mm, CT.DEPTH, CT.COLOR),
                    }
                )
        for row in rows:
            row["color_pixel"] = (
                None
                if row["color_point"] is None
                else call(cal.convert_3d_to_2d, row["color_point"], CT.COLOR)
            )
        entry["depth_2d"] = rows
        crow = []
        for px in probe_pixels(*COLOR_SIZES[color_res]):
            crow.append(
                {
                    "pixel": list(px),
                    "depth": 1500.0,
                    "point": call(cal.convert_2d_to_3d, px, 1500.0, CT.COLOR),
                }
            )
        entry["color_2d"] = crow
        out.append(entry)
    return out


def main(path, out_path):
    with open(path) as f:
        text = f.read()
    out = {"calibration": path.rsplit("/", 1)[-1]}
    out["modes"] = mode_rows(text, MODES)
    # The same device with the early-device lens model (see calibration_helpers.as_rational_6kt).
    out["rational_6kt_modes"] = mode_rows(
        as_rational_6kt(text), [("NFOV_UNBINNED", "720P"), ("WFOV_2X2BINNED", "3072P")]
    )
    # Colour intrinsics of the SDK's unit-test calibration, a legacy 16:9 one, in every mode.
    legacy = {}
    for res in COLOR_SIZES:
        cal = pyk4a.Calibration.from_raw(
            SDK_UT_CALIBRATION,
            pyk4a.DepthMode.NFOV_UNBINNED,
            getattr(pyk4a.ColorResolution, "RES_" + res),
        )
        legacy[res] = cal.get_camera_matrix(CT.COLOR).tolist()
    out["sdk_ut_legacy_color_camera_matrix"] = legacy

    # MetricRadius: normalised points on rays whose radius straddles each camera's limit.
    cal = pyk4a.Calibration.from_raw(
        text, pyk4a.DepthMode.WFOV_UNBINNED, pyk4a.ColorResolution.RES_3072P
    )
    radius = []
    rng = np.random.default_rng(7)
    for cam, name in ((CT.DEPTH, "depth"), (CT.COLOR, "color")):
        for r in np.linspace(1.60, 1.80, 21):
            theta = rng.uniform(0, 2 * np.pi)
            point = [float(r * np.cos(theta) * 800.0), float(r * np.sin(theta) * 800.0), 800.0]
            radius.append(
                {"camera": name, "point": point, "pixel": call(cal.convert_3d_to_2d, point, cam)}
            )
    out["metric_radius"] = {
        "depth_mode": "WFOV_UNBINNED",
        "color_resolution": "3072P",
        "rows": radius,
    }

    # Which pixels of the WFOV_UNBINNED depth image the SDK can unproject (every 8th pixel).
    step = 8
    valid = np.zeros((1024 // step, 1024 // step), dtype=bool)
    for j in range(valid.shape[0]):
        for i in range(valid.shape[1]):
            valid[j, i] = (
                call(cal.convert_2d_to_3d, (float(i * step), float(j * step)), 1000.0, CT.DEPTH)
                is not None
            )
    out["wfov_unbinned_valid_every_8th"] = {
        "step": step,
        "shape": list(valid.shape),
        "packbits_hex": np.packbits(valid.ravel()).tobytes().hex(),
    }
    # Written to a file, not stdout: the SDK logs to stdout (e.g. its Rational6KT warning).
    with open(out_path, "w") as f:
        json.dump(out, f, separators=(",", ":"))
        f.write("\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
