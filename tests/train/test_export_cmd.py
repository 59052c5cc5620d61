"""``paintlabel export RUN`` as a user runs it: RUN/model.onnx and RUN/onnx.json from the
run's best weights, an ONNX model that computes what the PyTorch one does, and one clear
line (nothing written) for what is not a run folder."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import torch

from paintlabel.errors import PaintlabelError
from paintlabel.train.export import export_onnx
from paintlabel.train.run_folder import load_run
from tests.helpers import assert_clean_error, run_cli


def test_export_writes_a_model_folder_that_agrees_with_torch(tiny_run, tmp_path):
    ort = pytest.importorskip("onnxruntime")
    source, _ = tiny_run
    copy = tmp_path / "run"
    shutil.copytree(source, copy)  # the package's run is shared: export into a copy
    for name in ("model.onnx", "onnx.json"):  # what train exported: export must redo it
        (copy / name).unlink()
    result = run_cli("export", copy)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == f"wrote {copy / 'model.onnx'}"
    model, config = load_run(copy)
    card = json.loads((copy / "onnx.json").read_text())
    assert card["shape"] == [1, 1, *model.input_shape]
    assert card["input"] == "depth" and card["output"] == "logits"
    assert card["preprocess"] == config.to_dict()["preprocess"]
    # the run's operating point, so predict on the model folder alone selects alike
    chosen = json.loads((copy / "thresholds.json").read_text())
    assert card["thresholds"] == {name: chosen[name] for name in card["thresholds"]}
    assert set(card["thresholds"]) == {"corner", "outer_edge", "inner_edge"}
    assert card["thresholds_from"] == "thresholds.json"
    # a batch of 3 although exported with 1: the batch axis is dynamic
    x = np.random.default_rng(1).random((3, 1, *model.input_shape)).astype(np.float32)
    session = ort.InferenceSession(str(copy / "model.onnx"))
    logits = session.run(None, {"depth": x})[0]
    with torch.no_grad():
        expected = model(torch.from_numpy(x)).numpy()
    assert logits.shape == expected.shape == (3, 3, *model.input_shape)
    assert np.abs(logits - expected).max() < 1e-4
    # exporting again gives the same files: the run folder is a reproducible model folder
    # (in this process: each command line pays for importing torch)
    before = {name: (copy / name).read_bytes() for name in ("model.onnx", "onnx.json")}
    export_onnx(copy)
    assert before == {name: (copy / name).read_bytes() for name in ("model.onnx", "onnx.json")}


def test_export_of_what_is_not_a_run_is_one_line_and_writes_nothing(tiny_run, tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    assert_clean_error(run_cli("export", empty), "not a paintlabel run folder: no model.pt "
                                                 "(paintlabel train writes one)")
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "model.pt").write_bytes(b"not a torch file")
    assert_clean_error(run_cli("export", broken), "unreadable model.pt")
    # the same errors reach the command line; checked here without another torch import
    with pytest.raises(PaintlabelError, match="not a paintlabel run folder"):
        export_onnx(tmp_path / "missing")
    old = tmp_path / "old"
    old.mkdir()
    saved = torch.load(tiny_run[0] / "model.pt", weights_only=False)
    torch.save({**saved, "format": 0}, old / "model.pt")
    with pytest.raises(PaintlabelError, match="another paintlabel version"):
        export_onnx(old)
    for folder in (empty, broken, old):
        assert sorted(p.name for p in folder.iterdir()) == sorted(
            [] if folder is empty else ["model.pt"])
    assert not (tmp_path / "missing").exists()
