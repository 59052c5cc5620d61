"""What limits a depth-only segmenter on the simulated cloth (issue 11's ceiling).

    python bench/bench_depth_ceiling.py LABELS TRUTH [TRUTH ...] [--stride 2]

LABELS is a ``labels/1`` dataset of ``paintlabel simulate`` recordings; each TRUTH is the
``.truth.parquet`` beside such a recording (the simulator's own segmentation of the same
captures). Two limits are measured, per class, at the network's resolution (the default
workspace crop, every ``--stride``-th pixel):

* **the labels themselves**: IoU of the HSV labels (what the network is trained and scored
  on) against the simulator's ground truth. A network cannot agree with the labels more
  often than the labels agree with a consistent truth, because their errors (paint bleeding
  across borders in the JPEG, shading, occlusion at fold lines) are not in the depth.
* **the depth**: the share of labelled pixels whose cloth lies within the sensor's noise of
  the table — height above the table (the crop's median depth; 5 x 5 median-filtered depth)
  under 2 sigma of the depth noise at that range (sigma = 1.5 mm (z / 0.7 m)^2). A flat
  cloth's border is such a pixel: its 2 mm step is about one sigma, so no depth-only method
  sees it pixel by pixel, only from its neighbourhood.
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path

import cv2
import numpy as np
import pyarrow.parquet as pq

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from paintlabel.io.png import decode_png  # noqa: E402
from paintlabel.train.config import DEFAULT_CROP  # noqa: E402
from schemas.labels import MASK_CLASSES, split_shards  # noqa: E402

SIGMA_MM_AT_0_7M = 1.5  # sim_robot/sensor.py's depth noise


def _window(image: np.ndarray, stride: int) -> np.ndarray:
    top, left, height, width = DEFAULT_CROP
    return image[top:top + height:stride, left:left + width:stride]


def _truth_masks(paths: list[Path]) -> dict:
    masks = {}
    for path in paths:
        for row in pq.read_table(path, columns=["recording", "capture_index",
                                                "mask"]).to_pylist():
            masks[(row["recording"], row["capture_index"])] = row["mask"]["bytes"]
    return masks


def measure(labels: Path, truths: list[Path], stride: int, split: str | None = None) -> dict:
    truth = _truth_masks(truths)
    splits, _ = split_shards(labels)
    shards = [s for name, group in splits.items() if split in (None, name) for s in group]
    counts = defaultdict(float)
    captures = 0
    for shard in shards:
        for row in pq.read_table(shard, columns=["recording", "capture_index", "depth",
                                                 "mask"]).to_pylist():
            key = (row["recording"], row["capture_index"])
            if key not in truth:
                continue
            captures += 1
            depth = decode_png(row["depth"]["bytes"])
            label = _window(decode_png(row["mask"]["bytes"]), stride) > 0
            true = _window(decode_png(truth[key]), stride) > 0
            smooth = _window(cv2.medianBlur(depth, 5), stride).astype(np.float32)
            valid = smooth > 0
            table = float(np.median(smooth[valid]))
            height = np.where(valid, table - smooth, 0.0)
            sigma = SIGMA_MM_AT_0_7M * (np.where(valid, smooth, table) / 700.0) ** 2
            flat = height < 2 * sigma
            for index, name in enumerate(MASK_CLASSES):
                a, b = label[..., index], true[..., index]
                counts[name, "both"] += np.count_nonzero(a & b)
                counts[name, "either"] += np.count_nonzero(a | b)
                counts[name, "labelled"] += np.count_nonzero(a)
                counts[name, "labelled_flat"] += np.count_nonzero(a & flat)
                counts[name, "true"] += np.count_nonzero(b)
                counts[name, "true_flat"] += np.count_nonzero(b & flat)
    result = {"captures": captures}
    for name in MASK_CLASSES:
        result[name] = {
            "label_vs_truth_iou": counts[name, "both"] / max(counts[name, "either"], 1),
            "labelled_within_noise": counts[name, "labelled_flat"] / max(
                counts[name, "labelled"], 1),
            "true_within_noise": counts[name, "true_flat"] / max(counts[name, "true"], 1)}
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("labels", type=Path)
    parser.add_argument("truths", type=Path, nargs="+")
    parser.add_argument("--stride", type=int, default=2)
    parser.add_argument("--split", default=None, help="only this split (default: all)")
    args = parser.parse_args()
    result = measure(args.labels, args.truths, args.stride, args.split)
    print(f"{result['captures']} captures, stride {args.stride}")
    print("| class | HSV labels vs simulator truth, IoU | labelled pixels within 2 sigma of "
          "the table | true pixels within 2 sigma |")
    print("|---|---|---|---|")
    for name in MASK_CLASSES:
        r = result[name]
        print(f"| {name} | {r['label_vs_truth_iou']:.3f} | "
              f"{100 * r['labelled_within_noise']:.1f} % | "
              f"{100 * r['true_within_noise']:.1f} % |")


if __name__ == "__main__":
    main()
