"""The model shipped in ``paintlabel/models/``: small, described by a card whose figures are
the measured ones, run by ``predict`` without PyTorch, and finding a cloth's border."""

from __future__ import annotations

import json

import numpy as np
import pytest

from paintlabel.io.png import encode_png
from paintlabel.models import default_model
from paintlabel.predict.model_folder import read_model_json
from paintlabel.train.config import DEFAULT_CROP
from schemas.labels import MASK_CLASSES
from tests.conftest import REPO
from tests.helpers import run_cli

SHIPPED = REPO / "paintlabel" / "models"


def test_a_small_model_is_shipped_with_a_card_that_tells_its_measured_figures():
    folder = default_model(SHIPPED)
    assert (folder / "model.onnx").stat().st_size <= 10 * 10**6
    spec = read_model_json(folder)
    assert spec.thresholds_chosen and spec.preprocess.normalize == "height"
    card = (folder / "MODEL_CARD.md").read_text()
    assert "python bench/build_model.py" in card and "simulated" in card
    heldout = json.loads((folder / "heldout.json").read_text())
    for name in MASK_CLASSES:  # the card's held-out IoUs are the measured ones
        assert f"{heldout['scores'][name]['iou@val']:.3f}" in card, name
    assert f"{heldout['scores']['corner']['f1@20px@val']:.3f}" in card


def _flat_cloth_depth() -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """A table 0.7 m under the camera with a 22 cm square cloth lying on it (a 2 mm step)
    and a 3 cm bulge in its middle, with the sensor's noise; and where its regions are."""
    rng = np.random.default_rng(0)
    top, left, height, width = DEFAULT_CROP
    cy, cx, half = top + height // 2, left + width // 2, 110
    ys, xs = np.mgrid[0:576, 0:640]
    inside = (np.abs(ys - cy) < half) & (np.abs(xs - cx) < half)
    bulge = 30 * np.exp(-(((ys - cy) / 40.0) ** 2 + ((xs - cx) / 60.0) ** 2))
    depth = np.where(inside, 698 - bulge, 700.0) + rng.normal(0, 1.5, ys.shape)
    to_border = np.minimum(np.minimum(ys - (cy - half), cy + half - ys),
                           np.minimum(xs - (cx - half), cx + half - xs))
    near_corner = ((np.abs(np.abs(ys - cy) - half + 8) < 8)
                   & (np.abs(np.abs(xs - cx) - half + 8) < 8))
    regions = {"border": inside & (to_border < 12), "corners": inside & near_corner,
               "inner_ring": inside & (to_border >= 15) & (to_border < 30),
               "middle": inside & (to_border > 60),
               "table": ~inside & (to_border < -30) & (np.abs(ys - cy) < 230)
               & (np.abs(xs - cx) < 240)}
    return np.rint(depth).astype(np.uint16), regions


def test_predict_without_a_model_runs_the_shipped_one_and_finds_the_border(tmp_path, no_torch):
    pytest.importorskip("onnxruntime")
    depth, regions = _flat_cloth_depth()
    png = tmp_path / "flat.png"
    png.write_bytes(encode_png(depth))
    result = run_cli("predict", png, "--out", tmp_path / "p", env=no_torch)
    assert result.returncode == 0, result.stderr
    used = json.loads((tmp_path / "p" / "predict.json").read_text())
    assert used["backend"] == "onnxruntime" and used["model"] == str(default_model(SHIPPED))
    from paintlabel.io.png import decode_png

    maps = [decode_png((tmp_path / "p" / f"flat.{name}.png").read_bytes()).astype(float)
            for name in MASK_CLASSES]
    mean = {name: [m[where].mean() for m in maps] for name, where in regions.items()}
    corner, outer, inner = 0, 1, 2
    # the outer edge along the border, not on the cloth's middle or on the table
    assert mean["border"][outer] > 3 * max(mean["middle"][outer], mean["table"][outer], 10)
    # the inner edge just inside the border, not in the middle
    assert mean["inner_ring"][inner] > 3 * max(mean["middle"][inner], 10)
    # the corners at the square's corners, not along the rest of its border
    assert mean["corners"][corner] > 3 * max(mean["border"][corner], 10)
