"""What the simulated training data shows: how often the cloth is in the air (issue 11).

    python bench/bench_training_data.py [--work DIR] [--recordings 4] [--seconds 60]
                                        [--first-seed 100] [--keep all on_table] [--label]

Simulates ``--recordings`` recordings (seeds ``--first-seed`` ...) for each ``--keep`` mode
of ``paintlabel simulate`` and reports, from the simulator's ground truth (``truth/1``
vertex positions, world z up, table top at 0), per mode: the fraction of captures in which
a hand holds the cloth, in which the cloth is off the table (its lowest point above 2 cm),
in which any part is higher than 20 cm, the median of the cloth's highest point, and the
simulation speed. ``--label`` also extracts and labels every recording of each mode into one
dataset (``WORK/<mode>/labels``): the training set such a mode gives, for ``paintlabel
train``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import extract_and_label, simulate_into  # noqa: E402


def distribution(truth_files: list[Path]) -> dict:
    held = lifted = high = rows = 0
    highest = []
    for path in truth_files:
        table = pq.read_table(path, columns=["held", "vertex_xyz"]).to_pylist()
        for row in table:
            z = np.asarray(row["vertex_xyz"], np.float64).reshape(-1, 3)[:, 2]
            rows += 1
            held += bool(row["held"])
            lifted += z.min() > 0.02
            high += z.max() > 0.20
            highest.append(z.max())
    return {"captures": rows, "held": held / rows, "off_table": lifted / rows,
            "above_20cm": high / rows, "median_highest_m": statistics.median(highest)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", type=Path,
                        default=Path(tempfile.gettempdir()) / "bench_training_data")
    parser.add_argument("--recordings", type=int, default=4)
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--first-seed", type=int, default=100)
    parser.add_argument("--keep", nargs="+", default=["all", "on_table"])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--label", action="store_true")
    args = parser.parse_args()
    for mode in args.keep:
        workspace = args.work / mode
        started = time.perf_counter()
        recordings = [simulate_into(workspace, seed, args.seconds, mode, args.workers)
                      for seed in range(args.first_seed, args.first_seed + args.recordings)]
        truths = [mkv.with_suffix(".truth.parquet") for mkv in recordings]
        seconds = time.perf_counter() - started
        figures = distribution(truths)
        print(f"--keep {mode}: {figures['captures']} captures from {args.recordings} seeds; "
              f"held {100 * figures['held']:.1f} %, off the table {100 * figures['off_table']:.1f}"
              f" %, above 20 cm {100 * figures['above_20cm']:.1f} %, median highest point "
              f"{100 * figures['median_highest_m']:.1f} cm; simulated in {seconds:.0f} s "
              f"({figures['captures'] / max(seconds, 1e-9):.2f} captures/s)", flush=True)
        if args.label:
            labels = extract_and_label(workspace, recordings, args.workers, relabel=True)
            print(f"  labelled into {labels}", flush=True)


if __name__ == "__main__":
    main()
