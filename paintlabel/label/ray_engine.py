"""``paintlabel label --engine ray``: the same per-capture function as a Ray Data pipeline.

read_parquet (every input shard, in order) -> blocks of ``ROWS_PER_TASK`` rows ->
map(split_and_label) -> back to the driver in order, where the stage writes the shards
exactly as the local engine does. So a cluster does the expensive part (decode, register,
threshold, encode: ~20 ms a capture), the dataset comes out byte-identical to a local run,
and the driver only moves bytes. The small blocks make results stream back as they are
done (a shard's row group would be one task, and its results would all arrive at the end).
Ray's own INFO and WARNING lines are kept from the user (its log files keep them); errors
still show. Ray is optional: ``pip install 'paintlabel[ray]'``.
"""

from __future__ import annotations

import contextlib
import logging
import warnings
from collections.abc import Iterator

from paintlabel.config import require_ray
from paintlabel.label.capture import LabeledCapture, labels_row
from paintlabel.label.engine import split_and_label
from paintlabel.label.sources import FRAME_COLUMNS, FrameSource
from paintlabel.label.splits import SplitRule

# captures per Ray task: a few hundred ms of work, so results stream back steadily and a
# task's overhead (~ms) stays small
ROWS_PER_TASK = 8
_RESULT_FIELDS = ("recording", "capture_index", "timestamp_us", "skipped", "labelled_px",
                  "nbytes")


class _LabelRows:
    """The Ray map function: one frames/1 row in, one flat result row out."""

    def __init__(self, jobs: dict, rule: SplitRule):
        self.jobs, self.rule = jobs, rule

    def __call__(self, row: dict) -> dict:
        facts, start_us = self.jobs[row["recording"]]
        split, result = split_and_label(row, facts, start_us, self.rule)
        out = {key: getattr(result, key) for key in _RESULT_FIELDS}
        out["split"] = split
        out["positives"] = list(result.positives)
        for column in ("depth", "color", "mask"):
            out[column] = None if result.row is None else result.row[column]["bytes"]
        return out


def label_with_ray(sources: list[FrameSource], rule: SplitRule, workers: int
                   ) -> Iterator[tuple[str | None, LabeledCapture]]:
    ray = require_ray("ray.data")
    with _only_ray_errors():
        started_here = not ray.is_initialized()
        if started_here:
            # no address: a local Ray with --workers CPUs (RAY_ADDRESS reaches a cluster)
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False,
                     configure_logging=False, logging_level=logging.ERROR)
        try:
            for out in labelled_dataset(ray, sources, rule).iter_rows():
                yield out["split"], _result(out)
        finally:
            if started_here:
                ray.shutdown()


def labelled_dataset(ray, sources: list[FrameSource], rule: SplitRule):
    """The Ray Data pipeline: every input row, in order, in blocks of ``ROWS_PER_TASK``
    rows, mapped to its result row."""
    # Ray Data warns about its own deprecated settings whenever its context is copied
    warnings.filterwarnings("ignore", category=DeprecationWarning, module=r"ray\.")
    context = ray.data.DataContext.get_current()
    context.execution_options.preserve_order = True
    context.enable_progress_bars = False
    jobs = {source.recording: (source.facts, source.start_us) for source in sources}
    paths = [str(shard) for source in sources for shard in source.shards]
    dataset = ray.data.read_parquet(paths, shuffle=None).select_columns(FRAME_COLUMNS)
    dataset = dataset.repartition(target_num_rows_per_block=ROWS_PER_TASK, strict=True)
    return dataset.map(_LabelRows(jobs, rule))


@contextlib.contextmanager
def _only_ray_errors() -> Iterator[None]:
    """Ray's INFO and WARNING lines (Ray Data's execution plan, "progress bars disabled",
    ...) say nothing to a user of ``label``: while it runs, only Ray's errors reach stderr.
    Ray Data's console handler is raised to ERROR (its log files under /tmp/ray keep
    everything), and so is the core ``ray`` logger."""
    restore = []
    core = logging.getLogger("ray")
    restore.append((core, core.level))
    core.setLevel(logging.ERROR)
    for handler in logging.getLogger("ray.data").handlers:
        if isinstance(handler, logging.StreamHandler) and not isinstance(
                handler, logging.FileHandler):
            restore.append((handler, handler.level))
            handler.setLevel(logging.ERROR)
    try:
        yield
    finally:
        for item, level in reversed(restore):
            item.setLevel(level)


def _result(out: dict) -> LabeledCapture:
    result = LabeledCapture(out["recording"], int(out["capture_index"]),
                            None if out["timestamp_us"] is None else int(out["timestamp_us"]),
                            skipped=out["skipped"], positives=tuple(out["positives"]),
                            labelled_px=int(out["labelled_px"]), nbytes=int(out["nbytes"]))
    if out["mask"] is not None:
        result.row = labels_row(result.recording, result.capture_index, result.timestamp_us,
                                *(bytes(out[column]) for column in ("depth", "color", "mask")))
    return result
