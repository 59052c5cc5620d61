"""Labels from a simulated recording agree with the simulator's ground truth."""

import cv2
import numpy as np
import pyarrow.parquet as pq
import pytest

from paintlabel.extract import ExtractConfig, extract
from paintlabel.label import RecordingFacts, label_capture, load_paint
from schemas import FRAMES_V1
from schemas.parquet import contract_shards, iter_rows


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    from paintlabel.simulate import SimulateConfig, simulate

    root = tmp_path_factory.mktemp("simlabel")
    summary = simulate(SimulateConfig(out=root / "rec.mkv", seconds=1.6, segment_seconds=0.8,
                                      seed=11, progress=False))
    frames = root / "frames"
    extract(ExtractConfig(recording=root / "rec.mkv", out=frames, progress=False))
    truth = {r["capture_index"]: r["mask"]["bytes"]
             for r in pq.read_table(summary.truth, columns=["capture_index", "mask"]).to_pylist()}
    return frames, truth


def iou_per_class(frames, truth, paint):
    shards, meta = contract_shards(frames, FRAMES_V1)
    facts = RecordingFacts(meta["recording"], meta["calibration"], meta["depth_mode"],
                           meta["color_mode"], load_paint(paint))
    inter = np.zeros(3)
    union = np.zeros(3)
    for row in iter_rows(shards):
        result = label_capture(row, facts, keep_images=True)
        mask, valid = result.images["mask"] > 0, result.images["valid"]
        true = cv2.imdecode(np.frombuffer(truth[row["capture_index"]], np.uint8),
                            cv2.IMREAD_COLOR)[:, :, ::-1] > 0
        true &= valid[:, :, None]
        inter += (mask & true).sum((0, 1))
        union += (mask | true).sum((0, 1))
    return inter / union


def test_sim_thresholds_match_the_ground_truth(simulated):
    frames, truth = simulated
    sim = iou_per_class(frames, truth, "sim")
    print("IoU with --paint sim:", sim.round(3))
    assert (sim >= 0.88).all(), sim
    authors = iou_per_class(frames, truth, "authors")
    print("IoU with --paint authors:", authors.round(3))
    assert (authors >= 0.6).all() and (authors < sim).all()
