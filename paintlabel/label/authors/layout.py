"""The authors' released dataset layout, its ids and its 4:1:1 split (docs/authors_dataset.md).

Their loader (github.com/thomasweng15/cloth-segmentation, ``network-training/data_loader.py``)
reads one flat folder: an id is the part of ``rgb_<id>.png`` after the first ``_``, and each
id has ``<id>_depth.npy`` and ``<id>_labels_{red,yellow,green}.png`` beside it. Other files
in the folder (their ``<id>_variance.npy``, sub-folders) are not part of a capture and are
left alone, as their loader leaves them.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

from paintlabel.errors import PaintlabelError
from schemas.labels import SPLITS

# the label PNGs' colours, in the order of the labels/1 mask channels (corner, outer edge,
# inner edge): the paint's colours
LABEL_COLORS = ("red", "yellow", "green")
ROLES = ("rgb", "depth", *LABEL_COLORS)
# a split that the 4:1:1 rule would not give (an exported paintlabel dataset): not part of
# the authors' layout, and their loader, which lists only rgb_* files, never sees it
SPLITS_FILE = "paintlabel_splits.json"

_PATTERNS = (
    (re.compile(r"rgb_([^_]+)\.png"), "rgb"),
    (re.compile(r"([^_]+)_depth\.npy"), "depth"),
    (re.compile(r"([^_]+)_labels_(red|yellow|green)\.png"), None),  # the colour is the role
)
_INT32_MAX = 2**31 - 1  # labels/1 keeps an id as its capture_index (int32)


def file_name(role: str, capture_id: int | str) -> str:
    if role == "rgb":
        return f"rgb_{capture_id}.png"
    if role == "depth":
        return f"{capture_id}_depth.npy"
    return f"{capture_id}_labels_{role}.png"


@dataclass(frozen=True)
class CaptureFiles:
    """One id's five files."""

    id: int
    folder: Path

    def path(self, role: str) -> Path:
        return self.folder / file_name(role, self.id)


def _parse_id(text: str, path: Path) -> int:
    if not text.isdecimal() or not text.isascii():
        raise PaintlabelError(f"id {text!r} is not a whole number (paintlabel keeps the "
                              "authors' ids as capture_index)", path)
    if text != str(int(text)):
        raise PaintlabelError(f"id {text!r} has leading zeros (paintlabel keeps ids as numbers "
                              f"and would write it back as {int(text)})", path)
    if int(text) > _INT32_MAX:
        raise PaintlabelError(f"id {text} does not fit capture_index (int32)", path)
    return int(text)


def scan(folder: Path) -> list[CaptureFiles]:
    """The folder's captures in id order; PaintlabelError naming the first file that is
    missing (the smallest id lacking one) or misnamed."""
    if not folder.exists():
        raise PaintlabelError("no such folder", folder)
    if not folder.is_dir():
        raise PaintlabelError("not a folder (the authors' layout is a folder of rgb_<id>.png, "
                              "<id>_depth.npy and <id>_labels_{red,yellow,green}.png)", folder)
    try:
        names = sorted(entry.name for entry in folder.iterdir() if entry.is_file())
    except OSError as exc:
        raise PaintlabelError(f"cannot list the folder ({exc.strerror})", folder) from None
    found: dict[int, set[str]] = {}
    for name in names:
        for pattern, role in _PATTERNS:
            match = pattern.fullmatch(name)
            if match:
                capture_id = _parse_id(match[1], folder / name)
                found.setdefault(capture_id, set()).add(role or match[2])
                break
    if not found:
        raise PaintlabelError("no rgb_<id>.png, <id>_depth.npy or <id>_labels_*.png files: not "
                              "a folder in the authors' layout", folder)
    for capture_id in sorted(found):
        missing = [role for role in ROLES if role not in found[capture_id]]
        if missing:
            present = [file_name(role, capture_id) for role in ROLES
                       if role in found[capture_id]]
            listed = ", ".join(present[:-1]) + " and " * (len(present) > 1) + present[-1]
            raise PaintlabelError(f"missing (id {capture_id} has {listed}; every id needs "
                                  "rgb_<id>.png, <id>_depth.npy and the three "
                                  "<id>_labels_{red,yellow,green}.png)",
                                  folder / file_name(missing[0], capture_id))
    return [CaptureFiles(capture_id, folder) for capture_id in sorted(found)]


def rule_counts(total: int) -> tuple[int, int, int]:
    """(train, validation, test) sizes of ``total`` ids in id order under the 4:1:1 rule.

    The authors' loader reads, of its list of n ids, ``int(n/6*4)`` for train and
    ``v = int(n/6)`` each for validation and test, from positions ``4v`` and ``5v``. That
    partitions the ids only when n is a multiple of 6; otherwise its train overlaps
    validation and the last ``n % 6`` ids are read by no phase. Here validation and test
    start where theirs do, train is the ids before (their train less what it shares with
    validation), and test takes the leftover ids too, so every id is in exactly one split;
    fewer than 6 ids are all train, as their loader has them."""
    per_sixth = total // 6
    if per_sixth == 0:
        return total, 0, 0
    return 4 * per_sixth, per_sixth, total - 5 * per_sixth


RULE = {
    "kind": "consecutive ids (the authors' 4:1:1)",
    "ratios": {"train": 4, "validation": 1, "test": 1},
    "order": "ids sorted as numbers",
    "rule": "v = n // 6 of n ids: train the first 4v, validation the next v, test the rest "
            "(fewer than 6 ids: all train)",
}


def rule_splits(ids: list[int]) -> dict[str, list[int]]:
    train, validation, _ = rule_counts(len(ids))
    return {"train": ids[:train], "validation": ids[train:train + validation],
            "test": ids[train + validation:]}


def folder_splits(folder: Path, ids: list[int]) -> tuple[dict[str, list[int]], dict]:
    """The folder's split (its ``paintlabel_splits.json`` if it has one, else the 4:1:1 rule
    on its sorted ids) and the rule's description for the dataset's metadata."""
    path = folder / SPLITS_FILE
    if not path.is_file():
        return rule_splits(ids), RULE
    return read_splits_file(path, ids), {
        "kind": f"as listed in {SPLITS_FILE}", "file": SPLITS_FILE,
        "ratios": RULE["ratios"], "order": RULE["order"]}


def read_splits_file(path: Path, ids: list[int]) -> dict[str, list[int]]:
    try:
        table = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) else "not JSON"
        raise PaintlabelError(f"unreadable split file ({reason})", path) from None
    if not isinstance(table, dict):
        raise PaintlabelError("the split file is not a JSON object", path)
    known = set(ids)
    seen: dict[int, str] = {}
    splits = {}
    for split in SPLITS:
        listed = table.get(split)
        if not isinstance(listed, list) or not all(
                isinstance(i, int) and not isinstance(i, bool) for i in listed):
            raise PaintlabelError(f"key {split!r} must be a list of ids", path)
        for capture_id in listed:
            if capture_id in seen:
                raise PaintlabelError(f"id {capture_id} is in both {seen[capture_id]} and "
                                      f"{split}", path)
            if capture_id not in known:
                raise PaintlabelError(f"lists id {capture_id}, which has no "
                                      f"{file_name('rgb', capture_id)}", path)
            seen[capture_id] = split
        splits[split] = sorted(listed)
    left = sorted(known - set(seen))
    if left:
        raise PaintlabelError(f"id {left[0]} of the folder is in no split", path)
    return splits


def splits_file_text(splits: dict[str, list[int]]) -> str:
    """The split file: one line per split, so that it stays readable at thousands of ids."""
    lines = ['{', '  "comment": "written by paintlabel export-dataset: the split of this '
             'folder, which paintlabel import reads instead of the 4:1:1 rule on sorted ids; '
             'the authors\' loader ignores this file",']
    lines += [f'  "{split}": {json.dumps(splits[split])}' + ("," if split != SPLITS[-1] else "")
              for split in SPLITS]
    return "\n".join([*lines, "}", ""])
