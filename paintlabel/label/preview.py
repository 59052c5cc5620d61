"""``paintlabel label --preview N``: look at the labels before labelling everything.

Writes N overlay PNGs (the mask over the registered color | over the depth), spread evenly
over the input, plus ``counts.csv`` with each capture's labelled and per-class pixel counts,
so thresholds can be tuned for a paint and its lighting in seconds.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from paintlabel import workspace
from paintlabel.io.atomic import atomic_output_dir
from paintlabel.io.png import encode_png
from paintlabel.label.capture import label_capture
from paintlabel.label.config import LabelConfig
from paintlabel.label.paint_file import PaintThresholds
from paintlabel.label.sources import FRAME_COLUMNS, FrameSource
from paintlabel.label.stats import LabelStats
from paintlabel.label.summary import LabelSummary
from paintlabel.overlay import depth_to_rgb, draw_overlay
from schemas.labels import MASK_CLASSES
from schemas.parquet import iter_rows


def preview_output(config: LabelConfig, sources: list[FrameSource]) -> Path:
    if config.out is not None:
        return Path(config.out)
    return workspace.preview_dir([source.directory for source in sources])


def write_preview(config: LabelConfig, sources: list[FrameSource],
                  thresholds: PaintThresholds):
    out = preview_output(config, sources)
    started = time.perf_counter()
    total = sum(source.rows for source in sources)
    wanted = set(np.linspace(0, total - 1, min(config.preview, total)).round().astype(int))
    stats = LabelStats()
    lines = ["recording,capture_index,labelled_px," + ",".join(MASK_CLASSES) + ",skipped"]
    # a preview is a scratch view for tuning thresholds: run again, it replaces the last
    # preview (a folder with counts.csv) without --overwrite; any other folder is refused
    replace = config.overwrite or (out / "counts.csv").is_file()
    with atomic_output_dir(out, replace) as staging:
        position = 0
        for source in sources:
            for row in iter_rows(source.shards, FRAME_COLUMNS, batch_rows=16):
                if position in wanted:
                    result = label_capture(row, source.facts, keep_images=True)
                    stats.add("train", result, 0)
                    lines.append(f"{result.recording},{result.capture_index},"
                                 f"{result.labelled_px}," + ",".join(map(str, result.positives))
                                 + f",{result.skipped or ''}")
                    if result.row is not None:
                        _write_overlay(staging, result)
                position += 1
        (staging / "counts.csv").write_text("\n".join(lines) + "\n")
        (staging / "paint.toml").write_text(thresholds.text)
    summary = LabelSummary(out=out, stats=stats, seconds=time.perf_counter() - started)
    summary.preview_lines = lines
    return summary


def _write_overlay(directory: Path, result) -> None:
    images = result.images
    color = draw_overlay(images["color"], images["mask"])
    depth = draw_overlay(depth_to_rgb(images["depth"]), images["mask"])
    gap = np.full((color.shape[0], 8, 3), 255, np.uint8)
    name = f"{result.recording}-{result.capture_index:06d}.png"
    (directory / name).write_bytes(encode_png(np.concatenate([color, gap, depth], axis=1)))
