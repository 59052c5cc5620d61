"""The model folder exported from the tiny trained run (tests/conftest.py ``tiny_run``), its
frames and a depth PNG, and a Python that cannot import torch: what the two inference
backends are compared on."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from paintlabel.io.png import encode_png
from tests.helpers import blocked_import_env, tiny_simulated_workspace


@pytest.fixture(scope="package")
def model_folder(tiny_run, tmp_path_factory) -> Path:
    """The run's model.onnx and onnx.json alone in a folder: a model folder, no model.pt."""
    run, _ = tiny_run
    folder = tmp_path_factory.mktemp("models") / "tiny"
    folder.mkdir()
    for name in ("model.onnx", "onnx.json"):
        shutil.copy(run / name, folder / name)
    return folder


@pytest.fixture(scope="package")
def frames(tiny_dataset) -> Path:
    return tiny_dataset.parent / "frames" / "tiny"


@pytest.fixture
def depth_png(tmp_path, frames) -> Path:
    """The first capture's depth as a 16-bit PNG."""
    from paintlabel.predict.stage import depth_images

    name, depth = next(depth_images(frames))
    path = tmp_path / f"{name}.png"
    path.write_bytes(encode_png(depth))
    return path


@pytest.fixture(scope="package")
def no_torch(tmp_path_factory) -> dict[str, str]:
    """Environment for a subprocess in which ``import torch`` raises ImportError."""
    return blocked_import_env(tmp_path_factory.mktemp("no-torch"), "torch")


@pytest.fixture(scope="package")
def simulated(tmp_path_factory) -> dict[str, Path]:
    """A tiny simulated recording (3 captures; its depth camera's pose in the file's tags),
    its frames folder and its labels dataset — what the shipped model was trained on, and
    inputs that carry a camera pose: ``{"recording", "frames", "labels"}``."""
    return tiny_simulated_workspace(tmp_path_factory.mktemp("sim-ws"))
