"""Shared test fixtures: small real recordings made with paintlabel's own writer."""

from __future__ import annotations

import os
from pathlib import Path

# headless MuJoCo rendering, before any test module imports mujoco
os.environ.setdefault("MUJOCO_GL", "egl")

import pytest

REPO = Path(__file__).resolve().parents[1]
DEVICE_CALIBRATION = REPO / "tests" / "fixtures" / "k4a" / "calibration.json"


@pytest.fixture
def device_calibration_text() -> str:
    """A real Azure Kinect's factory calibration (tests/fixtures/k4a/)."""
    return DEVICE_CALIBRATION.read_text()


@pytest.fixture
def make_recording(tmp_path):
    """Build a small synthetic recording: ``make_recording(name, captures=..., **layout)``."""
    from paintlabel.k4a.mkv_writer import RecordingLayout
    from paintlabel.simulate.synthetic import (
        SyntheticSpec,
        default_calibration_text,
        write_synthetic_recording,
    )

    def build(name: str = "rec", captures: int = 6, seed: int = 0, drop_color=(),
              drop_depth=(), **layout_options) -> Path:
        layout_options.setdefault("calibration", default_calibration_text())
        layout_options.setdefault("depth_mode", "NFOV_2X2BINNED")
        layout = RecordingLayout(**layout_options)
        spec = SyntheticSpec(captures=captures, layout=layout, seed=seed,
                             drop_color=tuple(drop_color), drop_depth=tuple(drop_depth))
        return write_synthetic_recording(tmp_path / f"{name}.mkv", spec)

    return build


# one tiny dataset and one tiny trained run per test process, shared by the train and predict
# tests (package scope at tests/: built when the first test asks, then reused)
@pytest.fixture(scope="package")
def tiny_dataset(tmp_path_factory) -> Path:
    """tests/tiny_training.py's labels/1 dataset; its workspace (``frames/tiny``,
    ``recordings/tiny.mkv``) is the folder above it."""
    from tests.tiny_training import make_tiny_dataset

    return make_tiny_dataset(tmp_path_factory.mktemp("tiny-ws"))


@pytest.fixture(scope="package")
def tiny_run(tiny_dataset, tmp_path_factory):
    """(run folder, TrainSummary): 2 epochs of a 4-channel U-Net on ``tiny_dataset``, exported
    (model.pt, thresholds.json, model.onnx, onnx.json). Shared: tests that change files in it
    work on a copy."""
    pytest.importorskip("torch")
    from paintlabel.train.loop import train
    from tests.tiny_training import tiny_config

    out = tmp_path_factory.mktemp("runs") / "tiny"
    return out, train(tiny_config(tiny_dataset, out))
