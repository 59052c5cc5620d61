"""A tiny trained run (PyTorch), the model folder exported from it, and a Python that cannot
import torch: what the two inference backends are compared on."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from paintlabel.io.png import encode_png


@pytest.fixture(scope="package")
def tiny_run(tmp_path_factory) -> tuple[Path, Path]:
    """(run folder, its workspace): 2 epochs of a 4-channel U-Net on a synthetic recording,
    exported (model.pt, thresholds.json, model.onnx, onnx.json)."""
    pytest.importorskip("torch")
    pytest.importorskip("onnxruntime")
    from paintlabel.train.loop import train
    from tests.train.conftest import make_tiny_dataset, tiny_config

    workspace = tmp_path_factory.mktemp("predict-ws")
    dataset = make_tiny_dataset(workspace)
    out = workspace / "runs" / "tiny"
    train(tiny_config(dataset, out))
    return out, workspace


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
def frames(tiny_run) -> Path:
    return tiny_run[1] / "frames" / "tiny"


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
    """Environment for a subprocess in which ``import torch`` raises ImportError: a ``torch``
    package that refuses, first on PYTHONPATH (checked to take effect)."""
    blocker = tmp_path_factory.mktemp("no-torch")
    (blocker / "torch").mkdir()
    (blocker / "torch" / "__init__.py").write_text(
        'raise ImportError("torch is blocked in this test")\n')
    path = os.pathsep.join(filter(None, [str(blocker), os.environ.get("PYTHONPATH")]))
    env = {**os.environ, "PYTHONPATH": path}
    check = subprocess.run([sys.executable, "-c", "import torch"], env=env,
                           capture_output=True, text=True)
    assert check.returncode != 0 and "torch is blocked" in check.stderr, check.stderr
    return {"PYTHONPATH": path}
