"""Counts gathered while labelling: per split, per class, per skip reason."""

from __future__ import annotations

from dataclasses import dataclass, field

from paintlabel.label.capture import CORRUPT_COLOR, CORRUPT_DEPTH, LabeledCapture
from schemas.labels import MASK_CLASSES, SPLITS


@dataclass
class SplitStats:
    rows: int = 0
    pixels: int = 0  # mask pixels in all rows (H x W each)
    labelled_px: int = 0  # of them, pixels with a color (and so a label decision)
    positives: list[int] = field(default_factory=lambda: [0, 0, 0])
    recordings: dict[str, int] = field(default_factory=dict)

    def add(self, result: LabeledCapture, pixels: int) -> None:
        self.rows += 1
        self.pixels += pixels
        self.labelled_px += result.labelled_px
        for channel, count in enumerate(result.positives):
            self.positives[channel] += count
        self.recordings[result.recording] = self.recordings.get(result.recording, 0) + 1

    def describe(self) -> dict:
        total = max(self.pixels, 1)
        return {
            "rows": self.rows,
            "recordings": self.recordings,
            "labelled_fraction": round(self.labelled_px / total, 6),
            "positive_fraction": {
                name: round(count / total, 6)
                for name, count in zip(MASK_CLASSES, self.positives, strict=True)},
            "positive_pixels": dict(zip(MASK_CLASSES, self.positives, strict=True)),
        }


@dataclass
class LabelStats:
    splits: dict[str, SplitStats] = field(
        default_factory=lambda: {name: SplitStats() for name in SPLITS})
    skipped: dict[str, int] = field(default_factory=dict)  # reason -> captures
    corrupt: list[str] = field(default_factory=list)  # "recording:capture_index (reason)"
    seen: int = 0

    def add(self, split: str | None, result: LabeledCapture, pixels: int) -> None:
        self.seen += 1
        if result.skipped is not None:
            self.skipped[result.skipped] = self.skipped.get(result.skipped, 0) + 1
            if result.skipped in (CORRUPT_COLOR, CORRUPT_DEPTH):
                self.corrupt.append(f"{result.recording}:{result.capture_index} "
                                    f"({result.skipped})")
            return
        self.splits[split].add(result, pixels)

    @property
    def written(self) -> int:
        return sum(stats.rows for stats in self.splits.values())

    def positive_fraction(self) -> dict[str, float]:
        pixels = max(sum(s.pixels for s in self.splits.values()), 1)
        return {name: round(sum(s.positives[c] for s in self.splits.values()) / pixels, 6)
                for c, name in enumerate(MASK_CLASSES)}
