"""Benchmark the segmenter (issue 6's figures).

    python bench/bench_train.py latency [--model paintlabel/models/NAME] [--int8 FOLDER |
        --calibration LABELS] [--runs 50] [--no-torch]
    python bench/bench_train.py step
    python bench/bench_train.py train [--work DIR] [--seed 11] [--seconds 600] [--epochs 6]

``latency``: the segmenter on one 243 x 255 input (the authors' 255 x 243 crop at stride 2),
PyTorch (float32 and bfloat16) and ONNX Runtime (``--model``: that model folder's
``model.onnx``, e.g. the shipped one, at each graph optimisation level; with ``--int8
FOLDER`` or ``--calibration LABELS`` also its int8 model folder), on 2 and 1 CPU threads
(median of ``--runs``, default 50), each with the load average beside it (``--no-torch``:
ONNX Runtime only).

``step``: seconds per training step on the CPU, float32 against bfloat16 autocast,
channels-last and ``torch.compile`` (the recipe's precision choice).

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
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import (  # noqa: E402
    REPO,
    canny_precision,
    cli,
    median_ms,
    onnx_session,
    simulated_recording,
)


def latency(model_folder: Path | None = None, int8: Path | None = None,
            calibration: Path | None = None, runs: int = 50, torch_too: bool = True) -> None:
    """The segmenter on one input, median of ``runs`` runs, 1 and 2 threads: PyTorch float32
    and bfloat16 autocast (``torch_too``), and ONNX Runtime — the model folder's
    ``model.onnx`` (the shipped model) if given, else a fresh ``cpu``-preset network (same
    shapes, same cost). With a model folder also its int8 folder (``int8``, or one made on
    the train captures of ``calibration``) and fp32 at each graph optimisation level."""
    import torch

    from paintlabel.train.config import TrainConfig
    from paintlabel.train.unet import build_model

    model = build_model(TrainConfig().network).for_inference()  # as predict runs it
    shape = (243, 255)
    if model_folder is not None:
        shape = tuple(json.loads((model_folder / "onnx.json").read_text())["shape"][2:])
    x = torch.rand(1, 1, *shape)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "m.onnx"
        if model_folder is not None:
            path = model_folder / "model.onnx"
        else:
            torch.onnx.export(model, (x,), path, input_names=["depth"],
                              output_names=["logits"], opset_version=17, dynamo=False)
        if model_folder is not None and int8 is None and calibration is not None:
            from paintlabel.predict.quantize import quantize_model_folder

            int8 = quantize_model_folder(model_folder, Path(tmp) / "int8", calibration).parent
        # name -> (model, optimisation level, whether idle threads spin: ORT's default yes;
        # no spinning gives the core back to other jobs, which matters on a shared CPU)
        variants = {"fp32, what predict runs (ORT_ENABLE_ALL, the default)": (
            path, "ALL", True)}
        if model_folder is not None:
            variants["fp32, ORT_ENABLE_EXTENDED (no NCHWc layout)"] = (
                path, "EXTENDED", True)
            variants["fp32, ORT_ENABLE_BASIC"] = (path, "BASIC", True)
            variants["fp32, ORT_ENABLE_ALL, no spinning"] = (path, "ALL", False)
        if int8 is not None:
            variants[f"int8 model folder {int8} (ORT_ENABLE_ALL)"] = (
                int8 / "model.onnx", "ALL", True)
            variants["int8, ORT_ENABLE_ALL, no spinning"] = (int8 / "model.onnx",
                                                             "ALL", False)
        print(f"input 1 x 1 x {shape[0]} x {shape[1]}; ONNX model {path} "
              f"({path.stat().st_size / 1e6:.1f} MB); median of {runs} runs; load average "
              f"{_load()}", flush=True)
        for threads in (2, 1):
            if torch_too:
                torch.set_num_threads(threads)
                with torch.inference_mode():
                    fp32 = median_ms(lambda: model(x), runs)

                    def bf16():
                        with torch.autocast("cpu", dtype=torch.bfloat16):
                            model(x)

                    half = median_ms(bf16, runs)
                print(f"PyTorch, {threads} thread(s): {fp32:.1f} ms float32, {half:.1f} ms "
                      f"bfloat16 autocast (load {_load()})", flush=True)
            for name, (onnx_path, optimisation, spinning) in variants.items():
                session = onnx_session(onnx_path, threads, spinning, optimisation)
                feed = {session.get_inputs()[0].name: x.numpy()}
                onnx_ms = median_ms(lambda s=session, f=feed: s.run(None, f), runs)
                print(f"ONNX Runtime, {threads} thread(s), {name}: {onnx_ms:.1f} ms (load "
                      f"{_load()})", flush=True)


def _load() -> str:
    return "/".join(f"{v:.2f}" for v in os.getloadavg())


def step_speed(compile_too: bool = True) -> None:
    """Seconds per training step of the ``cpu`` network (batch 8, 243 x 255, Adam, BCE) on
    the machine's threads: float32, bfloat16 autocast, channels-last bfloat16 and, with
    ``compile_too``, ``torch.compile`` in float32 and bfloat16 (median of 6 steps after 2)."""
    import torch

    from paintlabel.train.config import TrainConfig
    from paintlabel.train.unet import build_model

    torch.manual_seed(0)
    x = torch.randn(8, 1, 243, 255)
    y = (torch.rand(8, 3, 243, 255) > 0.9).float()
    variants = [("float32", False, False, False), ("bfloat16", True, False, False),
                ("bfloat16 channels-last", True, True, False)]
    if compile_too:
        variants += [("float32 torch.compile", False, False, True),
                     ("bfloat16 torch.compile", True, False, True)]
    for name, bf16, channels_last, compiled in variants:
        net = build_model(TrainConfig().network)
        if channels_last:
            net = net.to(memory_format=torch.channels_last)
        model = torch.compile(net) if compiled else net
        optimizer = torch.optim.Adam(net.parameters(), 1e-3)

        def step(model=model, optimizer=optimizer, bf16=bf16):
            with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
                out = model(x)
            loss = torch.nn.functional.binary_cross_entropy_with_logits(out.float(), y)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()

        started = time.perf_counter()
        step()  # the first step compiles
        first = time.perf_counter() - started
        seconds = median_ms(step, runs=6) / 1e3
        print(f"{name:24s} {seconds:.2f} s a step of 8 ({8 / seconds:.1f} captures/s; first "
              f"step {first:.1f} s)", flush=True)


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
    parser.add_argument("what", choices=["latency", "step", "train"])
    parser.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "bench_train")
    parser.add_argument("--seed", type=int, default=11)
    parser.add_argument("--seconds", type=float, default=600.0)
    parser.add_argument("--epochs", type=int, default=6)
    parser.add_argument("--model", type=Path, default=None,
                        help="latency: a model folder (model.onnx + onnx.json)")
    parser.add_argument("--int8", type=Path, default=None,
                        help="latency: an int8 model folder (paintlabel export --int8)")
    parser.add_argument("--calibration", type=Path, default=None,
                        help="latency: a labels/1 dataset to make --model's int8 folder on")
    parser.add_argument("--runs", type=int, default=50, help="latency: runs per median")
    parser.add_argument("--no-torch", action="store_true",
                        help="latency: ONNX Runtime only")
    args = parser.parse_args()
    sys.path.insert(0, str(REPO))
    if args.what == "latency":
        latency(args.model, args.int8, args.calibration, args.runs, not args.no_torch)
    elif args.what == "step":
        step_speed()
    else:
        train_figures(args)


if __name__ == "__main__":
    main()
