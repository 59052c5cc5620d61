"""Depth of another Azure Kinect camera mode than the model's: one clear line, exit 2,
nothing written — not a prediction on a crop that is another part of a wider view.

The shipped model is cropped to the workspace of an NFOV_UNBINNED image (640 x 576); its
crop fits in a WFOV_UNBINNED image (1024 x 1024) too, so the crop and input-shape checks
alone let such an image through and ``predict`` exited 0 on it (issue 15, item 7).
"""

from __future__ import annotations

import numpy as np
import pytest

from paintlabel.errors import PaintlabelError
from paintlabel.io.png import encode_png
from paintlabel.models import default_model
from paintlabel.predict import load_segmenter
from paintlabel.predict.segmenter import camera_mode, probabilities
from paintlabel.train.config import DEFAULT_CROP, Preprocess
from tests.conftest import REPO
from tests.helpers import assert_clean_error, assert_nothing_written, run_cli

pytest.importorskip("onnxruntime")
SHIPPED = default_model(REPO / "paintlabel" / "models")


def table(height: int, width: int) -> np.ndarray:
    """A plain table 0.7 m away with a little noise: valid depth of any size."""
    rng = np.random.default_rng(0)
    return (700 + rng.integers(-2, 3, (height, width))).astype(np.uint16)


def test_a_wfov_png_is_refused_by_the_nfov_model(tmp_path):
    png = tmp_path / "wide.png"
    png.write_bytes(encode_png(table(1024, 1024)))
    out = tmp_path / "out"
    assert_clean_error(run_cli("predict", png, "--model", SHIPPED, "--out", out),
                       "wide.png", "1024x1024", "WFOV_UNBINNED", "NFOV_UNBINNED depth (640x576)")
    assert_nothing_written(out)


def test_a_wfov_recording_is_refused_by_the_nfov_model(make_recording, tmp_path):
    recording = make_recording("wide", captures=2, depth_mode="WFOV_UNBINNED")
    out = tmp_path / "out"
    assert_clean_error(run_cli("predict", recording, "--model", SHIPPED, "--out", out),
                       "wide.mkv", "1024x1024", "WFOV_UNBINNED")
    assert_nothing_written(out)


def test_only_the_models_own_mode_among_the_kinect_sizes():
    segmenter = load_segmenter(SHIPPED)
    assert camera_mode(segmenter.preprocess, segmenter.input_shape) == "NFOV_UNBINNED"
    assert probabilities(segmenter, table(576, 640)).shape == (3, 576, 640)
    with pytest.raises(PaintlabelError, match="WFOV_UNBINNED image: this model takes "
                                              "NFOV_UNBINNED"):
        probabilities(segmenter, table(1024, 1024))
    # too small for the crop: refused as before, by the crop check
    with pytest.raises(PaintlabelError, match="smaller than the network's crop"):
        probabilities(segmenter, table(512, 512))
    # a size no Azure Kinect mode has (another camera, a resized image) is not judged by
    # mode: the crop and the input shape decide, as before
    assert probabilities(segmenter, table(600, 700)).shape == (3, 600, 700)


@pytest.mark.parametrize(("preprocess", "shape", "mode"), [
    (Preprocess(), (243, 255), "NFOV_UNBINNED"),  # the workspace crop, stride 2
    (Preprocess(crop=None, stride=4), (72, 80), "NFOV_2X2BINNED"),  # the whole 320 x 288
    (Preprocess(crop=None, stride=2), (256, 256), "WFOV_2X2BINNED"),
    (Preprocess(crop=None, stride=2), (512, 512), "WFOV_UNBINNED"),
    (Preprocess(crop=(0, 0, 600, 900), stride=2), (300, 450), "WFOV_UNBINNED"),
    (Preprocess(crop=None, stride=2), (100, 100), None),  # 200 x 200: no Kinect mode
])
def test_the_camera_mode_a_models_preprocessing_implies(preprocess, shape, mode):
    assert DEFAULT_CROP == (45, 65, 486, 510)
    assert camera_mode(preprocess, shape) == mode
