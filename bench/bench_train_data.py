"""Does training on the cloth as the robot sees it help? (issue 11, experiment 1)

    python bench/bench_train_data.py [--work DIR] [--seconds 120] [--epochs 6]

Two training sets of the same size, from ``paintlabel simulate`` with different seeds:
``--keep all`` (the cloth in every phase, held, lifted, falling) and ``--keep on_table``
(only the cloth let go on the table), each labelled 4:1:1 (the recording's own paint file)
and used to train the ``authors`` preset for ``--epochs`` epochs on the CPU. Both runs are
then scored on one held-out ``--keep on_table`` recording (a seed neither saw) — every one
of its captures — at 0.5 and at the run's own operating point (thresholds chosen on its
validation split): the situation of a grasp.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import REPO, cli, heldout_scores, simulate_into  # noqa: E402

SEEDS = {"all": 300, "on_table": 301, "heldout": 302}


def make_dataset(work: Path, name: str, keep: str, seed: int, seconds: float) -> Path:
    workspace = work / name
    labels = workspace / "labels"
    if not (labels / "meta" / "info.json").is_file():
        cli("extract", str(simulate_into(workspace, seed, seconds, keep)), "--overwrite")
        cli("label", str(workspace / "frames"), "--workers", "2", "--overwrite")
    return labels


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", type=Path,
                        default=Path(tempfile.gettempdir()) / "bench_train_data")
    parser.add_argument("--seconds", type=float, default=120.0)
    parser.add_argument("--epochs", type=int, default=6)
    args = parser.parse_args()
    sys.path.insert(0, str(REPO))
    heldout = make_dataset(args.work, "heldout", "on_table", SEEDS["heldout"],
                           args.seconds / 2)
    for keep in ("all", "on_table"):
        labels = make_dataset(args.work, keep, keep, SEEDS[keep], args.seconds)
        run = args.work / keep / "runs" / "authors"
        if not (run / "metrics.json").is_file():
            started = time.perf_counter()
            cli("train", str(labels), "--preset", "authors", "--epochs", str(args.epochs),
                "--out", str(run), "--overwrite")
            print(f"trained on --keep {keep} in {time.perf_counter() - started:.0f} s",
                  flush=True)
        rows = json.loads((labels / "meta" / "info.json").read_text())["splits"]
        scores = heldout_scores(run, heldout)
        line = [f"--keep {keep:8s} ({rows['train']['rows']} training captures, "
                f"{args.epochs} epochs) on the held-out table recording:"]
        for name in ("corner", "outer_edge", "inner_edge"):
            s = scores[name]
            line.append(f"{name} IoU@0.5 {s['iou@0.5']:.3f} IoU@val {s['iou@val']:.3f} "
                        f"P@val {s['precision@val']:.3f} R@val {s['recall@val']:.3f}")
        line.append(f"corner F1@20px@val {scores['corner']['f1@20px@val']:.3f}")
        print("\n  ".join(line), flush=True)


if __name__ == "__main__":
    main()
