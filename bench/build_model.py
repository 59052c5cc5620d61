"""Rebuild the model shipped in ``paintlabel/models/`` from nothing (issue 11).

    python bench/build_model.py [--work datasets/shipped] [--name sim-cloth25-cpu]
                                [--epochs 32] [--run cpu] [--train-args "..."] [--install]
                                [--vertices 25 --fps 15 ...]

1. simulates the training recordings (``paintlabel simulate --keep on_table``, seeds
   ``--train-seeds``, ``--train-seconds`` each at ``--fps``, on a cloth of ``--vertices``
   per side: the cloth lying on the table after drops, as the robot sees it) and one
   held-out recording (seed ``--heldout-seed``, never trained or tuned on);
2. extracts and labels them (the recordings' own paint file, 4:1:1 in six blocks per
   recording; labelled again when seeds were added);
3. trains the ``cpu`` preset (``paintlabel train --preset cpu --epochs N``) into
   ``WORK/runs/RUN`` (``--run``, default ``cpu``; ``--train-args`` adds options, such as
   ``--init-from`` an earlier run);
4. scores the run on every held-out capture at the thresholds it chose on validation, with
   Canny-Depth's edge precision and the label/depth ceilings (bench_depth_ceiling.py) on the
   same captures, and on its own training captures (how far it is from fitting them), into
   ``RUN/heldout.json``;
5. quantises the run to int8 (``paintlabel export RUN --int8``, calibrated on 64 of its
   training captures: what ``predict`` runs, issue 25) into ``RUN/int8`` and scores that
   folder the same way, and measures the claim on the simulator's truth (folds, the
   operating point, the grasp point, beside Canny-Depth: ``claim_metrics``) for both;
6. with ``--install``, copies the int8 folder's ``model.onnx`` and ``onnx.json``, with
   ``heldout.json`` and the run's ``metrics.json`` (the held-out figures added under
   ``heldout``) into ``paintlabel/models/NAME/`` (MODEL_CARD.md there is written by hand from
   these figures).

Every step is skipped when its output exists, so an interrupted build continues. Same seeds,
same machine: the same recordings, labels and weights.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_claim_metrics import table as claim_table  # noqa: E402
from bench_depth_ceiling import measure  # noqa: E402
from common import (  # noqa: E402
    REPO,
    canny_precision,
    cli,
    extract_and_label,
    folder_scores,
    heldout_scores,
    simulate_into,
)

# issue 25: the training set on the grasp benchmark's converged cloth (25 x 25, issue 24);
# 15 fps because the physics, not the rendering, is what a capture costs at 25 x 25 (6.6 s of
# a core per kept capture at 5 fps): three times the captures of the same simulated drops
# (the sim-cloth-cpu model of issue 11 was seeds 200-207, 60 s at 5 fps, 13 x 13; held out
# seed 900, 40 s)
TRAIN_SEEDS = tuple(range(200, 206))
HELDOUT_SEED = 900
TRAIN_SECONDS, HELDOUT_SECONDS = 20.0, 20.0
FPS, VERTICES = 15, 25


def dataset(workspace: Path, seeds, seconds: float, fps: int = FPS,
            vertices: int | None = VERTICES, blocks: bool = True) -> tuple[Path, list[Path]]:
    """(labels folder, truth files) of simulated on-table recordings of ``seeds``."""
    recordings = [simulate_into(workspace, seed, seconds, "on_table", fps=fps,
                                vertices=vertices) for seed in seeds]
    # ``blocks``: six per recording deal an exact 4:1:1 (the label stage's 5 s blocks leave a
    # 20 s recording no test split); the held-out set is scored whole, in the default blocks
    labels = extract_and_label(workspace, recordings,
                               block_seconds=seconds / 6 if blocks else None)
    return labels, [mkv.with_suffix(".truth.parquet") for mkv in recordings]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", type=Path, default=REPO / "datasets" / "shipped")
    parser.add_argument("--name", default="sim-cloth25-cpu")
    parser.add_argument("--epochs", type=int, default=32)
    parser.add_argument("--install", action="store_true")
    parser.add_argument("--vertices", type=int, default=VERTICES)
    parser.add_argument("--fps", type=int, default=FPS)
    parser.add_argument("--train-seeds", type=int, nargs="+", default=list(TRAIN_SEEDS))
    parser.add_argument("--train-seconds", type=float, default=TRAIN_SECONDS)
    parser.add_argument("--heldout-seed", type=int, default=HELDOUT_SEED)
    parser.add_argument("--heldout-seconds", type=float, default=HELDOUT_SECONDS)
    parser.add_argument("--run", default="cpu",
                        help="the run folder's name under WORK/runs (another name: another "
                             "run on the same data, e.g. one started with --init-from)")
    parser.add_argument("--train-args", default="",
                        help="more `paintlabel train` options, e.g. '--width 16 --lr 3e-3'")
    args = parser.parse_args()
    sys.path.insert(0, str(REPO))
    from paintlabel.eval_grasp.claim_metrics import claim_metrics

    train, _ = dataset(args.work / "train", args.train_seeds, args.train_seconds, args.fps,
                       args.vertices)
    heldout, heldout_truths = dataset(args.work / "heldout", [args.heldout_seed],
                                      args.heldout_seconds, args.fps, args.vertices,
                                      blocks=False)
    run = args.work / "runs" / args.run
    if not (run / "metrics.json").is_file():
        started = time.perf_counter()
        cli("train", str(train), "--preset", "cpu", "--epochs", str(args.epochs), "--out",
            str(run), *args.train_args.split(),
            "--resume" if (run / "checkpoint.pt").is_file() else "--overwrite")
        print(f"trained in {time.perf_counter() - started:.0f} s", flush=True)
    int8 = run / "int8"
    if not (int8 / "model.onnx").is_file():
        cli("export", str(run), "--int8", "--calibration", str(train),
            "--calibration-captures", "64", "--out", str(int8), "--overwrite")
    # what is shipped and what predict runs: the int8 folder, through ONNX Runtime
    scores = folder_scores(int8, heldout)
    fp32_scores = heldout_scores(run, heldout)
    # the same network on the captures it trained on: how far it is from fitting them at all
    fit = heldout_scores(run, train, ("train",))
    canny, _ = canny_precision(heldout, ("train", "validation", "test"))
    ceiling = measure(heldout, heldout_truths, stride=2)
    # issue 25: folds, the operating point and the grasp point on the simulator's truth,
    # the network as predict runs it beside Canny-Depth
    claim = claim_metrics(int8, heldout, heldout_truths, per_capture=False)
    claim_fp32 = claim_metrics(run, heldout, heldout_truths, per_capture=False)
    document = {"heldout_seed": args.heldout_seed, "train_seeds": args.train_seeds,
                "vertices": args.vertices, "fps": args.fps, "network": "int8",
                "scores": scores, "fp32_scores": fp32_scores, "training_split_scores": fit,
                "canny_depth_edge_precision": canny, "ceiling": ceiling, "claim": claim,
                "claim_fp32": claim_fp32}
    (run / "heldout.json").write_text(json.dumps(document, indent=2) + "\n")
    for name in ("corner", "outer_edge", "inner_edge"):
        s = scores[name]
        print(f"held-out {name:11s} IoU@val {s['iou@val']:.3f} P {s['precision@val']:.3f} "
              f"R {s['recall@val']:.3f} AP {s['average_precision']:.3f}")
    print(claim_table(claim))
    print(f"held-out corner F1@20px {scores['corner']['f1@20px@val']:.3f}; Canny-Depth edge "
          f"precision {canny:.3f}")
    if args.install:
        target = REPO / "paintlabel" / "models" / args.name
        target.mkdir(parents=True, exist_ok=True)
        for name in ("model.onnx", "onnx.json"):
            shutil.copyfile(int8 / name, target / name)
        shutil.copyfile(run / "heldout.json", target / "heldout.json")
        metrics = json.loads((run / "metrics.json").read_text())
        metrics["heldout"] = {key: document[key] for key in (
            "heldout_seed", "network", "scores", "fp32_scores", "claim")}
        (target / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
        print(f"installed into {target}")


if __name__ == "__main__":
    main()
