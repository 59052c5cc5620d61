"""Segmentation metrics per class (docs/algorithm.md), accumulated over a split.

Per class: IoU at thresholds 0.5 and 0.6, precision, recall and F1 at 0.5, and average
precision over all pixels (from 1024-bin histograms of the predicted probability, so a
whole split fits in a few counters); for corners also F1@20px: predicted corner blobs
against true corner blobs, matched within 20 pixels of the full-resolution depth image.
"""

from __future__ import annotations

import cv2
import numpy as np

from schemas.labels import MASK_CLASSES

BINS = 1024
MATCH_PX = 20.0


def _blobs(mask: np.ndarray) -> np.ndarray:
    count, _, _, centroids = cv2.connectedComponentsWithStats(mask.astype(np.uint8), 8)
    return centroids[1:count]


def match_points(predicted: np.ndarray, true: np.ndarray, radius: float) -> int:
    """Greedy one-to-one matching, closest pairs first: the number of matched pairs."""
    if not len(predicted) or not len(true):
        return 0
    distance = np.hypot(*(predicted[:, None, :] - true[None, :, :]).transpose(2, 0, 1))
    pairs = np.argwhere(distance <= radius)
    pairs = pairs[np.argsort(distance[pairs[:, 0], pairs[:, 1]], kind="stable")]
    used_p, used_t, matched = set(), set(), 0
    for p, t in pairs:
        if p not in used_p and t not in used_t:
            used_p.add(p)
            used_t.add(t)
            matched += 1
    return matched


class SegmentationMetrics:
    def __init__(self, stride: int = 1):
        self.stride = stride  # network pixels -> depth-image pixels, for the 20 px radius
        self.counts = {t: np.zeros((3, 3), np.int64) for t in (0.5, 0.6)}  # tp, fp, fn
        self.positive_hist = np.zeros((3, BINS), np.int64)
        self.negative_hist = np.zeros((3, BINS), np.int64)
        self.corner = np.zeros(3, np.int64)  # matched, predicted, true blobs

    def add(self, probabilities: np.ndarray, targets: np.ndarray) -> None:
        """Probabilities and 0/1 targets, (B, 3, H, W) numpy arrays."""
        truth = targets > 0.5
        for threshold, counts in self.counts.items():
            predicted = probabilities > threshold
            counts[:, 0] += (predicted & truth).sum(axis=(0, 2, 3))
            counts[:, 1] += (predicted & ~truth).sum(axis=(0, 2, 3))
            counts[:, 2] += (~predicted & truth).sum(axis=(0, 2, 3))
        bins = np.minimum((probabilities * BINS).astype(np.int64), BINS - 1)
        for c in range(3):
            self.positive_hist[c] += np.bincount(bins[:, c][truth[:, c]], minlength=BINS)
            self.negative_hist[c] += np.bincount(bins[:, c][~truth[:, c]], minlength=BINS)
        for p, t in zip(probabilities[:, 0] > 0.5, truth[:, 0], strict=True):
            predicted_blobs, true_blobs = _blobs(p) * self.stride, _blobs(t) * self.stride
            self.corner += (match_points(predicted_blobs, true_blobs, MATCH_PX),
                            len(predicted_blobs), len(true_blobs))

    def average_precision(self, c: int) -> float:
        tp = np.cumsum(self.positive_hist[c][::-1])
        fp = np.cumsum(self.negative_hist[c][::-1])
        positives = tp[-1]
        if positives == 0:
            return float("nan")
        precision = tp / np.maximum(tp + fp, 1)
        recall = tp / positives
        return float(np.sum(np.diff(np.concatenate([[0.0], recall])) * precision))

    def result(self) -> dict:
        out = {}
        for c, name in enumerate(MASK_CLASSES):
            tp, fp, fn = self.counts[0.5][c]
            tp6, fp6, fn6 = self.counts[0.6][c]
            precision = tp / (tp + fp) if tp + fp else 0.0
            recall = tp / (tp + fn) if tp + fn else 0.0
            out[name] = {
                "iou@0.5": tp / (tp + fp + fn) if tp + fp + fn else 0.0,
                "iou@0.6": tp6 / (tp6 + fp6 + fn6) if tp6 + fp6 + fn6 else 0.0,
                "precision": precision, "recall": recall,
                "f1": 2 * precision * recall / (precision + recall) if precision + recall else 0.0,
                "average_precision": self.average_precision(c),
            }
        matched, predicted, true = self.corner
        p = matched / predicted if predicted else 0.0
        r = matched / true if true else 0.0
        out["corner"]["f1@20px"] = 2 * p * r / (p + r) if p + r else 0.0
        out["corner"]["blobs"] = {"matched": int(matched), "predicted": int(predicted),
                                  "true": int(true)}
        out["mean_iou@0.5"] = float(np.mean([out[n]["iou@0.5"] for n in MASK_CLASSES]))
        return {k: (float(v) if isinstance(v, np.floating) else v) for k, v in out.items()}
