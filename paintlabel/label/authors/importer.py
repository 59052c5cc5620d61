"""``paintlabel import authors``: a folder in the authors' layout -> a labels/1 dataset, written
by the label stage's own pieces (ShardWriter, the stats, meta/info.json, the card's front
matter) into a folder that appears whole or not at all."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from paintlabel import __version__
from paintlabel.io.atomic import atomic_output_dir, check_output_dir
from paintlabel.io.png import encode_png
from paintlabel.label.authors import files
from paintlabel.label.authors.card import write_authors_card
from paintlabel.label.authors.config import ImportAuthorsConfig
from paintlabel.label.authors.layout import LABEL_COLORS, CaptureFiles, folder_splits, scan
from paintlabel.label.capture import LabeledCapture, labels_row
from paintlabel.label.card import splits_info, write_info
from paintlabel.label.stats import LabelStats
from schemas.labels import LABELS_V1, SPLITS
from schemas.parquet import ShardWriter

# what labels/1 calls the source of the labels (for `paintlabel label`, the paint thresholds)
PAINT_SOURCE = "the authors' label PNGs"


@dataclass
class ImportSummary:
    folder: Path
    out: Path
    rows: dict[str, int]
    split_rule: dict
    seconds: float = 0.0

    def line(self) -> str:
        total = sum(self.rows.values())
        split = self.split_rule.get("file") or "the authors' 4:1:1 rule on sorted ids"
        return (f"imported {total} captures from {self.folder} to {self.out}: train "
                f"{self.rows['train']}, validation {self.rows['validation']}, test "
                f"{self.rows['test']} (split: {split}) in {self.seconds:.1f} s")


def import_authors(config: ImportAuthorsConfig) -> ImportSummary:
    """Run the import; PaintlabelError (one line, naming the file) for a folder that is not
    in the layout, before or while anything is written (then nothing is left behind)."""
    config.validate()
    started = time.perf_counter()
    folder, out = Path(config.folder), Path(config.out)
    captures = scan(folder)
    by_id = {capture.id: capture for capture in captures}
    splits, rule = folder_splits(folder, list(by_id))
    check_output_dir(out, config.overwrite)
    recording = config.name or folder.resolve().name
    stats = LabelStats()
    conventions = set(files.METRES_FROM_MM)  # the depth conversions every file matches
    with atomic_output_dir(out, config.overwrite) as staging:
        data = staging / "data"
        data.mkdir()
        # recording facts: none is known (no calibration, modes, fps or pose), and the
        # contract reads an absent fact as unknown
        schema = LABELS_V1.schema({"paintlabel_version": __version__,
                                   "recordings": {recording: {}}, "paint": PAINT_SOURCE,
                                   "split_rule": rule})
        writers = {split: ShardWriter(data, split, schema, config.max_shard_bytes,
                                      config.row_group_rows,
                                      ["recording", "capture_index", "timestamp_us"])
                   for split in SPLITS}
        for split in SPLITS:
            for capture_id in splits[split]:
                result, pixels, matches = read_capture(by_id[capture_id], recording)
                conventions &= matches
                stats.add(split, result, pixels)
                writers[split].write(result.row, result.nbytes)
        shards = {split: writer.close() for split, writer in writers.items()}
        # none matches every file (depth finer than millimetres): the export's default
        convention = files.NEAREST if files.NEAREST in conventions or not conventions \
            else conventions.pop()
        info = _info(folder, recording, rule, stats, shards, captures, convention)
        write_info(staging, info)
        write_authors_card(staging, recording, info, out)
    return ImportSummary(folder, out, {s: len(splits[s]) for s in SPLITS}, rule,
                         time.perf_counter() - started)


def read_capture(capture: CaptureFiles, recording: str
                 ) -> tuple[LabeledCapture, int, set[str]]:
    """One id's files -> its labels/1 row (as the label stage's result), its pixels and the
    conversions from millimetres its depth file matches."""
    color_path = capture.path("rgb")
    color_data, color = files.read_png(color_path)
    shape = color.shape[:2]
    color_bytes = files.color_png(color_data, color, color_path)
    depth_path = capture.path("depth")
    metres = files.read_depth(depth_path)
    files.check_shape(metres, shape, depth_path)
    mm = files.depth_mm(metres, depth_path)
    depth_bytes = encode_png(mm)
    labels = [files.read_label(capture.path(colour), shape) for colour in LABEL_COLORS]
    mask_bytes = files.mask_png(labels)
    row = labels_row(recording, capture.id, 0, depth_bytes, color_bytes, mask_bytes)
    pixels = shape[0] * shape[1]
    # every pixel has a color, so every pixel got a label decision
    return LabeledCapture(recording, capture.id, 0, row=row, labelled_px=pixels,
                          positives=tuple(int(label.sum()) for label in labels),
                          nbytes=len(depth_bytes) + len(color_bytes) + len(mask_bytes)), \
        pixels, files.metres_conventions(metres, mm)


def _info(folder: Path, recording: str, rule: dict, stats: LabelStats,
          shards: dict[str, list[Path]], captures: list[CaptureFiles], convention: str) -> dict:
    """meta/info.json with the label stage's keys; what an import does not have (paint
    thresholds, calibration, skipped captures) is null or empty."""
    return {
        "schema": LABELS_V1.id,
        "paintlabel_version": __version__,
        "paint": {"source": PAINT_SOURCE, "thresholds": None, "toml": None},
        "split_rule": rule,
        "splits": splits_info(stats, shards),
        "positive_fraction": stats.positive_fraction(),
        "captures_read": stats.seen,
        "skipped": {},
        "corrupt_captures": [],
        "sources": [{
            "recording": recording,
            "layout": "authors",
            "folder": str(folder),
            "captures": len(captures),
            "ids": [captures[0].id, captures[-1].id],
            # how its metres were made from millimetres: the export makes them so again
            "depth_metres": convention,
            "depth_mode": None, "color_mode": None, "fps": None, "calibration": None,
            "camera_pose": None,
        }],
    }
