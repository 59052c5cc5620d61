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
from common import REPO, cli, simulate_into  # noqa: E402

SEEDS = {"all": 300, "on_table": 301, "heldout": 302}


def make_dataset(work: Path, name: str, keep: str, seed: int, seconds: float) -> Path:
    workspace = work / name
    labels = workspace / "labels"
    if not (labels / "meta" / "info.json").is_file():
        cli("extract", str(simulate_into(workspace, seed, seconds, keep)), "--overwrite")
        cli("label", str(workspace / "frames"), "--workers", "2", "--overwrite")
    return labels


def heldout_scores(run: Path, dataset: Path) -> dict:
    """The run on every capture of ``dataset``, at 0.5/0.6 and at the run's thresholds."""
    from torch.utils.data import DataLoader

    from paintlabel.train.data import LabelsDataset
    from paintlabel.train.evaluate import accumulate
    from paintlabel.train.operating_point import load_thresholds
    from paintlabel.train.run_folder import load_run
    from schemas.labels import split_shards

    model, config = load_run(run)
    thresholds, _ = load_thresholds(run)
    splits, _ = split_shards(dataset)
    shards = [shard for name in ("train", "validation", "test") for shard in splits[name]]
    loader = DataLoader(LabelsDataset(shards, config.preprocess), batch_size=8)
    metrics = accumulate(model, loader, "cpu", config.preprocess.stride,
                         corner_thresholds=(0.5, thresholds["corner"]))
    return metrics.result(thresholds)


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
            cli("train", str(labels), "--epochs", str(args.epochs), "--out", str(run),
                "--overwrite")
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
