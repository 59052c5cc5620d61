"""The models shipped inside paintlabel: what ``paintlabel predict INPUT`` runs without
``--model``.

Each model is a model folder ``<name>/`` beside this file — ``model.onnx``, ``onnx.json``
and ``MODEL_CARD.md`` (README.md here) — run with ONNX Runtime, so predicting with it needs
no PyTorch. :func:`default_model` says which one ``predict`` uses. The environment variable
``PAINTLABEL_MODELS_DIR`` points paintlabel at another folder of the same layout.
"""

from __future__ import annotations

import os
from pathlib import Path

from paintlabel import __version__
from paintlabel.errors import PaintlabelError

MODELS_ENV = "PAINTLABEL_MODELS_DIR"
DEFAULT_FILE = "DEFAULT"  # one line: the default model's name, where several are shipped
MODEL_FILES = ("model.onnx", "onnx.json")  # what makes a folder a model folder
PASS_MODEL = ("pass --model RUN_OR_MODEL_FOLDER (a paintlabel train run folder, or a folder "
              "with model.onnx and onnx.json)")


def models_dir() -> Path:
    """Where the shipped models lie: ``$PAINTLABEL_MODELS_DIR`` if set, else this package."""
    configured = os.environ.get(MODELS_ENV)
    return Path(configured) if configured else Path(__file__).resolve().parent


def shipped_models(directory: Path | None = None) -> list[str]:
    """The names of the model folders in ``directory`` (default :func:`models_dir`), sorted."""
    directory = models_dir() if directory is None else Path(directory)
    if not directory.is_dir():
        return []
    return sorted(entry.name for entry in directory.iterdir() if entry.is_dir()
                  and all((entry / name).is_file() for name in MODEL_FILES))


def default_model(directory: Path | None = None) -> Path:
    """The folder of the default shipped model: the one named in ``DEFAULT``, else the only
    one; PaintlabelError (one line, saying how to pass ``--model``) if none is shipped."""
    directory = models_dir() if directory is None else Path(directory)
    names = shipped_models(directory)
    where = "" if directory == Path(__file__).resolve().parent else f" (in {directory})"
    chosen = directory / DEFAULT_FILE
    if chosen.is_file():
        name = chosen.read_text().strip()
        if name not in names:
            raise PaintlabelError(f"{DEFAULT_FILE} names model {name!r}, which is not a model "
                                  f"folder here (shipped: {', '.join(names) or 'none'}); "
                                  f"{PASS_MODEL}", directory)
        return directory / name
    if not names:
        raise PaintlabelError(f"no model is shipped with paintlabel {__version__}{where}: "
                              f"{PASS_MODEL}")
    if len(names) > 1:
        raise PaintlabelError(f"several models are shipped ({', '.join(names)}) and no "
                              f"{DEFAULT_FILE} file names one{where}: {PASS_MODEL}")
    return directory / names[0]


__all__ = ["MODELS_ENV", "default_model", "models_dir", "shipped_models"]
