"""The model folder: what inference needs, without PyTorch.

A *model folder* is any folder holding ``model.onnx`` and ``onnx.json`` (docs/contracts.md):
a run folder after ``paintlabel export`` is one, and so is each model shipped in
:mod:`paintlabel.models`. ``onnx.json`` says the ONNX input's name and shape, the output's
name, the preprocessing to apply before it and the thresholds to read it at; this module
reads it (and a run's ``thresholds.json``) with numpy and the standard library only.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from paintlabel.config import from_table
from paintlabel.errors import PaintlabelError
from paintlabel.train.config import Preprocess, saved_preprocess
from paintlabel.train.operating_point import (
    DEFAULT_THRESHOLD,
    THRESHOLDS_FILE,
    check_thresholds,
)
from schemas.labels import MASK_CLASSES

MODEL_FILE = "model.onnx"
MODEL_JSON = "onnx.json"
MODEL_FORMAT = 1  # onnx.json's "format"; written by paintlabel export (absent before: 1)


@dataclass(frozen=True)
class ModelSpec:
    """``onnx.json``: how to feed ``model.onnx`` and read its output."""

    input: str
    output: str
    input_shape: tuple[int, int]  # (H, W) of the prepared depth (shape [1, 1, H, W])
    preprocess: Preprocess
    thresholds: dict[str, float]
    thresholds_chosen: bool  # False: 0.5 each, no operating point was chosen


def is_model_folder(path: Path) -> bool:
    path = Path(path)
    return (path / MODEL_FILE).is_file() and (path / MODEL_JSON).is_file()


def read_model_json(folder: Path) -> ModelSpec:
    """The folder's ``onnx.json``; PaintlabelError naming the file and key if it is not
    usable."""
    path = Path(folder) / MODEL_JSON
    try:
        document = json.loads(path.read_text())
    except OSError as exc:
        raise PaintlabelError(f"cannot read {MODEL_JSON} ({exc.strerror or exc})", path) from None
    except ValueError as exc:
        raise PaintlabelError(f"unreadable {MODEL_JSON} ({exc.__class__.__name__}: {exc})",
                              path) from None
    if not isinstance(document, dict):
        raise PaintlabelError(f"{MODEL_JSON} must hold a JSON object", path)
    if document.get("format", MODEL_FORMAT) != MODEL_FORMAT:
        raise PaintlabelError(f"model folder from another paintlabel version (format "
                              f"{document.get('format')!r}, this paintlabel reads "
                              f"{MODEL_FORMAT})", path)
    for key in ("input", "output"):
        if not isinstance(document.get(key), str):
            raise PaintlabelError(f"key {key!r}: must be the ONNX tensor's name", path)
    shape = document.get("shape")
    if (not isinstance(shape, list) or len(shape) != 4 or shape[:2] != [1, 1]
            or not all(isinstance(v, int) and not isinstance(v, bool) and v > 0
                       for v in shape)):
        raise PaintlabelError(f"key 'shape': must be [1, 1, H, W] (got {shape!r})", path)
    if "preprocess" not in document:
        raise PaintlabelError("key 'preprocess': missing (the crop and stride the network "
                              "was trained with)", path)
    preprocess = from_table(Preprocess, saved_preprocess(document["preprocess"]), path,
                            prefix="preprocess.")
    try:
        preprocess.validate()
    except PaintlabelError as exc:
        raise PaintlabelError(f"key 'preprocess': {exc}", path) from None
    if "thresholds" in document:
        thresholds = check_thresholds(document["thresholds"], path)
        # written by paintlabel export since the format key; before it, a run with chosen
        # thresholds is told apart by them not all being the default
        source = document.get("thresholds_from")
        chosen = (source == THRESHOLDS_FILE if source is not None else
                  any(value != DEFAULT_THRESHOLD for value in thresholds.values()))
    else:  # exported before thresholds were chosen
        thresholds, chosen = dict.fromkeys(MASK_CLASSES, DEFAULT_THRESHOLD), False
    return ModelSpec(document["input"], document["output"], (shape[2], shape[3]), preprocess,
                     thresholds, chosen)
