"""The label stage: ``frames/2`` (or ``frames/1``) folders -> a ``labels/1`` dataset
(docs/contracts.md)."""

from __future__ import annotations

import time
from pathlib import Path

from tqdm import tqdm

from paintlabel import __version__, workspace
from paintlabel.errors import PaintlabelError
from paintlabel.io.atomic import atomic_output_dir, check_output_dir
from paintlabel.label.card import splits_info, write_card, write_info
from paintlabel.label.config import LabelConfig
from paintlabel.label.engine import label_locally
from paintlabel.label.paint_file import PaintThresholds, load_paint
from paintlabel.label.preview import write_preview
from paintlabel.label.rerun_labels import LabelRerun
from paintlabel.label.sources import FrameSource, open_sources, shard_hashes
from paintlabel.label.stats import LabelStats
from paintlabel.label.summary import LabelSummary
from schemas.labels import LABELS_V1, SPLITS
from schemas.parquet import ShardWriter


def label(config: LabelConfig) -> LabelSummary:
    """Run the stage; raises PaintlabelError (one line) for bad input or output."""
    config.validate()
    frames = config.frames or [workspace.DEFAULT_FRAMES]
    # no paint file given: the one the recordings carry, else the authors' (choose_paint)
    thresholds = None if config.paint is None else load_paint(config.paint)
    sources = open_sources(frames, thresholds)
    thresholds = sources[0].facts.thresholds
    if config.preview:
        return write_preview(config, sources, thresholds)
    out = Path(config.out) if config.out is not None else workspace.labels_dir(frames)
    check_output_dir(out, config.overwrite)
    started = time.perf_counter()
    hashes = shard_hashes(sources)
    stats = LabelStats()
    summary = LabelSummary(out=out, stats=stats, paint=thresholds.source)
    with atomic_output_dir(out, config.overwrite) as staging:
        data = staging / "data"
        data.mkdir()
        schema = LABELS_V1.schema(_schema_metadata(sources, thresholds, config))
        writers = {split: ShardWriter(data, split, schema, config.max_shard_bytes,
                                      config.row_group_rows,
                                      ["recording", "capture_index", "timestamp_us"])
                   for split in SPLITS}
        _run(config, sources, writers, stats)
        shards = {split: writer.close() for split, writer in writers.items()}
        info = _info(config, sources, thresholds, stats, shards, hashes.result())
        write_info(staging, info)
        write_card(staging, config.name or out.name, info, out)
    summary.seconds = time.perf_counter() - started
    summary.warnings.extend(_warnings(stats))
    return summary


def _run(config: LabelConfig, sources: list[FrameSource], writers: dict[str, ShardWriter],
         stats: LabelStats) -> None:
    if config.engine == "ray":
        from paintlabel.label.ray_engine import label_with_ray

        results = label_with_ray(sources, config.split, config.workers)
    else:
        results = label_locally(sources, config.split, config.workers)
    pixels = {source.recording: _depth_pixels(source) for source in sources}
    rerun = (LabelRerun.for_sources(config.rrd, sources, config.split.guard_seconds)
             if config.rrd is not None else None)
    total = sum(s.rows for s in sources)
    bar = tqdm(desc="label", unit="capture", total=total, disable=not config.progress,
               leave=False)
    if config.engine == "ray":
        bar.set_description("label (starting Ray)")
    first = True
    try:
        for split, result in results:
            if first:  # the clock starts at the first result: Ray's or a pool's start-up
                first = False  # is no labelling, and would make the rate and ETA lie
                bar.reset(total)
                bar.set_description("label")
            stats.add(split, result, pixels[result.recording])
            if result.row is not None:
                writers[split].write(result.row, result.nbytes)
            if rerun is not None:  # skipped captures too: the viewer says why they are
                rerun.log(split, result)
            bar.update()
    finally:
        bar.close()
        if rerun is not None:
            rerun.close()
    if stats.written == 0:
        raise PaintlabelError(f"no capture has both depth and color to label ({stats.seen} read"
                              + "".join(f", {n} {why}" for why, n in stats.skipped.items()) + ")")


def _depth_pixels(source: FrameSource) -> int:
    from paintlabel.label.capture import recording_calibration

    intrinsics = recording_calibration(source.facts).depth.intrinsics
    return intrinsics.width * intrinsics.height


def _schema_metadata(sources: list[FrameSource], thresholds: PaintThresholds,
                     config: LabelConfig) -> dict:
    """What a reader of one shard needs without the rest of the folder: each recording's
    calibration (to turn pixels into metres and grasps) and how the labels were made."""
    return {
        "paintlabel_version": __version__,
        "recordings": {source.recording: _recording_facts(source) for source in sources},
        "paint": thresholds.source,
        "split_rule": config.split.describe(),
    }


def _recording_facts(source: FrameSource) -> dict:
    facts = {"calibration": source.facts.calibration, "depth_mode": source.facts.depth_mode,
             "color_mode": source.facts.color_mode, "fps": source.metadata.get("fps")}
    if source.camera_pose is not None:  # absent: unknown (a real recording)
        facts["camera_pose"] = source.camera_pose
    return facts



def _info(config: LabelConfig, sources: list[FrameSource], thresholds: PaintThresholds,
          stats: LabelStats, shards: dict[str, list[Path]], hashes: dict) -> dict:
    paint = thresholds.to_dict()
    text = paint.pop("text")
    return {
        "schema": LABELS_V1.id,
        "paintlabel_version": __version__,
        "paint": {"source": thresholds.source, "thresholds": paint, "toml": text},
        "split_rule": config.split.describe(),
        "splits": splits_info(stats, shards),
        "positive_fraction": stats.positive_fraction(),
        "captures_read": stats.seen,
        "skipped": dict(sorted(stats.skipped.items())),
        "corrupt_captures": stats.corrupt,
        "sources": [{
            "recording": source.recording,
            "frames": str(source.directory),
            "captures": source.rows,
            "shards": [{"name": shard.name, "sha256": hashes[shard]
                        if isinstance(hashes.get(shard), str) else None}
                       for shard in source.shards],
            "recording_source": source.metadata.get("source_name"),
            "recording_sha256": source.metadata.get("source_sha256"),
            "depth_mode": source.facts.depth_mode,
            "color_mode": source.facts.color_mode,
            "fps": source.metadata.get("fps"),
            "calibration": source.facts.calibration,
            "camera_pose": source.camera_pose,
        } for source in sources],
    }


def _warnings(stats: LabelStats) -> list[str]:
    warnings = []
    if stats.corrupt:
        shown = ", ".join(stats.corrupt[:10])
        more = f" and {len(stats.corrupt) - 10} more" if len(stats.corrupt) > 10 else ""
        warnings.append(f"skipped {len(stats.corrupt)} captures with corrupt images: "
                        f"{shown}{more}")
    for split, split_stats in stats.splits.items():
        if split_stats.rows == 0 and stats.written:
            warnings.append(f"the {split} split is empty: the recordings are shorter than six "
                            "blocks; use a smaller --block-seconds")
    return warnings


# the stage protocol (paintlabel/stages.py): every stage is run(config) -> summary
run = label
