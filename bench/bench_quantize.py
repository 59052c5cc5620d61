"""Does int8 keep the segmenter's accuracy? fp32 against int8 on labelled captures.

    python bench/bench_quantize.py --model paintlabel/models/sim-cloth-cpu \
        --calibration LABELS --labels LABELS2 [--int8 FOLDER] [--variants] [--work DIR]

Quantises ``--model`` (a model folder) on the train captures of ``--calibration``
(``paintlabel.predict.quantize``, what ``paintlabel export --int8`` runs), or takes the int8
model folder ``--int8``, and scores both through predict's own path
(``load_segmenter``: preprocessing and ONNX Runtime as ``predict`` runs them) on every
capture of ``--labels`` (all splits; give another recording than the calibration's for a
held-out figure): IoU per class at the folder's thresholds (``iou@val``, the metrics of
``paintlabel train``, at the network's resolution), its change (the goal: ``|dIoU| <= 0.01``
per class), the largest probability change, and the share of pixels whose class decision
``p > t`` flips. ``--variants`` also builds and scores QOperator, per-tensor weights and an
int8 head, with their latency (2 threads, median of 30; the load average beside it).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import folder_predictions, median_ms, onnx_session  # noqa: E402

from schemas.labels import MASK_CLASSES  # noqa: E402

VARIANTS = {  # name -> quantize_model_folder settings
    "QDQ per-channel, float head (default)": {},
    "QOperator per-channel, float head": {"quant_format": "QOperator"},
    "QDQ per-tensor, float head": {"per_channel": False},
    "QDQ per-channel, int8 head": {"float_head": False},
}


def network_probabilities(folder: Path, dataset: Path) -> tuple[np.ndarray, np.ndarray, dict]:
    """(N, 3, H', W') probabilities and targets at the network's resolution of every
    labelled capture of every split, and the folder's thresholds: stacked, to compare two
    networks pixel by pixel."""
    segmenter, predictions = folder_predictions(folder, dataset)
    pairs = list(predictions)
    return (np.stack([p for p, _ in pairs]), np.stack([t for _, t in pairs]),
            segmenter.thresholds)


def scores(probabilities: np.ndarray, targets: np.ndarray, thresholds: dict,
           stride: int) -> dict:
    from paintlabel.train.metrics import SegmentationMetrics

    metrics = SegmentationMetrics(stride, corner_thresholds=(thresholds["corner"],))
    metrics.add(probabilities, targets)
    return metrics.result(thresholds)


def latency_ms(folder: Path, threads: int = 2, runs: int = 30) -> float:
    session = onnx_session(folder / "model.onnx", threads)
    feed = {session.get_inputs()[0].name: np.zeros(
        [1, 1, *session.get_inputs()[0].shape[2:]], np.float32)}
    return median_ms(lambda: session.run(None, feed), runs)


def compare(name: str, fp32: tuple, int8_folder: Path, dataset: Path, stride: int,
            timing: bool) -> None:
    p32, targets, thresholds = fp32
    p8, _, thresholds8 = network_probabilities(int8_folder, dataset)
    assert thresholds8 == thresholds, "the int8 folder must keep the fp32 thresholds"
    base, quant = scores(p32, targets, thresholds, stride), scores(p8, targets, thresholds,
                                                                    stride)
    t = np.array([thresholds[c] for c in MASK_CLASSES])[None, :, None, None]
    flips = ((p32 > t) != (p8 > t)).mean(axis=(0, 2, 3))
    deltas = [quant[c]["iou@val"] - base[c]["iou@val"] for c in MASK_CLASSES]
    line = "  ".join(f"{c} {base[c]['iou@val']:.4f} -> {quant[c]['iou@val']:.4f} "
                     f"(d {d:+.4f}, {100 * f:.2f} % px flip)"
                     for c, d, f in zip(MASK_CLASSES, deltas, flips, strict=True))
    verdict = "within 0.01" if max(abs(d) for d in deltas) <= 0.01 else "OUTSIDE 0.01"
    print(f"{name}: IoU@thr {line}; max |dp| {np.abs(p8 - p32).max():.3f}, mean |dp| "
          f"{np.abs(p8 - p32).mean():.4f}; {verdict}", flush=True)
    if timing:
        print(f"  latency 2 threads: {latency_ms(int8_folder):.1f} ms int8 (load "
              f"{os.getloadavg()[0]:.2f})", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", type=Path, required=True, help="fp32 model folder")
    parser.add_argument("--labels", type=Path, required=True,
                        help="labels/1 dataset scored (all splits)")
    parser.add_argument("--calibration", type=Path, help="labels/1 dataset (train split)")
    parser.add_argument("--captures", type=int, default=32, help="calibration captures")
    parser.add_argument("--int8", type=Path, help="an int8 model folder (else built)")
    parser.add_argument("--variants", action="store_true")
    parser.add_argument("--work", type=Path, default=None)
    args = parser.parse_args()
    from paintlabel.predict.model_folder import read_model_json
    from paintlabel.predict.quantize import quantize_model_folder

    stride = read_model_json(args.model).preprocess.stride
    fp32 = network_probabilities(args.model, args.labels)
    print(f"{len(fp32[0])} captures of {args.labels}; fp32 {args.model}; thresholds "
          f"{fp32[2]}; load {os.getloadavg()[0]:.2f}", flush=True)
    if args.variants:
        print(f"  latency 2 threads: {latency_ms(args.model):.1f} ms fp32 (load "
              f"{os.getloadavg()[0]:.2f})", flush=True)
    if args.int8 is not None:
        compare(str(args.int8), fp32, args.int8, args.labels, stride, args.variants)
    if args.int8 is None or args.variants:
        if args.calibration is None:
            parser.error("--calibration is needed to build the int8 folders")
        work = args.work or Path(tempfile.mkdtemp(prefix="bench-quantize-"))
        for index, (name, settings) in enumerate(VARIANTS.items()):
            if index and not args.variants:
                break
            folder = work / f"int8-{index}"
            quantize_model_folder(args.model, folder, args.calibration, args.captures,
                                  overwrite=True, **settings)
            compare(name, fp32, folder, args.labels, stride, args.variants)


if __name__ == "__main__":
    main()
