"""The Azure Kinect SDK's rule for grouping track blocks into captures, as a pure function.

The SDK's playback (``get_capture`` in k4arecord) keeps one cursor per image track (color,
depth, IR, each in file order). For the next capture it looks at every track's next block,
takes the earliest *sync timestamp* among them, and puts into the capture every next block
whose sync timestamp is less than half a frame period later; the other tracks keep their
block for a later capture. A sync timestamp is the block timestamp plus the track's share of
the depth delay: a positive ``K4A_DEPTH_DELAY_NS`` is added to color, a negative one (as a
positive amount) to depth and IR. A dropped frame therefore yields a capture without that
image, exactly as the SDK returns it.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Iterator, Sequence
from typing import TypeVar

T = TypeVar("T")


def sync_delays_ns(depth_delay_ns: int, keys: Sequence[str]) -> dict[str, int]:
    """Per-track delay added to block timestamps before pairing (the SDK's sync_delay_ns)."""
    delays = dict.fromkeys(keys, 0)
    if depth_delay_ns > 0 and "color" in delays:
        delays["color"] = depth_delay_ns
    elif depth_delay_ns < 0:
        for key in ("depth", "ir"):
            if key in delays:
                delays[key] = -depth_delay_ns
    return delays


def pair_captures(
    blocks: Iterable[tuple[str, int, T]],
    track_keys: Sequence[str],
    sync_period_ns: int,
) -> Iterator[dict[str, T]]:
    """Group ``(track key, sync timestamp ns, item)`` triples, given in file order, into captures.

    Streams: it reads ahead only until every track that still has blocks has one pending, so
    memory stays bounded by how far apart the tracks are interleaved in the file.
    """
    half_period = sync_period_ns // 2  # integer division, as the SDK's uint64 arithmetic
    if half_period <= 0:
        raise ValueError("sync period must be at least 2 ns")
    pending: dict[str, deque[tuple[int, T]]] = {key: deque() for key in track_keys}
    source = iter(blocks)
    exhausted = False
    while True:
        while not exhausted and any(not queue for queue in pending.values()):
            try:
                key, timestamp_ns, item = next(source)
            except StopIteration:
                exhausted = True
                break
            if key in pending:
                pending[key].append((timestamp_ns, item))
        heads = [(key, queue[0][0]) for key, queue in pending.items() if queue]
        if not heads:
            return
        start = min(timestamp for _, timestamp in heads)
        capture: dict[str, T] = {}
        for key, timestamp in heads:
            if timestamp - start < half_period:
                capture[key] = pending[key].popleft()[1]
        yield capture
