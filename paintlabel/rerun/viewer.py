"""What ``paintlabel view`` asks of a stage: a :class:`Viewer` for each kind of output the
stage writes, registered in :mod:`paintlabel.registry`.

A viewer says whether a path is its kind (:attr:`Viewer.recognises`) and writes that path's
Rerun recording in its stage's layout (:attr:`Viewer.write`). ``view`` tries the registered
viewers in order and knows nothing of any stage's file layout.

Datasets are read a record batch at a time (never whole), and the :class:`Selection`
(``--split``, ``--every``, ``--max``) chooses what is shown, so a long dataset opens in seconds.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Selection:
    """Which captures are shown: every ``every``-th of ``split`` (None: all), at most ``max``."""

    split: str | None = None
    every: int = 1
    max: int | None = None

    def pick(self, items) -> Iterator:
        shown = 0
        for number, item in enumerate(items):
            if self.max is not None and shown >= self.max:
                return
            if number % self.every == 0:
                shown += 1
                yield item


# (path, selection, out .rrd, progress) -> the recordings to open, ``out`` first
WriteView = Callable[[Path, Selection, Path, bool], list[Path]]


@dataclass(frozen=True)
class Viewer:
    kind: str  # the word ``view`` prints ("frames", "labels", ...)
    recognises: Callable[[Path], bool]  # is this path (file or folder) this kind of output?
    write: WriteView | None = None  # None: the path is already a recording, shown as it is
    # the recording to show instead of the path itself (a training run logs its own)
    recording_of: Callable[[Path], Path] | None = None
    splits: tuple[str, ...] = ()  # the --split words this kind takes (none: --split refused)


def progress_bar(progress: bool, desc: str = "view"):
    from tqdm import tqdm

    return tqdm(desc=desc, unit="capture", disable=not progress, leave=False)
