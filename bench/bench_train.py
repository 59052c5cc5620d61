"""Benchmark the segmenter (issue 6's figures).

    python bench/bench_train.py latency
    python bench/bench_train.py train [--work DIR] [--seed 11] [--seconds 600] [--epochs 6]

``latency``: the ``authors`` U-Net on one 243 x 255 input (the authors' 255 x 243 crop at
stride 2), PyTorch and ONNX Runtime, on 1 and 2 CPU threads (median of 50 runs).

``train``: simulates a recording with a seed the label thresholds were not tuned on (10
minutes at 5 fps by default), extracts and labels it (``--paint sim``), trains the
``authors`` preset on the CPU for ``--epochs`` epochs, and reports test IoU@0.5 per class
and corner F1@20px from the run's metrics.json, the training throughput and the data
loader's share of it, and the Canny-Depth baseline on the same test captures: the precision
of its edge pixels against the true outer edge (real edges vs folds), next to the network's.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import REPO, canny_precision, cli, simulated_recording  # noqa: E402


def latency() -> None:
    import onnxruntime as ort
    import torch

    from paintlabel.train.config import PRESETS
    from paintlabel.train.unet import build_model

    model = build_model(PRESETS["authors"]["network"]).for_inference()  # as predict runs it
    x = torch.rand(1, 1, 243, 255)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "m.onnx"
        torch.onnx.export(model, (x,), path, input_names=["depth"], output_names=["logits"],
                          opset_version=17, dynamo=False)
        for threads in (1, 2):
            torch.set_num_threads(threads)
            with torch.inference_mode():
                for _ in range(5):
                    model(x)
                times = []
                for _ in range(50):
                    started = time.perf_counter()
                    model(x)
                    times.append(time.perf_counter() - started)
            print(f"PyTorch, {threads} thread(s): {1e3 * statistics.median(times):.1f} ms")
            options = ort.SessionOptions()
            options.intra_op_num_threads = threads
            options.inter_op_num_threads = 1
            session = ort.InferenceSession(str(path), options)
            feed = {"depth": x.numpy()}
            for _ in range(5):
                session.run(None, feed)
            times = []
            for _ in range(50):
                started = time.perf_counter()
                session.run(None, feed)
                times.append(time.perf_counter() - started)
            print(f"ONNX Runtime, {threads} thread(s): {1e3 * statistics.median(times):.1f} ms")


def train_figures(args) -> None:
    frames, _ = simulated_recording(args.work, args.seed, args.seconds)
    labels = args.work / f"seed{args.seed}" / "labels"
    if not labels.is_dir():
        cli("label", str(frames.parent), "--paint", "sim", "--workers", "2", "--out",
            str(labels), "--overwrite")
    run = args.work / f"seed{args.seed}" / "runs" / "authors"
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "paintlabel", "train", str(labels), "--out", str(run),
                    "--preset", "authors", "--epochs", str(args.epochs), "--overwrite",
                    "--loader-workers", "2"], check=True, cwd=REPO)
    print(f"training wall time: {time.perf_counter() - started:.0f} s")
    metrics = json.loads((run / "metrics.json").read_text())
    info = json.loads((labels / "meta" / "info.json").read_text())
    print("dataset rows:", {s: info["splits"][s]["rows"] for s in info["splits"]})
    test = metrics["test"]
    for name in ("corner", "outer_edge", "inner_edge"):
        r = test[name]
        print(f"test {name:11s} IoU@0.5 {r['iou@0.5']:.3f}  IoU@0.6 {r['iou@0.6']:.3f}  "
              f"precision {r['precision']:.3f}  recall {r['recall']:.3f}  "
              f"AP {r['average_precision']:.3f}")
    print(f"test corner F1@20px {test['corner']['f1@20px']:.3f} ({test['corner']['blobs']})")
    print(f"best epoch {metrics['best_epoch']} of {len(metrics['history'])}; "
          f"validation mean IoU per epoch: "
          + ", ".join(f"{h['validation']['mean_iou@0.5']:.3f}" for h in metrics["history"]))
    training = metrics["training"]
    print(f"training throughput {training['captures_per_second']:.1f} captures/s, data "
          f"loader share {100 * training['loader_share']:.1f} %")
    edge, anywhere = canny_precision(labels)
    print(f"Canny-Depth edge pixels on the test split: {100 * edge:.1f} % on a true outer edge "
          f"(within 2 px), {100 * anywhere:.1f} % on any painted region; the network's "
          f"outer-edge precision: {100 * test['outer_edge']['precision']:.1f} %")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("what", choices=["latency", "train"])
    parser.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "bench_train")
    parser.add_argument("--seed", type=int, default=11)
    parser.add_argument("--seconds", type=float, default=600.0)
    parser.add_argument("--epochs", type=int, default=6)
    args = parser.parse_args()
    sys.path.insert(0, str(REPO))
    if args.what == "latency":
        latency()
    else:
        train_figures(args)


if __name__ == "__main__":
    main()
