"""The operating point: per-class thresholds chosen on validation (thresholds.json) and the
metrics at them. (``segment`` / ``paintlabel predict`` selecting at them:
tests/predict/test_operating_point.py.)"""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest
import torch
from torch.utils.data import DataLoader

from paintlabel.train.config import from_dict
from paintlabel.train.data import LabelsDataset
from paintlabel.train.metrics import (
    BINS,
    CORNER_GRID,
    MATCH_PX,
    SegmentationMetrics,
    choose_thresholds,
    match_points,
)
from paintlabel.train.unet import build_model
from schemas.labels import MASK_CLASSES, split_shards

GRID = np.arange(1, BINS) / BINS


def split_predictions(out, split):
    """(probabilities, 0/1 targets), (N, 3, H, W), of the saved best weights on a split, run
    as training scores it (the bare network, batch norm not folded, the same batches)."""
    saved = torch.load(out / "model.pt", weights_only=False)
    config = from_dict(saved["config"])
    model = build_model(config.network)
    model.load_state_dict(saved["state_dict"])
    model.eval()
    shards, _ = split_shards(config.dataset)
    loader = DataLoader(LabelsDataset(shards[split], config.preprocess),
                        batch_size=config.batch_size)
    ps, ys = [], []
    with torch.no_grad():
        for x, y, _ in loader:
            ps.append(torch.sigmoid(model(x)).float().numpy())
            ys.append(y.numpy())
    return np.concatenate(ps), np.concatenate(ys) > 0.5, config.preprocess.stride


def brute_iou(p, truth, threshold):
    predicted = p > threshold
    union = (predicted | truth).sum()
    return (predicted & truth).sum() / union if union else 0.0


def brute_corner_f1(p, truth, threshold, stride):
    counts = np.zeros(3)
    for image, true in zip(p, truth, strict=True):
        blobs = []
        for mask in (image > threshold, true):
            n, _, _, centroids = cv2.connectedComponentsWithStats(mask.astype(np.uint8), 8)
            blobs.append(centroids[1:n] * stride)
        counts += (match_points(*blobs, MATCH_PX), len(blobs[0]), len(blobs[1]))
    precision = counts[0] / counts[1] if counts[1] else 0.0
    recall = counts[0] / counts[2] if counts[2] else 0.0
    return 2 * precision * recall / (precision + recall) if precision + recall else 0.0


def nearest_half(candidates):
    return min(candidates, key=lambda t: (abs(t - 0.5), t))


def test_thresholds_are_the_validation_iou_maximisers(tiny_run):
    out, summary = tiny_run
    document = json.loads((out / "thresholds.json").read_text())
    assert document["chosen_on"] == "validation" and set(document["criterion"]) == set(
        MASK_CLASSES)
    p, truth, stride = split_predictions(out, "validation")
    for c, name in enumerate(MASK_CLASSES):
        assert 0 < document[name] < 1 and document[name] == summary.thresholds[name]
        if name == "corner":  # F1@20px over the grid, ties: IoU, then nearest 0.5
            keys = {t: (brute_corner_f1(p[:, c], truth[:, c], t, stride),
                        brute_iou(p[:, c], truth[:, c], t)) for t in CORNER_GRID}
            best = max(keys.values())
            expected = nearest_half([t for t, key in keys.items() if key == best])
        else:  # IoU at every threshold b / 1024, ties: nearest 0.5
            ious = np.array([brute_iou(p[:, c], truth[:, c], t) for t in GRID])
            expected = nearest_half(list(GRID[ious == ious.max()]))
            assert ious.max() > ious[BINS // 2 - 1]  # better than 0.5 on this tiny run
        assert document[name] == expected, name


def test_metrics_report_validation_and_test_at_the_operating_point(tiny_run):
    out, _ = tiny_run
    metrics = json.loads((out / "metrics.json").read_text())
    thresholds = json.loads((out / "thresholds.json").read_text())
    assert metrics["thresholds"] == {name: thresholds[name] for name in MASK_CLASSES}
    for split in ("validation", "test"):
        p, truth, stride = split_predictions(out, split)
        scores = metrics[split]
        for c, name in enumerate(MASK_CLASSES):
            for key in ("iou@val", "precision@val", "recall@val", "f1@val", "iou@0.5"):
                assert 0 <= scores[name][key] <= 1, (split, name, key)
            # test: held-out figures at the thresholds validation chose
            iou = brute_iou(p[:, c], truth[:, c], thresholds[name])
            assert scores[name]["iou@val"] == pytest.approx(iou, abs=1e-12), (split, name)
            assert scores[name]["iou@0.5"] == pytest.approx(brute_iou(p[:, c], truth[:, c],
                                                                      0.5), abs=1e-12)
        assert scores["corner"]["f1@20px@val"] == pytest.approx(
            brute_corner_f1(p[:, 0], truth[:, 0], thresholds["corner"], stride))
        assert scores["mean_iou@val"] == pytest.approx(
            np.mean([scores[n]["iou@val"] for n in MASK_CLASSES]))
    onnx = json.loads((out / "onnx.json").read_text())
    assert onnx["thresholds"] == metrics["thresholds"]


def test_histogram_counts_equal_direct_counts_and_the_choice_is_known():
    rng = np.random.default_rng(0)
    truth = rng.random((2, 3, 30, 40)) < 0.2
    p = np.where(truth, rng.uniform(0.3, 1.0, truth.shape), rng.uniform(0, 0.7, truth.shape))
    p = p.astype(np.float32)
    p[0, :, 0, :8] = [0.5, 0.25, 0.75, 1.0, 0.0, 1 / BINS, 0.6, 0.5]  # on bin edges
    metrics = SegmentationMetrics(stride=1)
    metrics.add(p, truth.astype(np.float32))
    result = metrics.result(dict.fromkeys(MASK_CLASSES, 0.5))
    for c, name in enumerate(MASK_CLASSES):
        assert result[name]["iou@val"] == result[name]["iou@0.5"]  # histogram == direct
        assert result[name]["precision@val"] == result[name]["precision"]
        for t in (0.25, 0.75, 0.875):
            assert metrics.at(c, t)["iou"] == pytest.approx(brute_iou(p[:, c], truth[:, c], t),
                                                            abs=1e-15)
    # positives at 0.9, negatives up to 0.8: every threshold in [0.8, 0.9) is perfect;
    # the tie goes to the one nearest 0.5
    known = np.where(truth, 0.9, rng.uniform(0, 0.8, truth.shape)).astype(np.float32)
    known[~truth] = np.where(np.arange((~truth).sum()) % 97 == 0, 0.8, known[~truth])
    sweep = SegmentationMetrics(stride=1, corner_thresholds=CORNER_GRID)
    sweep.add(known, truth.astype(np.float32))
    chosen = choose_thresholds(sweep)
    assert chosen["outer_edge"] == chosen["inner_edge"] == 820 / BINS  # first b/1024 >= 0.8
    # the corner grid's only perfect threshold: 870/1024 (819/1024 < 0.8, 922/1024 > 0.9)
    assert chosen["corner"] == 870 / BINS and sweep.corner_f1(chosen["corner"]) == 1
    assert sweep.at(0, chosen["corner"])["iou"] == 1 and sweep.corner_f1(819 / BINS) < 1
    nothing = SegmentationMetrics(stride=1, corner_thresholds=CORNER_GRID)
    nothing.add(np.zeros((1, 3, 8, 8), np.float32), np.zeros((1, 3, 8, 8), np.float32))
    assert choose_thresholds(nothing) == dict.fromkeys(MASK_CLASSES, 0.5)
