"""``paintlabel export RUN``: the run's best weights as ``RUN/model.onnx``."""

from __future__ import annotations

import json
from pathlib import Path

import torch

from paintlabel.errors import PaintlabelError
from paintlabel.io.atomic import atomic_path, atomic_write_bytes
from paintlabel.train.config import from_dict
from paintlabel.train.preprocess import input_shape
from paintlabel.train.unet import build_model


def load_run(run: Path, device: str = "cpu"):
    """(model ready for inference, TrainConfig) of a run folder; PaintlabelError if it is
    not one."""
    from paintlabel.train.loop import RUN_FORMAT

    run = Path(run)
    path = run / "model.pt"
    if not path.is_file():
        raise PaintlabelError("not a paintlabel run folder (no model.pt)", run)
    try:
        saved = torch.load(path, map_location=device, weights_only=False)
    except Exception as exc:  # torch raises many kinds for a bad file
        raise PaintlabelError(f"unreadable model.pt ({exc.__class__.__name__})", path) from None
    if not isinstance(saved, dict) or saved.get("format") != RUN_FORMAT:
        raise PaintlabelError("run folder from another paintlabel version (model format "
                              f"{saved.get('format') if isinstance(saved, dict) else '?'}, "
                              f"this paintlabel reads {RUN_FORMAT})", run)
    config = from_dict(saved["config"], source=str(path))
    model = build_model(config.network)
    model.load_state_dict(saved["state_dict"])
    model.input_shape = tuple(saved.get("input_shape") or input_shape((576, 640),
                                                                       config.preprocess))
    return model.to(device).for_inference(), config


def export_onnx(run: Path) -> Path:
    model, config = load_run(run)
    shape = model.input_shape
    example = torch.zeros(1, 1, *shape)
    target = Path(run) / "model.onnx"
    with atomic_path(target) as temporary:
        torch.onnx.export(model, (example,), temporary, input_names=["depth"],
                          output_names=["logits"], opset_version=17, dynamo=False,
                          dynamic_axes={"depth": {0: "batch"}, "logits": {0: "batch"}})
    atomic_write_bytes(Path(run) / "onnx.json", (json.dumps(
        {"input": "depth", "shape": [1, 1, *shape], "output": "logits",
         "preprocess": config.to_dict()["preprocess"]}, indent=2) + "\n").encode())
    return target
