"""``paintlabel view`` of a labels dataset: each split's captures in the label layout, and the
split's guard gaps as skipped captures."""

from __future__ import annotations

from pathlib import Path

from paintlabel.rerun.viewer import Selection, Viewer, progress_bar
from schemas.labels import SPLITS


def is_labels(path: Path) -> bool:
    return path.is_dir() and ((path / "meta" / "info.json").is_file() or (path / "data").is_dir())


def write_labels(path: Path, selection: Selection, out: Path, progress: bool) -> list[Path]:
    from paintlabel.calibration import parse_calibration
    from paintlabel.errors import PaintlabelError
    from paintlabel.io.png import decode_png
    from paintlabel.label.capture import LabeledCapture
    from paintlabel.label.engine import GUARD
    from paintlabel.label.rerun_labels import LabelRerun
    from schemas.labels import split_shards
    from schemas.parquet import iter_rows

    shards, metadata = split_shards(path)
    splits = [selection.split] if selection.split else list(SPLITS)
    recordings = metadata.get("recordings") or {}
    cameras = {}
    for name, facts in recordings.items():
        if not facts.get("calibration"):  # absent: unknown (a dataset imported from elsewhere)
            raise PaintlabelError(f"recording {name!r} has no calibration: the labels view "
                                  "draws each capture in 3-D and needs one", path)
        calibration = parse_calibration(facts["calibration"], facts["depth_mode"],
                                        facts.get("color_mode"), path)
        cameras[name] = (calibration.depth.intrinsics, 0, facts.get("camera_pose"))
    guard = float((metadata.get("split_rule") or {}).get("guard_seconds") or 0.0)
    rerun = LabelRerun(out, cameras, guard)
    try:
        rows = (dict(row, split=split) for split in splits
                for row in iter_rows(shards[split]))
        with progress_bar(progress) as bar:
            for row in selection.pick(rows):
                mask = decode_png(row["mask"]["bytes"])
                result = LabeledCapture(row["recording"], row["capture_index"],
                                        row["timestamp_us"], row=row, positives=tuple(
                                            int((mask[:, :, c] > 0).sum()) for c in range(3)))
                rerun.log(row["split"], result)
                bar.update()
        if selection.split is None and selection.every == 1 and selection.max is None:
            for recording, index in _missing_captures(shards):
                rerun.log(None, LabeledCapture(recording, index, None, skipped=GUARD))
    finally:
        rerun.close()
    return [out]


def _missing_captures(shards: dict[str, list[Path]]) -> list[tuple[str, int]]:
    """Capture indices between a recording's first and last labelled one that no split
    holds: the split's guard gaps (or captures without depth or color)."""
    from schemas.parquet import iter_rows

    seen: dict[str, set[int]] = {}
    for paths in shards.values():
        for row in iter_rows(paths, columns=["recording", "capture_index"], batch_rows=4096):
            seen.setdefault(row["recording"], set()).add(row["capture_index"])
    return [(name, index) for name, indices in seen.items()
            for index in range(min(indices), max(indices) + 1) if index not in indices]



VIEWERS = (Viewer("labels", is_labels, write_labels, splits=SPLITS),)
