"""Train / validation / test by contiguous time blocks, dealt 4:1:1 (docs/contracts.md).

Neighbouring video frames are near-duplicates, so a per-frame random split would put the same
cloth state in training and test. Instead each recording's timeline is cut into blocks of
``block_seconds``; every run of six consecutive blocks is dealt four to train, one to
validation and one to test in an order drawn from ``(seed, recording, run)``. The split is
stratified over time (every half minute has all three splits), exactly 4:1:1 up to one block
per recording, and a capture's split depends only on its own timestamp — so any engine can
assign it without seeing the rest of the recording.

Frames just either side of a boundary between two different splits are still near-identical;
captures within ``guard_seconds / 2`` of such a boundary are left out of every split.
"""

from __future__ import annotations

import hashlib
from dataclasses import asdict, dataclass
from functools import lru_cache

import numpy as np

from paintlabel.config import check_bounds, setting
from paintlabel.errors import PaintlabelError
from schemas.labels import SPLITS

# four train blocks, one validation, one test per run of six blocks
DEAL = (0, 0, 0, 0, 1, 2)


@dataclass(frozen=True)
class SplitRule:
    block_seconds: float = setting(5.0, gt=0)
    guard_seconds: float = setting(0.5, ge=0)
    seed: int = 0

    def validate(self) -> None:
        check_bounds(self)
        if not self.guard_seconds < self.block_seconds:
            raise PaintlabelError(f"--guard-seconds must be at least 0 and shorter than a block "
                                  f"(got {self.guard_seconds}, blocks of {self.block_seconds} s)")

    def describe(self) -> dict:
        return {**asdict(self), "kind": "contiguous time blocks", "ratios": {
            "train": 4, "validation": 1, "test": 1}, "per_recording": True,
            "blocks_dealt_per_run": len(DEAL),
            "time": "device timestamp of the depth image minus the recording's start offset"}

    def block_of(self, seconds: float) -> int:
        return int(np.floor(seconds / self.block_seconds))

    def split_of_block(self, recording: str, block: int) -> int:
        run, position = divmod(block, len(DEAL))
        return _deal(self.seed, recording, run)[position]

    def assign(self, recording: str, seconds: float) -> str | None:
        """The split of a capture ``seconds`` after its recording started; None = guard."""
        block = self.block_of(seconds)
        split = self.split_of_block(recording, block)
        if self.guard_seconds > 0:
            half = self.guard_seconds / 2
            start = block * self.block_seconds
            if seconds - start < half and block > 0 and (
                    self.split_of_block(recording, block - 1) != split):
                return None
            if start + self.block_seconds - seconds <= half and (
                    self.split_of_block(recording, block + 1) != split):
                return None
        return SPLITS[split]


@lru_cache(maxsize=4096)
def _deal(seed: int, recording: str, run: int) -> tuple[int, ...]:
    # hashlib, not hash(): Python salts str hashes per process
    digest = hashlib.sha256(f"{seed}\0{recording}\0{run}".encode()).digest()
    rng = np.random.default_rng(int.from_bytes(digest[:8], "little"))
    return tuple(int(i) for i in rng.permutation(DEAL))
