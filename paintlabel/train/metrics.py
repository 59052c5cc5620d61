"""Segmentation metrics per class (docs/algorithm.md), accumulated over a split.

Per class: IoU at thresholds 0.5 and 0.6, precision, recall and F1 at 0.5, and average
precision over all pixels (from 1024-bin histograms of the predicted probability, so a
whole split fits in a few counters); for corners also F1@20px: predicted corner blobs
against true corner blobs, matched within 20 pixels of the full-resolution depth image.

Bin ``b`` of the histograms holds the probabilities in (b / 1024, (b + 1) / 1024] (bin 0
also 0), so the pixels above any threshold ``b / 1024`` are exactly the bins from ``b`` up:
the histograms give IoU, precision and recall at every one of those 1023 thresholds, which
is how :func:`choose_thresholds` picks the operating point on the validation split.
"""

from __future__ import annotations

import cv2
import numpy as np

from schemas.labels import MASK_CLASSES

BINS = 1024
MATCH_PX = 20.0
# issue 25's goal for the outer edge is stated as "precision >= 0.6 at recall >= 0.6": the
# best precision over the thresholds whose recall is at least this (from the histograms)
GOAL_RECALL = 0.6
# corner thresholds tried for F1@20px (blob matching per threshold): the histogram
# thresholds b / 1024 nearest 0.05, 0.10, ..., 0.95 (0.5 exactly)
CORNER_GRID = tuple(round(0.05 * i * BINS) / BINS for i in range(1, 20))
CRITERION = {
    "corner": "max F1@20px over the 19 thresholds b/1024 nearest 0.05..0.95 (ties: the higher "
              "IoU, then the nearest to 0.5)",
    "outer_edge": "max IoU over the 1023 thresholds b/1024, b = 1..1023 (ties: the nearest "
                  "to 0.5)",
    "inner_edge": "max IoU over the 1023 thresholds b/1024, b = 1..1023 (ties: the nearest "
                  "to 0.5)",
}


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


def _ratio(a, b) -> float:
    return float(a / b) if b else 0.0


def _f1(precision: float, recall: float) -> float:
    return 2 * precision * recall / (precision + recall) if precision + recall else 0.0


def histogram_bin(threshold: float) -> int:
    """The bin b with b / 1024 == threshold; ValueError for a threshold off that lattice."""
    b = threshold * BINS
    if not (0 < b < BINS and b == int(b)):
        raise ValueError(f"threshold {threshold} is not one of b/{BINS}, b = 1..{BINS - 1}")
    return int(b)


class SegmentationMetrics:
    def __init__(self, stride: int = 1, corner_thresholds=(0.5,)):
        self.stride = stride  # network pixels -> depth-image pixels, for the 20 px radius
        self.counts = {t: np.zeros((3, 3), np.int64) for t in (0.5, 0.6)}  # tp, fp, fn
        self.positive_hist = np.zeros((3, BINS), np.int64)
        self.negative_hist = np.zeros((3, BINS), np.int64)
        # matched, predicted, true corner blobs at each threshold (0.5 for f1@20px)
        self.corner_blobs = {t: np.zeros(3, np.int64)
                             for t in dict.fromkeys((0.5, *corner_thresholds))}

    @property
    def corner(self) -> np.ndarray:
        return self.corner_blobs[0.5]

    def add(self, probabilities: np.ndarray, targets: np.ndarray) -> None:
        """Probabilities and 0/1 targets, (B, 3, H, W) numpy arrays."""
        truth = targets > 0.5
        for threshold, counts in self.counts.items():
            predicted = probabilities > threshold
            counts[:, 0] += (predicted & truth).sum(axis=(0, 2, 3))
            counts[:, 1] += (predicted & ~truth).sum(axis=(0, 2, 3))
            counts[:, 2] += (~predicted & truth).sum(axis=(0, 2, 3))
        # bin b: (b / BINS, (b + 1) / BINS]; exact, BINS being a power of two
        bins = np.clip(np.ceil(probabilities * BINS).astype(np.int64) - 1, 0, BINS - 1)
        for c in range(3):
            self.positive_hist[c] += np.bincount(bins[:, c][truth[:, c]], minlength=BINS)
            self.negative_hist[c] += np.bincount(bins[:, c][~truth[:, c]], minlength=BINS)
        for p, t in zip(probabilities[:, 0], truth[:, 0], strict=True):
            true_blobs = _blobs(t) * self.stride
            for threshold, blobs in self.corner_blobs.items():
                predicted_blobs = _blobs(p > threshold) * self.stride
                blobs += (match_points(predicted_blobs, true_blobs, MATCH_PX),
                          len(predicted_blobs), len(true_blobs))

    def reduce(self, reduce_sum) -> None:
        """Every counter replaced by ``reduce_sum(counter)`` (the sum over processes)."""
        for key in self.counts:
            self.counts[key] = reduce_sum(self.counts[key])
        self.positive_hist = reduce_sum(self.positive_hist)
        self.negative_hist = reduce_sum(self.negative_hist)
        for key in self.corner_blobs:
            self.corner_blobs[key] = reduce_sum(self.corner_blobs[key])

    def average_precision(self, c: int) -> float:
        tp = np.cumsum(self.positive_hist[c][::-1])
        fp = np.cumsum(self.negative_hist[c][::-1])
        positives = tp[-1]
        if positives == 0:
            return float("nan")
        precision = tp / np.maximum(tp + fp, 1)
        recall = tp / positives
        return float(np.sum(np.diff(np.concatenate([[0.0], recall])) * precision))

    def counts_above(self, c: int) -> np.ndarray:
        """(BINS, 3) tp, fp, fn of class c at every threshold b / BINS (row b; row 0 is
        p >= 0, i.e. every pixel)."""
        tp = np.cumsum(self.positive_hist[c][::-1])[::-1]
        fp = np.cumsum(self.negative_hist[c][::-1])[::-1]
        return np.stack([tp, fp, self.positive_hist[c].sum() - tp], axis=1)

    def precision_at_recall(self, c: int, recall: float = GOAL_RECALL) -> float:
        """The highest precision of class c over the thresholds b / BINS whose recall is at
        least ``recall`` (0 where none reaches it): one point of the precision-recall curve,
        read off the split itself, not an operating point chosen elsewhere."""
        tp, fp, fn = self.counts_above(c)[1:].T
        reached = tp >= recall * (tp + fn) if (tp + fn).max(initial=0) else np.zeros(0, bool)
        if not reached.any():
            return 0.0
        return float((tp[reached] / np.maximum(tp[reached] + fp[reached], 1)).max())

    def iou_curve(self, c: int) -> np.ndarray:
        """IoU of class c at every threshold b / BINS (entry b)."""
        tp, fp, fn = self.counts_above(c).T
        union = tp + fp + fn
        return np.where(union > 0, tp / np.maximum(union, 1), 0.0)

    def corner_f1(self, threshold: float) -> float:
        matched, predicted, true = self.corner_blobs[threshold]
        return _f1(_ratio(matched, predicted), _ratio(matched, true))

    def at(self, c: int, threshold: float) -> dict:
        """IoU, precision, recall and F1 of class c at a threshold b / BINS (histograms)."""
        tp, fp, fn = self.counts_above(c)[histogram_bin(threshold)]
        precision, recall = _ratio(tp, tp + fp), _ratio(tp, tp + fn)
        return {"iou": _ratio(tp, tp + fp + fn), "precision": precision, "recall": recall,
                "f1": _f1(precision, recall)}

    def result(self, operating: dict | None = None) -> dict:
        """The metrics; with ``operating`` (a threshold per class, b / BINS values; the
        corner's among this object's corner thresholds) also ``iou@val``, ``precision@val``,
        ``recall@val``, ``f1@val`` per class, corner ``f1@20px@val`` and ``mean_iou@val``:
        the figures at the operating point chosen on validation."""
        out = {}
        for c, name in enumerate(MASK_CLASSES):
            tp, fp, fn = self.counts[0.5][c]
            tp6, fp6, fn6 = self.counts[0.6][c]
            precision = _ratio(tp, tp + fp)
            recall = _ratio(tp, tp + fn)
            out[name] = {
                "iou@0.5": _ratio(tp, tp + fp + fn),
                "iou@0.6": _ratio(tp6, tp6 + fp6 + fn6),
                "precision": precision, "recall": recall, "f1": _f1(precision, recall),
                "average_precision": self.average_precision(c),
                f"precision@recall{GOAL_RECALL:g}": self.precision_at_recall(c),
            }
            if operating is not None:
                out[name].update({f"{key}@val": value for key, value in
                                  self.at(c, operating[name]).items()})
        matched, predicted, true = self.corner
        out["corner"]["f1@20px"] = self.corner_f1(0.5)
        out["corner"]["blobs"] = {"matched": int(matched), "predicted": int(predicted),
                                  "true": int(true)}
        out["mean_iou@0.5"] = float(np.mean([out[n]["iou@0.5"] for n in MASK_CLASSES]))
        if operating is not None:
            out["corner"]["f1@20px@val"] = self.corner_f1(operating["corner"])
            out["mean_iou@val"] = float(np.mean([out[n]["iou@val"] for n in MASK_CLASSES]))
        return {k: (float(v) if isinstance(v, np.floating) else v) for k, v in out.items()}


def choose_thresholds(metrics: SegmentationMetrics) -> dict[str, float]:
    """The operating point: per class the threshold that maximises the criterion
    (:data:`CRITERION`) on the split ``metrics`` accumulated (the validation split), its
    corner thresholds including :data:`CORNER_GRID`. Ties go to the threshold nearest 0.5,
    so a split with nothing to find gives 0.5."""
    chosen = {}
    candidates = np.arange(1, BINS)
    for c, name in enumerate(MASK_CLASSES):
        iou = metrics.iou_curve(c)
        if name == "corner":
            keys = [(metrics.corner_f1(t), iou[histogram_bin(t)], -abs(t - 0.5))
                    for t in CORNER_GRID]
            chosen[name] = CORNER_GRID[max(range(len(keys)), key=keys.__getitem__)]
        else:
            best = iou[candidates].max()
            ties = candidates[iou[candidates] == best]
            chosen[name] = float(ties[np.argmin(np.abs(ties - BINS // 2))] / BINS)
    return chosen
