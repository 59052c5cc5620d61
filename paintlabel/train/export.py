"""``paintlabel export RUN``: the run's best weights as ``RUN/model.onnx`` and ``RUN/onnx.json``:
the run folder is then a model folder too (docs/contracts.md), which ``predict`` runs in ONNX
Runtime where PyTorch is absent."""

from __future__ import annotations

import json
from pathlib import Path

import torch

from paintlabel.io.atomic import atomic_path, atomic_write_bytes
from paintlabel.train.operating_point import load_thresholds
from paintlabel.train.run_folder import load_run


def export_onnx(run: Path) -> Path:
    model, config = load_run(run)
    shape = model.input_shape
    example = torch.zeros(1, 1, *shape)
    target = Path(run) / "model.onnx"
    with atomic_path(target) as temporary:
        torch.onnx.export(model, (example,), temporary, input_names=["depth"],
                          output_names=["logits"], opset_version=17, dynamo=False,
                          dynamic_axes={"depth": {0: "batch"}, "logits": {0: "batch"}})
    thresholds, chosen = load_thresholds(run)  # on sigmoid(logits); 0.5 for a run without
    # format: the model folder's (paintlabel.predict.model_folder reads it without torch)
    atomic_write_bytes(Path(run) / "onnx.json", (json.dumps(
        {"format": 1, "input": "depth", "shape": [1, 1, *shape], "output": "logits",
         "preprocess": config.to_dict()["preprocess"], "thresholds": thresholds,
         "thresholds_from": "thresholds.json" if chosen else "default"},
        indent=2) + "\n").encode())
    return target
