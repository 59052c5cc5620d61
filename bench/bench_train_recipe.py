"""Which training recipe learns fastest on the CPU? (issue 11, experiment 2)

    python bench/bench_train_recipe.py TRAIN HELDOUT [--epochs 4] [--recipes NAME ...]
                                       [--work DIR] [--max-batches N]

Trains each named recipe (below: the ``authors`` preset as released, the ``cpu`` preset, and
the ``cpu`` preset with one of its changes taken back) on the labels/1 dataset TRAIN for the
same number of epochs with ``paintlabel train``, then scores every run on every capture of
the held-out dataset HELDOUT (a seed no run trained or tuned on) at the thresholds the run
chose on its own validation split. Prints one markdown row per recipe: wall time, training
captures/s, validation mean IoU, and held-out IoU / precision / recall per class and corner
F1@20px, with Canny-Depth's edge precision on HELDOUT for comparison.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import REPO, canny_precision, cli, heldout_scores  # noqa: E402

# name -> paintlabel train options; each "cpu-no-X" takes one of the cpu preset's changes back
RECIPES = {
    "authors": ["--preset", "authors"],
    "cpu": ["--preset", "cpu"],
    "cpu-minmax": ["--preset", "cpu", "--normalize", "minmax"],
    "cpu-no-dice": ["--preset", "cpu", "--dice-weight", "0"],
    "cpu-steplr": ["--preset", "cpu", "--lr-schedule", "step", "--lr", "1e-3"],
    "cpu-fp32": ["--preset", "cpu", "--precision", "fp32"],
    "cpu-width24": ["--preset", "cpu", "--width", "24"],
    "cpu-stride3": ["--preset", "cpu", "--stride", "3"],
}


def row(name: str, run: Path, heldout: Path) -> str:
    metrics = json.loads((run / "metrics.json").read_text())
    scores = heldout_scores(run, heldout)
    best = max(h["validation"]["mean_iou@0.5"] for h in metrics["history"])
    seconds = metrics["training"]["seconds"]  # the whole run: epochs, validation, scoring
    cells = [name, f"{seconds:.0f} s", f"{metrics['training']['captures_per_second']:.1f}",
             f"{best:.3f}"]
    for cls in ("corner", "outer_edge", "inner_edge"):
        s = scores[cls]
        cells.append(f"{s['iou@val']:.3f}")
    outer = scores["outer_edge"]
    cells.append(f"{outer['precision@val']:.3f} / {outer['recall@val']:.3f}")
    cells.append(f"{scores['inner_edge']['precision@val']:.3f} / "
                 f"{scores['inner_edge']['recall@val']:.3f}")
    cells.append(f"{scores['corner']['f1@20px@val']:.3f}")
    return "| " + " | ".join(cells) + " |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("train", type=Path)
    parser.add_argument("heldout", type=Path)
    parser.add_argument("--work", type=Path,
                        default=Path(tempfile.gettempdir()) / "bench_train_recipe")
    parser.add_argument("--epochs", type=int, default=4)
    parser.add_argument("--max-batches", type=int, default=None)
    parser.add_argument("--recipes", nargs="+", default=list(RECIPES), choices=list(RECIPES))
    args = parser.parse_args()
    sys.path.insert(0, str(REPO))
    print("| recipe | time | captures/s | validation mean IoU@0.5 | held-out corner IoU@val | "
          "outer IoU@val | inner IoU@val | outer P / R | inner P / R | corner F1@20px |")
    print("|---|---|---|---|---|---|---|---|---|---|", flush=True)
    for name in args.recipes:
        run = args.work / name
        options = [*RECIPES[name], "--epochs", str(args.epochs)]
        if args.max_batches:
            options += ["--max-batches", str(args.max_batches)]
        if not (run / "metrics.json").is_file():
            cli("train", str(args.train), *options, "--out", str(run), "--overwrite")
        print(row(name, run, args.heldout), flush=True)
    edge, _ = canny_precision(args.heldout, ("train", "validation", "test"))
    print(f"Canny-Depth on {args.heldout}: {100 * edge:.1f} % of its edge pixels within 2 px "
          "of a true outer edge", flush=True)


if __name__ == "__main__":
    main()
