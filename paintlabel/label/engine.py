"""Running the per-capture function over every input row, in input order.

``split_and_label`` is the unit of work: assign a frame row to its split (a pure function of
its timestamp, :mod:`paintlabel.label.splits`) and label it unless it falls in a guard gap.
The local engine maps it inline (``workers=1``) or over spawned processes; the Ray engine
(:mod:`paintlabel.label.ray_engine`) maps the same function as a Ray Data pipeline. Both
yield results in input order, so the dataset's bytes do not depend on the engine.
"""

from __future__ import annotations

import multiprocessing
from collections import deque
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

from paintlabel.errors import PaintlabelError
from paintlabel.label.capture import NO_DEPTH, LabeledCapture, RecordingFacts, label_capture
from paintlabel.label.sources import FRAME_COLUMNS, FrameSource
from paintlabel.label.splits import SplitRule
from schemas.parquet import iter_rows

GUARD = "split guard"  # left out: too close to a neighbouring block of another split


def split_and_label(frame: dict, facts: RecordingFacts, start_us: int, rule: SplitRule,
                    keep_images: bool = False) -> tuple[str | None, LabeledCapture]:
    timestamp = frame.get("depth_timestamp_us")
    if timestamp is None or frame.get("depth") is None:
        return None, LabeledCapture(facts.recording, frame["capture_index"], timestamp,
                                    skipped=NO_DEPTH)
    split = rule.assign(facts.recording, (timestamp - start_us) / 1e6)
    if split is None:
        return None, LabeledCapture(facts.recording, frame["capture_index"], timestamp,
                                    skipped=GUARD)
    return split, label_capture(frame, facts, keep_images)


def frame_rows(sources: list[FrameSource]) -> Iterator[tuple[int, dict]]:
    """(source index, frames/1 row) for every input row, in input order."""
    for index, source in enumerate(sources):
        for row in iter_rows(source.shards, FRAME_COLUMNS, batch_rows=16):
            yield index, row


def label_locally(sources: list[FrameSource], rule: SplitRule, workers: int
                  ) -> Iterator[tuple[str | None, LabeledCapture]]:
    if workers == 1:
        for index, row in frame_rows(sources):
            source = sources[index]
            yield split_and_label(row, source.facts, source.start_us, rule)
        return
    jobs = [(source.facts, source.start_us) for source in sources]
    context = multiprocessing.get_context("spawn")  # no fork of a process holding threads
    with ProcessPoolExecutor(workers, mp_context=context, initializer=_init_worker,
                             initargs=(jobs, rule)) as pool:
        window: deque = deque()
        try:
            # a few captures per task: each task costs a round trip through the pool
            for chunk in _chunks(frame_rows(sources), _CHUNK):
                window.append(pool.submit(_label_in_worker, chunk))
                if len(window) >= 2 * workers:  # bounded: memory stays flat on long inputs
                    yield from window.popleft().result()
            while window:
                yield from window.popleft().result()
        except BrokenProcessPool:
            raise PaintlabelError("a labelling worker process died (out of memory?); "
                                  "try fewer --workers") from None
        finally:
            for future in window:
                future.cancel()


def _chunks(items: Iterator, size: int) -> Iterator[list]:
    chunk = []
    for item in items:
        chunk.append(item)
        if len(chunk) == size:
            yield chunk
            chunk = []
    if chunk:
        yield chunk


_CHUNK = 6
_WORKER: dict = {}


def _init_worker(jobs: list[tuple[RecordingFacts, int]], rule: SplitRule) -> None:
    import cv2

    cv2.setNumThreads(1)  # one process per core already: OpenCV's own threads would fight
    _WORKER["jobs"], _WORKER["rule"] = jobs, rule


def _label_in_worker(chunk: list[tuple[int, dict]]) -> list[tuple[str | None, LabeledCapture]]:
    results = []
    for index, row in chunk:
        facts, start_us = _WORKER["jobs"][index]
        results.append(split_and_label(row, facts, start_us, _WORKER["rule"]))
    return results
