"""Shared by the benchmarks: a simulated painted-cloth recording, made once per work folder."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def cli(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "paintlabel", *args], check=True, cwd=REPO,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def simulated_recording(work: Path, seed: int, seconds: float) -> tuple[Path, Path]:
    """(frames folder, truth file) of a 5 fps ``paintlabel simulate`` recording."""
    name = f"sim{seed}"
    mkv = work / f"seed{seed}" / "recordings" / f"{name}.mkv"
    frames = work / f"seed{seed}" / "frames" / name
    if not frames.is_dir():
        print(f"simulating seed {seed} ({seconds:.0f} s at 5 fps) ...", flush=True)
        cli("simulate", "--seconds", str(seconds), "--seed", str(seed), "--workers", "2",
            "--out", str(mkv), "--overwrite")
        cli("extract", str(mkv), "--out", str(frames), "--overwrite")
    return frames, mkv.with_suffix(".truth.parquet")
