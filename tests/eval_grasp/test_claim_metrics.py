"""The claim's figures (paintlabel.eval_grasp.claim_metrics) on a tiny simulated recording,
for the shipped model and Canny-Depth: the mesh drawn where the simulator drew the cloth,
the figures agreeing with the project's own metrics and grasp selection."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from paintlabel.eval_grasp.claim_metrics import ClaimRules, chosen_uv, claim_metrics
from paintlabel.eval_grasp.uv_raster import lens, rasterise
from paintlabel.grasp.record import Grasp, GraspPoses
from paintlabel.io.png import decode_png
from paintlabel.models import default_model
from tests.helpers import tiny_simulated_workspace

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from bench_claim_metrics import episode_table, table  # noqa: E402

SHIPPED = default_model()  # the model predict runs without --model


@pytest.fixture(scope="module")
def simulated(tmp_path_factory) -> dict[str, Path]:
    """3 captures (0.6 s) of a simulated recording, extracted and labelled (as
    tests/predict's ``simulated``): ``{"labels", "truth"}``."""
    return tiny_simulated_workspace(tmp_path_factory.mktemp("claim-ws"))


@pytest.fixture(scope="module")
def result(simulated) -> dict:
    return claim_metrics(SHIPPED, simulated["labels"], [simulated["truth"]])


def first_capture(simulated):
    """(depth, camera, intrinsics, truth row) of the dataset's first capture."""
    from paintlabel.eval_grasp.claim_metrics import _camera
    from paintlabel.grasp.dataset import read_capture
    from schemas.labels import split_shards

    _, metadata = split_shards(simulated["labels"])
    capture = read_capture(simulated["labels"], "train", 0)
    camera, intrinsics = _camera(metadata, capture.recording)
    truth = {(r["recording"], r["capture_index"]): r
             for r in pq.read_table(simulated["truth"]).to_pylist()}
    return capture, camera, intrinsics, truth[capture.recording, capture.capture_index]


def test_the_mesh_lands_where_the_simulator_drew_the_cloth(simulated):
    capture, camera, intrinsics, truth = first_capture(simulated)
    depth = capture.observation.depth_mm
    raster = rasterise(np.reshape(truth["vertex_xyz"], (-1, 3)),
                       np.reshape(truth["vertex_uv"], (-1, 2)), camera.camera_to_world,
                       lens(intrinsics), depth.shape)
    visible = decode_png(truth["visible"]["bytes"]) > 0
    assert visible.sum() > 1000
    iou = (raster.covered & visible).sum() / (raster.covered | visible).sum()
    assert iou > 0.95
    # the sensor's depth there is the mesh's top surface (1 mm above it) plus noise
    seen = raster.covered & visible & (depth > 0)
    difference_mm = depth[seen] - (raster.depth_m[seen] - 0.001) * 1000
    assert abs(np.median(difference_mm)) < 0.5
    assert np.percentile(np.abs(difference_mm), 90) < 5


def test_the_figures_are_all_there_and_json(result):
    assert result["captures"] == 3 and result["skipped"] == 0
    json.dumps(result)
    for name in ("model", "canny_depth"):
        figures = result[name]
        for key in ("fold_outer_share", "fold_outer_share_near", "outer_on_fold_share",
                    "outer_precision_labels", "outer_recall_labels",
                    "outer_precision_truth", "outer_recall_truth"):
            assert 0 <= figures[key] <= 1, (name, key)
        assert figures["fold_outer_share"] <= figures["fold_outer_share_near"]
        assert figures["fold_pixels"] == result["model"]["fold_pixels"] > 0
        grasps = figures["grasp_within_2cm"]
        assert grasps["captures"] == 3
        assert grasps["within"] == sum(r[name]["within"] for r in result["per_capture"])
        assert grasps["share"] == grasps["within"] / 3
    assert sum(r["fold_pixels"] for r in result["per_capture"]) == result["model"][
        "fold_pixels"]
    assert {"fold_pixels", "fold_outer_share", "grasp_within_2cm"} <= set(
        result["definitions"])
    assert result["segmenter"]["backend"] == "onnxruntime"
    assert result["segmenter"]["stride"] == 2


def test_precision_and_recall_are_the_training_metrics_at_the_operating_point(result):
    model = result["model"]
    assert model["outer_precision"] == pytest.approx(model["outer_precision_labels"])
    assert model["outer_recall"] == pytest.approx(model["outer_recall_labels"])
    assert model["threshold"] == result["segmenter"]["thresholds"]["outer_edge"]


def test_ours_is_the_grasp_paintlabel_predict_selects(simulated, result):
    from paintlabel.grasp import run_method
    from paintlabel.predict.segmenter import load_segmenter, segment

    capture, camera, _, _ = first_capture(simulated)
    segmenter = load_segmenter(SHIPPED)
    grasp = run_method("ours", segment(segmenter, capture.observation.depth_mm,
                                       camera=camera))
    record = result["per_capture"][0]["model"]
    assert grasp.found and (record["u"], record["v"]) == (grasp.u, grasp.v)
    if record["uv"] is not None:
        from paintlabel.eval_grasp.judge import feature_distance

        assert record["border_distance_m"] == pytest.approx(
            float(feature_distance(np.array(record["uv"]), 0.305, "edges")[0]), abs=1e-5)
        assert record["within"] == (record["border_distance_m"] <= 0.02)


def test_canny_depths_pixels_are_its_grasps_candidates(simulated, result):
    """Every pixel Canny-Depth can grasp is one the metric counts as its edge."""
    from paintlabel.grasp.baselines import canny_depth, canny_depth_edges

    capture, camera, _, _ = first_capture(simulated)
    observation = capture.observation
    edges, _ = canny_depth_edges(observation)
    for seed in range(5):
        grasp = canny_depth(observation, seed=seed)
        assert grasp.found and edges[grasp.v, grasp.u] > 0
    assert np.array_equal(canny_depth(observation).extra["score"], edges)


def test_a_stricter_fold_rule_finds_fewer_fold_pixels(simulated, result):
    """(and a loaded Segmenter is taken as it is)"""
    from paintlabel.eval_grasp.uv_raster import FoldRule
    from paintlabel.predict.segmenter import load_segmenter

    strict = claim_metrics(load_segmenter(SHIPPED), simulated["labels"],
                           [simulated["truth"]], rules=ClaimRules(fold=FoldRule(step_m=0.01)),
                           per_capture=False)
    assert 0 < strict["model"]["fold_pixels"] < result["model"]["fold_pixels"]
    assert strict["model"]["outer_precision"] == result["model"]["outer_precision"]
    assert "per_capture" not in strict


def test_captures_without_truth_are_skipped(simulated):
    out = claim_metrics(SHIPPED, simulated["labels"], [])
    assert out["captures"] == 0 and out["skipped"] == 3
    assert out["model"]["fold_outer_share"] is None
    assert out["model"]["grasp_within_2cm"]["share"] is None


class FakeRaster:
    """Two cloth pixels of a 3 x 3 image."""

    covered = np.zeros((3, 3), bool)
    covered[1, 1] = covered[1, 2] = True
    uv = np.full((3, 3, 2), np.nan)
    uv[1, 1], uv[1, 2] = (0.1, 0.1), (0.15, 0.01)
    xyz = np.full((3, 3, 3), np.nan)
    xyz[1, 1], xyz[1, 2] = (0.0, 0.0, 0.001), (0.01, 0.0, 0.001)


def grasp_at(row: int, col: int, point=None) -> Grasp:
    grasp = Grasp.at("test", row, col, 1.0, 0.0)
    if point is None:
        return grasp
    eye = np.eye(4)
    poses = GraspPoses(np.asarray(point, float), np.array([1.0, 0, 0]), eye, eye, eye, eye)
    return Grasp(method="test", u=col, v=row, alpha=0.0, poses=poses)


def test_a_grasp_pixel_on_the_cloth_takes_the_uv_it_shows():
    visible = FakeRaster.covered.astype(np.uint8)
    uv, off = chosen_uv(grasp_at(1, 2), FakeRaster, visible, 0.015)
    assert uv.tolist() == [0.15, 0.01] and off == 0.0


def test_a_grasp_pixel_off_the_cloth_takes_the_nearest_cloth_point_within_reach():
    visible = FakeRaster.covered.astype(np.uint8)
    uv, off = chosen_uv(grasp_at(0, 2, (0.012, 0.0, 0.0)), FakeRaster, visible, 0.015)
    assert uv.tolist() == [0.15, 0.01] and off == pytest.approx(math.hypot(0.002, 0.001))
    uv, off = chosen_uv(grasp_at(0, 2, (0.1, 0.0, 0.0)), FakeRaster, visible, 0.015)
    assert uv is None and off == pytest.approx(math.hypot(0.09, 0.001))
    uv, off = chosen_uv(Grasp.none("test", "nothing"), FakeRaster, visible, 0.015)
    assert uv is None and math.isinf(off)
    # a cloth pixel the simulator did not see is not the cloth
    uv, _ = chosen_uv(grasp_at(1, 2), FakeRaster, np.zeros((3, 3), np.uint8), 0.015)
    assert uv is None


def test_the_grasp_points_are_counted_per_simulated_episode(simulated, result):
    episodes = pq.read_table(simulated["truth"], columns=["episode"]).column("episode")
    assert [e["episode"] for e in result["by_episode"]] == sorted(set(episodes.to_pylist()))
    assert sum(e["captures"] for e in result["by_episode"]) == result["captures"]
    for name in ("model", "canny_depth"):
        assert sum(e[name] for e in result["by_episode"]) == result[name][
            "grasp_within_2cm"]["within"]
    # the bench's table: the episode summary rows, and one row per episode with --by-episode
    n = len(result["by_episode"])
    assert "| episodes with a majority of their grasp points within 2 cm | " in table(result)
    assert table(result).count(f" / {n} |") >= 2
    assert len(episode_table(result).splitlines()) == 2 + n
