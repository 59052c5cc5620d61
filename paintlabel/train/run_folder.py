"""The run folder's format, and loading a trained network from one.

``paintlabel train`` writes the folder (see docs/contracts.md); ``export``, ``predict`` and
the grasp evaluation read it through :func:`load_run`, so its format is known in one place.
"""

from __future__ import annotations

from pathlib import Path

import torch

from paintlabel.errors import PaintlabelError
from paintlabel.train.config import TrainConfig, from_dict
from paintlabel.train.preprocess import input_shape
from paintlabel.train.unet import build_model

RUN_FORMAT = 1  # run folders of another format are refused by --resume and predict
def read_model_pt(path: Path, run: Path, device: str = "cpu") -> tuple[dict, TrainConfig]:
    """(the saved dict, its TrainConfig) of a run's ``model.pt`` (the best weights) at
    ``path``; PaintlabelError if it is missing or of another format (naming ``run``, what
    the user gave) or unreadable (naming the file)."""
    path = Path(path)
    if not path.is_file():
        raise PaintlabelError("not a paintlabel run folder: no model.pt (paintlabel train "
                              "writes one)", run)
    try:
        saved = torch.load(path, map_location=device, weights_only=False)
    except Exception as exc:  # torch raises many kinds for a bad file
        raise PaintlabelError(f"unreadable model.pt ({exc.__class__.__name__})", path) from None
    if not isinstance(saved, dict) or saved.get("format") != RUN_FORMAT:
        raise PaintlabelError("run folder from another paintlabel version (model format "
                              f"{saved.get('format') if isinstance(saved, dict) else '?'}, "
                              f"this paintlabel reads {RUN_FORMAT})", run)
    return saved, from_dict(saved["config"], source=str(path))


def load_run(run: Path, device: str = "cpu") -> tuple[torch.nn.Module, TrainConfig]:
    """(model ready for inference, TrainConfig) of a run folder; PaintlabelError if it is
    not one."""
    saved, config = read_model_pt(Path(run) / "model.pt", run, device)
    model = build_model(config.network)
    model.load_state_dict(saved["state_dict"])
    model.input_shape = tuple(saved.get("input_shape") or input_shape((576, 640),
                                                                       config.preprocess))
    return model.to(device).for_inference(), config
