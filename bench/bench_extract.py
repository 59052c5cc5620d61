"""Benchmark ``paintlabel extract`` (issue 2's figures).

    python bench/bench_extract.py [--captures 300] [--repeat 3]

Writes a 30 fps recording (MJPG 720p color + NFOV_UNBINNED depth + IR track, the IR not
extracted) with paintlabel's own writer, then runs the extract stage in fresh processes:

* captures/s on one core (the process pinned to one CPU with sched_setaffinity),
* captures/s with --workers 2 on two cores, and the speed-up,
* peak resident memory for the recording and for one three times as long (it must not grow
  with the recording's length).

Times are the stage's own (the ``seconds`` of its summary: open, pair, read, encode, write,
hash), without the interpreter's start-up, which is printed separately.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DEVICE_CALIBRATION = REPO.parent / "shared" / "fixtures" / "k4a" / "calibration.json"

CHILD = r"""
import json, os, resource, sys, time
cpus, path, out, workers = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
os.sched_setaffinity(0, {int(c) for c in cpus.split(",")})
from paintlabel.extract import ExtractConfig, extract
summary = extract(ExtractConfig(recording=path, out=out, workers=workers, overwrite=True,
                                progress=False))
print(json.dumps({"seconds": summary.seconds, "captures": summary.captures_written,
                  "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def make_recording(path: Path, captures: int) -> None:
    from paintlabel.k4a.mkv_writer import RecordingLayout
    from paintlabel.simulate.synthetic import (
        SyntheticSpec,
        default_calibration_text,
        write_synthetic_recording,
    )

    calibration = (DEVICE_CALIBRATION.read_text() if DEVICE_CALIBRATION.is_file()
                   else default_calibration_text())
    layout = RecordingLayout(color_format="MJPG", depth_mode="NFOV_UNBINNED", ir=True, fps=30,
                             calibration=calibration)
    write_synthetic_recording(path, SyntheticSpec(captures=captures, layout=layout))


def run(path: Path, out: Path, cpus: str, workers: int) -> dict:
    started = time.perf_counter()
    result = subprocess.run([sys.executable, "-c", CHILD, cpus, str(path), str(out),
                             str(workers)], capture_output=True, text=True, check=True)
    measured = json.loads(result.stdout.strip().splitlines()[-1])
    measured["wall"] = time.perf_counter() - started
    return measured


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--captures", type=int, default=300)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    cores = sorted(os.sched_getaffinity(0))
    with tempfile.TemporaryDirectory(prefix="paintlabel-bench-") as tmp:
        tmp = Path(tmp)
        short, long = tmp / "short.mkv", tmp / "long.mkv"
        print(f"writing {args.captures}- and {3 * args.captures}-capture recordings ...",
              flush=True)
        make_recording(short, args.captures)
        make_recording(long, 3 * args.captures)
        size_mb = short.stat().st_size / 1e6
        results = {}
        for label, cpus, workers in (("1 worker, 1 core", str(cores[0]), 1),
                                     ("2 workers, 2 cores", ",".join(map(str, cores[:2])), 2)):
            runs = [run(short, tmp / "out", cpus, workers) for _ in range(args.repeat)]
            rates = [r["captures"] / r["seconds"] for r in runs]
            results[label] = statistics.median(rates)
            wall = statistics.median(r["wall"] for r in runs)
            print(f"{label:>20}: {statistics.median(rates):6.1f} captures/s "
                  f"(median of {args.repeat}; runs {', '.join(f'{x:.1f}' for x in rates)}; "
                  f"process wall incl. start-up {wall:.2f} s)")
        if len(cores) > 1:
            speedup = results["2 workers, 2 cores"] / results["1 worker, 1 core"]
            print(f"{'speed-up':>20}: x{speedup:.2f}")
        peak_short = run(short, tmp / "out", str(cores[0]), 1)["peak_rss_mb"]
        peak_long = run(long, tmp / "out", str(cores[0]), 1)["peak_rss_mb"]
        print(f"{'peak memory':>20}: {peak_short:.0f} MB for {args.captures} captures, "
              f"{peak_long:.0f} MB for {3 * args.captures} captures")
        print(f"{'recording':>20}: {args.captures} captures, {size_mb:.0f} MB "
              "(MJPG 720p + NFOV_UNBINNED depth + IR)")


if __name__ == "__main__":
    main()
