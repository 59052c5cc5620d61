"""``paintlabel export-dataset --layout authors``: a labels/1 dataset -> a folder the authors'
training code reads, written under a temporary name and renamed into place when complete."""

from __future__ import annotations

import itertools
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from paintlabel.errors import PaintlabelError
from paintlabel.io.atomic import atomic_output_dir, check_output_dir
from paintlabel.io.png import decode_png
from paintlabel.label.authors import files
from paintlabel.label.authors.config import ExportDatasetConfig
from paintlabel.label.authors.layout import (
    LABEL_COLORS,
    SPLITS_FILE,
    file_name,
    rule_counts,
    splits_file_text,
)
from schemas.labels import SPLITS, split_shards
from schemas.parquet import iter_rows


@dataclass
class ExportSummary:
    dataset: Path
    out: Path
    ids: dict[str, list[int]]  # per split, the ids written
    renumbered: bool  # ids 0, 1, 2, ... rather than the rows' capture_index
    warnings: list[str] = field(default_factory=list)

    def line(self) -> str:
        parts = [f"{split} {len(ids)}" + (f" (ids {ids[0]}-{ids[-1]})" if ids else "")
                 for split, ids in self.ids.items()]
        total = sum(len(ids) for ids in self.ids.values())
        source = "numbered in split order" if self.renumbered else "their capture_index"
        return (f"exported {total} captures from {self.dataset} to {self.out} in the authors' "
                f"layout: {', '.join(parts)}; ids {source}")


def export_dataset(config: ExportDatasetConfig) -> ExportSummary:
    config.validate()
    dataset, out = Path(config.dataset), Path(config.out)
    shards, _ = split_shards(dataset)
    check_output_dir(out, config.overwrite)
    indices = {split: [row["capture_index"] for row in iter_rows(
        shards[split], ["capture_index"], batch_rows=4096)] for split in SPLITS}
    ids, renumbered = _ids(indices)
    convention = _depth_convention(dataset)
    if not any(ids.values()):
        raise PaintlabelError("the dataset has no captures to export", dataset)
    summary = ExportSummary(dataset, out, ids, renumbered)
    with atomic_output_dir(out, config.overwrite) as staging:
        for split in SPLITS:
            position = iter(ids[split])
            for shard in shards[split]:
                for row in iter_rows([shard], ["recording", "capture_index", "depth", "color",
                                               "mask"], batch_rows=16):
                    write_capture(staging, next(position), row, shard, convention)
        total = sum(len(split_ids) for split_ids in ids.values())
        if tuple(len(ids[split]) for split in SPLITS) != rule_counts(total):
            (staging / SPLITS_FILE).write_text(splits_file_text(ids))
            summary.warnings.append(
                f"the split ({', '.join(f'{s} {len(ids[s])}' for s in SPLITS)}) is not the "
                f"4:1:1 of {total} consecutive ids that paintlabel import would read; it is "
                f"kept in {SPLITS_FILE}, which paintlabel import reads and the authors' "
                "loader ignores")
    return summary


def _ids(indices: dict[str, list[int]]) -> tuple[dict[str, list[int]], bool]:
    """Each split's ids: the rows' own capture_index where it already increases through
    train, validation, test (a dataset imported from the authors' layout gets its ids
    back), else 0, 1, 2, ... in that order. Either way a re-import's sort by id gives the
    splits back in order."""
    order = [index for split in SPLITS for index in indices[split]]
    if order and order[0] >= 0 and all(a < b for a, b in itertools.pairwise(order)):
        return indices, False
    ids, start = {}, 0
    for split in SPLITS:
        ids[split] = list(range(start, start + len(indices[split])))
        start += len(indices[split])
    return ids, True


def _depth_convention(dataset: Path) -> str:
    """How to make metres: as the imported folder's were (meta/info.json's ``depth_metres``,
    when every source agrees on one), else the float32 nearest to mm / 1000."""
    try:
        sources = json.loads((dataset / "meta" / "info.json").read_text()).get("sources")
        names = {source.get("depth_metres") for source in sources}
    except (OSError, ValueError, AttributeError, TypeError):
        return files.NEAREST
    return names.pop() if len(names) == 1 and names <= files.METRES_FROM_MM.keys() \
        else files.NEAREST


def write_capture(folder: Path, capture_id: int, row: dict, shard: Path,
                  convention: str = files.NEAREST) -> None:
    """One row's five files. The color is written as its bytes (labels/1 color is a PNG),
    so that importing the folder again gives the same bytes."""
    where = f"capture {row['recording']}:{row['capture_index']}"
    depth = _decoded(row, "depth", shard, where)
    if depth.dtype != np.uint16 or depth.ndim != 2:
        raise PaintlabelError(f"{where}: depth is not a 16-bit single-channel PNG", shard)
    mask = _decoded(row, "mask", shard, where)
    if mask.dtype != np.uint8 or mask.ndim != 3 or mask.shape[2] != 3:
        raise PaintlabelError(f"{where}: mask is not an 8-bit RGB PNG", shard)
    color = _decoded(row, "color", shard, where)
    for name, image in (("mask", mask), ("color", color)):
        if image.shape[:2] != depth.shape:
            raise PaintlabelError(f"{where}: {name} is {image.shape[0]}x{image.shape[1]}, "
                                  f"depth {depth.shape[0]}x{depth.shape[1]}", shard)
    (folder / file_name("rgb", capture_id)).write_bytes(row["color"]["bytes"])
    (folder / file_name("depth", capture_id)).write_bytes(
        files.npy_bytes(files.depth_metres(depth, convention)))
    for colour, data in zip(LABEL_COLORS, files.label_pngs(mask), strict=True):
        (folder / file_name(colour, capture_id)).write_bytes(data)


def _decoded(row: dict, column: str, shard: Path, where: str) -> np.ndarray:
    data = (row.get(column) or {}).get("bytes")
    problem = "missing" if data is None else files.png_problem(data)
    image = decode_png(data) if problem is None else None
    if image is None:
        raise PaintlabelError(f"{where}: {column} is {problem or 'a PNG OpenCV cannot decode'}",
                              shard)
    return image
