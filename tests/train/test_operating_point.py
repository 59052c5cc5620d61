"""The operating point: per-class thresholds chosen on validation (thresholds.json), the
metrics at them, and ``segment`` / ``paintlabel predict`` selecting grasps at them."""

from __future__ import annotations

import json
import shutil

import cv2
import numpy as np
import pytest
import torch
from torch.utils.data import DataLoader

from paintlabel.grasp.inputs import binary
from paintlabel.io.png import decode_png, encode_png
from paintlabel.predict.config import PredictConfig
from paintlabel.predict.segmenter import (
    load_segmenter,
    operating_maps,
    probabilities,
    segment,
    to_uint8,
)
from paintlabel.predict.stage import depth_images, predict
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


def test_thresholds_are_the_validation_iou_maximisers(run):
    out, summary = run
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


def test_metrics_report_validation_and_test_at_the_operating_point(run):
    out, _ = run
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


def test_operating_maps_threshold_at_one_half_exactly_where_p_exceeds_t():
    rng = np.random.default_rng(1)
    p = rng.random((3, 50, 60)).astype(np.float32)
    thresholds = {"corner": 0.9, "outer_edge": 0.0625, "inner_edge": 0.37}
    for c, name in enumerate(MASK_CLASSES):  # values at and next to the threshold
        t = np.float32(thresholds[name])
        p[c, 0, :3] = [t, np.nextafter(t, np.float32(1)), np.nextafter(t, np.float32(0))]
    maps = operating_maps(p, thresholds)
    for c, name in enumerate(MASK_CLASSES):
        assert np.array_equal(binary(maps[c]), p[c] > thresholds[name]), name
        assert np.all(np.diff(maps[c].ravel()[np.argsort(p[c].ravel(), kind="stable")]
                              .astype(int)) >= 0)  # monotone in p
    plain = operating_maps(p, dict.fromkeys(MASK_CLASSES, 0.5))
    assert np.array_equal(plain, to_uint8(p))  # 0.5 everywhere: the 8-bit probabilities


def copy_run(out, tmp_path, thresholds):
    copy = tmp_path / "run"
    shutil.copytree(out, copy)
    if thresholds is None:
        (copy / "thresholds.json").unlink()
    else:
        document = json.loads((copy / "thresholds.json").read_text())
        (copy / "thresholds.json").write_text(json.dumps({**document, **thresholds}))
    return copy


def outer_pixels(run_dir, depths):
    segmenter = load_segmenter(run_dir)
    found = []
    for _, depth in depths:
        observation = segment(segmenter, depth)
        p = probabilities(segmenter, depth)
        mask = binary(observation.outer)
        assert np.array_equal(mask, p[1] > segmenter.thresholds["outer_edge"])
        found.append(int(mask.sum()))
    return segmenter, sum(found)


def test_segment_and_predict_select_at_the_runs_thresholds(run, tiny_dataset, tmp_path):
    out, _ = run
    frames = tiny_dataset.parent / "frames" / "tiny"
    depths = list(depth_images(frames))[:4]
    high = dict.fromkeys(MASK_CLASSES, 0.99)
    low = {"corner": 0.01, "outer_edge": 0.01, "inner_edge": 0.99}  # no outer/inner overlap
    strict, loose = (copy_run(out, tmp_path / name, values)
                     for name, values in (("high", high), ("low", low)))
    segmenter, few = outer_pixels(strict, depths)
    assert segmenter.thresholds == high and segmenter.thresholds_chosen
    _, many = outer_pixels(loose, depths)
    assert few < many
    records = {}
    for name, run_dir, values in (("high", strict, high), ("low", loose, low)):
        target = tmp_path / f"pred-{name}"
        summary = predict(PredictConfig(model=run_dir, source=frames, out=target,
                                        progress=False))
        used = json.loads((target / "predict.json").read_text())
        assert used["thresholds"] == values and used["thresholds_from"] == "thresholds.json"
        assert "outer_edge 0.990" in summary.line() or "outer_edge 0.010" in summary.line()
        records[name] = [json.loads(line) for line in
                         (target / "predictions.jsonl").read_text().splitlines()]
        # the PNGs stay true probabilities, whatever the thresholds
        first = records[name][0]["name"]
        png = decode_png((target / f"{first}.outer_edge.png").read_bytes())
        depth = dict(depth_images(frames))[first]
        assert np.array_equal(png, to_uint8(probabilities(load_segmenter(run_dir), depth)[1]))
    assert records["high"] != records["low"]  # the grasps follow the thresholds


def test_a_run_without_thresholds_predicts_at_one_half(run, tiny_dataset, tmp_path):
    out, _ = run
    old = copy_run(out, tmp_path, None)
    segmenter = load_segmenter(old)
    assert segmenter.thresholds == dict.fromkeys(MASK_CLASSES, 0.5)
    assert not segmenter.thresholds_chosen
    frames = tiny_dataset.parent / "frames" / "tiny"
    name, depth = next(depth_images(frames))
    observation = segment(segmenter, depth)
    p = probabilities(segmenter, depth)
    for c, mask in enumerate((observation.corner, observation.outer, observation.inner)):
        assert np.array_equal(binary(mask), p[c] > 0.5)
    target = tmp_path / "pred"
    predict(PredictConfig(model=old, source=frames, out=target, progress=False))
    used = json.loads((target / "predict.json").read_text())
    assert used["thresholds"] == dict.fromkeys(MASK_CLASSES, 0.5)
    assert used["thresholds_from"] == "default"


def test_a_bad_thresholds_file_is_one_clear_line(run, tmp_path):
    from tests.extract.helpers import assert_clean_error, run_cli

    out, _ = run
    bad = copy_run(out, tmp_path, {"outer_edge": 1.5})
    png = tmp_path / "one.png"
    png.write_bytes(encode_png(np.full((288, 320), 700, np.uint16)))
    assert_clean_error(run_cli("predict", png, "--model", bad, "--out", tmp_path / "p"),
                       "'outer_edge': must be a probability in (0, 1)")
