"""Shared by the benchmarks: a simulated painted-cloth recording, made once per work folder."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def cli(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "paintlabel", *args], check=True, cwd=REPO,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def simulate_into(workspace: Path, seed: int, seconds: float, keep: str = "all",
                  workers: int = 2) -> Path:
    """``<workspace>/recordings/sim<seed>.mkv``, a 5 fps ``paintlabel simulate`` recording
    (simulated once: same seed and settings, same bytes)."""
    mkv = workspace / "recordings" / f"sim{seed}.mkv"
    if not mkv.is_file():
        print(f"simulating seed {seed} ({seconds:.0f} s at 5 fps, --keep {keep}) ...",
              flush=True)
        cli("simulate", "--seconds", str(seconds), "--seed", str(seed), "--keep", keep,
            "--workers", str(workers), "--out", str(mkv), "--overwrite")
    return mkv


def simulated_recording(work: Path, seed: int, seconds: float) -> tuple[Path, Path]:
    """(frames folder, truth file) of a 5 fps ``paintlabel simulate`` recording."""
    mkv = simulate_into(work / f"seed{seed}", seed, seconds)
    frames = work / f"seed{seed}" / "frames" / mkv.stem
    if not frames.is_dir():
        cli("extract", str(mkv), "--out", str(frames), "--overwrite")
    return frames, mkv.with_suffix(".truth.parquet")
