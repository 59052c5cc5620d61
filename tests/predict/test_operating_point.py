"""A run's operating point as predict applies it: ``operating_maps``, ``segment`` and
``paintlabel predict`` select at the per-class thresholds of thresholds.json (chosen by
training: tests/train/test_operating_point.py), at 0.5 without them, and refuse a bad file."""

from __future__ import annotations

import json
import shutil

import numpy as np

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
from schemas.labels import MASK_CLASSES
from tests.helpers import assert_clean_error, run_cli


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


def test_segment_and_predict_select_at_the_runs_thresholds(tiny_run, frames, tmp_path):
    out, _ = tiny_run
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


def test_a_run_without_thresholds_predicts_at_one_half(tiny_run, frames, tmp_path):
    out, _ = tiny_run
    old = copy_run(out, tmp_path, None)
    segmenter = load_segmenter(old)
    assert segmenter.thresholds == dict.fromkeys(MASK_CLASSES, 0.5)
    assert not segmenter.thresholds_chosen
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


def test_a_bad_thresholds_file_is_one_clear_line(tiny_run, tmp_path):
    out, _ = tiny_run
    bad = copy_run(out, tmp_path, {"outer_edge": 1.5})
    png = tmp_path / "one.png"
    png.write_bytes(encode_png(np.full((288, 320), 700, np.uint16)))
    assert_clean_error(run_cli("predict", png, "--model", bad, "--out", tmp_path / "p"),
                       "'outer_edge': must be a probability in (0, 1)")
