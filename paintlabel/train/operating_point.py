"""A run's operating point: ``thresholds.json``, one probability threshold per class.

``paintlabel train`` chooses them on the validation split (docs/contracts.md, "Run folder");
``export`` copies them into ``onnx.json`` and ``predict`` reads them. Torch-free, so that
inference from a model folder needs no PyTorch.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from paintlabel.errors import PaintlabelError
from schemas.labels import MASK_CLASSES

THRESHOLDS_FILE = "thresholds.json"
DEFAULT_THRESHOLD = 0.5  # a run without thresholds.json (trained before they were chosen)


def thresholds_document(thresholds: dict[str, float], criterion: dict[str, str]) -> dict:
    """thresholds.json's content: the operating point chosen on the validation split."""
    return {**{name: thresholds[name] for name in MASK_CLASSES}, "chosen_on": "validation",
            "criterion": criterion}


def check_thresholds(values: object, source: Path) -> dict[str, float]:
    """{class: threshold} from a table holding one probability in (0, 1) per class."""
    try:
        values = {name: values[name] for name in MASK_CLASSES}  # type: ignore[index]
    except (KeyError, TypeError) as exc:
        raise PaintlabelError(f"no threshold for every class ({exc.__class__.__name__}: "
                              f"{exc})", source) from None
    for name, value in values.items():
        if (isinstance(value, bool) or not isinstance(value, (int, float))
                or not math.isfinite(value) or not 0 < value < 1):
            raise PaintlabelError(f"key {name!r}: must be a probability in (0, 1) (got "
                                  f"{value!r})", source)
    return {name: float(value) for name, value in values.items()}


def load_thresholds(run: Path) -> tuple[dict[str, float], bool]:
    """({class: probability threshold}, whether the run has thresholds.json): a run trained
    before the operating point was chosen is read at 0.5 for every class."""
    path = Path(run) / THRESHOLDS_FILE
    if not path.is_file():
        return dict.fromkeys(MASK_CLASSES, DEFAULT_THRESHOLD), False
    try:
        document = json.loads(path.read_text())
    except ValueError as exc:
        raise PaintlabelError(f"unreadable {THRESHOLDS_FILE} ({exc.__class__.__name__}: "
                              f"{exc})", path) from None
    return check_thresholds(document, path), True
