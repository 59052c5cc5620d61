"""What the label stage reports: the one-line summary, warnings and the preview's counts."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from paintlabel.label.stats import LabelStats


@dataclass
class LabelSummary:
    out: Path
    stats: LabelStats
    seconds: float = 0.0
    warnings: list[str] = field(default_factory=list)
    preview_lines: list[str] | None = None  # --preview: counts.csv, for the terminal
    paint: str | None = None  # where the thresholds came from (PaintThresholds.source)

    def line(self) -> str:
        if self.preview_lines is not None:
            return (f"wrote {len(self.preview_lines) - 1} preview captures (overlays and "
                    f"counts.csv) to {self.out}")
        rows = {name: s.rows for name, s in self.stats.splits.items()}
        rate = self.stats.seen / self.seconds if self.seconds > 0 else 0.0
        skipped = ", ".join(f"{n} {reason}" for reason, n in sorted(self.stats.skipped.items()))
        return (f"labelled {self.stats.written} captures to {self.out}: train {rows['train']}, "
                f"validation {rows['validation']}, test {rows['test']} "
                f"({skipped or 'none skipped'}) in {self.seconds:.1f} s ({rate:.0f} captures/s)"
                + (f"; paint: {self.paint}" if self.paint else ""))
