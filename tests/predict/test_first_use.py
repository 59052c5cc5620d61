"""What a new user trips over in ``paintlabel predict`` (issue 23): the progress bar (its
total, its unit, a rate that counts the first capture), an input of a kind predict does not
read, the summary's words, and world poses in the grasp records of inputs that carry the
depth camera's pose (simulated ones)."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest

import paintlabel.predict.stage as stage
from paintlabel.extract import ExtractConfig, extract
from paintlabel.predict.config import PredictConfig
from paintlabel.predict.stage import PredictSummary, predict
from tests.helpers import assert_clean_error, assert_nothing_written, run_cli

pytest.importorskip("onnxruntime")
ACCEPTED = "give a frames folder, a labels dataset, a .mkv recording or a 16-bit depth PNG"


@pytest.fixture
def bars(monkeypatch):
    """Every progress bar predict makes: (total, unit, the bar)."""
    made, real = [], stage.tqdm

    def recording(*args, **kwargs):
        bar = real(*args, **kwargs)
        made.append((kwargs.get("total"), kwargs.get("unit"), bar))
        return bar

    monkeypatch.setattr(stage, "tqdm", recording)
    return made


def test_the_bar_counts_captures_and_its_rate_includes_the_first(model_folder, depth_png,
                                                                 tmp_path, bars, capsys,
                                                                 monkeypatch):
    real, began = stage.segment_with_probabilities, []

    def slow(*args, **kwargs):  # the first capture is segmented before the bar is shown
        began.append(time.time())
        time.sleep(0.3)
        return real(*args, **kwargs)

    monkeypatch.setattr(stage, "segment_with_probabilities", slow)
    predict(PredictConfig(model=model_folder, source=depth_png, out=tmp_path / "one"))
    (total, unit, bar), = bars
    assert total == 1 and unit.strip() == "captures"
    assert bar.start_t <= began[0]  # the rate is over the time the capture took
    shown = capsys.readouterr().err
    assert "1/1" in shown and "0capture" not in shown and "1capture" not in shown


def test_a_frames_folder_and_a_dataset_give_the_bar_their_capture_count(
        model_folder, tiny_dataset, tmp_path, bars):
    frames = tmp_path / "frames" / "tiny"  # 3 of the recording's 36 captures
    extract(ExtractConfig(recording=tiny_dataset.parent / "recordings" / "tiny.mkv",
                          out=frames, every=12, progress=False))
    predict(PredictConfig(model=model_folder, source=frames, out=tmp_path / "p",
                          progress=False))
    assert [total for total, _, _ in bars] == [3]
    assert stage.capture_count(frames) == 3
    assert stage.capture_count(tiny_dataset) == 36  # every split's rows, from the Parquet footers
    assert stage.capture_count(tiny_dataset.parent / "frames" / "tiny") == 36


def test_a_recording_has_no_total_but_counts_in_captures(model_folder, make_recording,
                                                         tmp_path, bars):
    recording = make_recording("two", captures=2)
    summary = predict(PredictConfig(model=model_folder, source=recording, out=tmp_path / "p",
                                    progress=False))
    assert summary.captures == 2
    (total, unit, _), = bars
    assert total is None and unit == " captures"  # shown as "2 captures [...]"


@pytest.mark.parametrize("name", ["color.jpg", "notes.txt", "folder"])
def test_an_input_predict_does_not_read_is_one_line_naming_what_it_reads(model_folder,
                                                                         tmp_path, name):
    given = tmp_path / name
    if name == "folder":
        given.mkdir()
        (given / "readme.txt").write_text("not captures")
    else:
        given.write_bytes(b"\xff\xd8\xff\xe0 not depth")
    out = tmp_path / "out"
    assert_clean_error(run_cli("predict", given, "--model", model_folder, "--out", out),
                       str(given), ACCEPTED)
    assert_nothing_written(out)


def test_the_summary_counts_captures_in_words():
    one = PredictSummary(out="p", captures=1, grasps=1, model="m", backend="onnxruntime",
                         thresholds={"corner": 0.5})
    assert one.line().startswith("predicted 1 capture (1 with a grasp) to p ")
    two = PredictSummary(out="p", captures=2, grasps=0, model="m", backend="onnxruntime")
    assert two.line().startswith("predicted 2 captures (0 with a grasp) to p ")


def _records(out):
    lines = [json.loads(line) for line in (out / "predictions.jsonl").read_text().splitlines()]
    for record in lines:  # each capture's grasp.json is its line of predictions.jsonl
        assert json.loads((out / f"{record['name']}.grasp.json").read_text()) == record
    return lines


@pytest.mark.parametrize("kind", ["frames", "labels", "recording"])
def test_a_simulated_input_gets_the_world_poses_grasp_gives(simulated, tmp_path, kind):
    """The poses ``paintlabel grasp`` gives (paintlabel.grasp.poses, docs/contracts.md) for
    the pixel and direction predict chose, with the camera the dataset records: 0.7 m above
    the table looking down, so the point lies between the table and the camera and the
    pregrasp pose is 10 cm straight above it."""
    from paintlabel.grasp.dataset import camera_of, split_shards
    from paintlabel.grasp.inputs import Observation
    from paintlabel.grasp.poses import grasp_poses
    from paintlabel.grasp.record import Grasp

    _, metadata = split_shards(simulated["labels"], "train")
    camera = camera_of(metadata, "sim")
    depths = dict(stage.depth_images(simulated["frames"]))
    out = tmp_path / kind
    summary = predict(PredictConfig(source=simulated[kind], out=out, progress=False))
    records = _records(out)
    assert len(records) == summary.captures == 3
    found = [record for record in records if record["found"]]
    assert found and len(found) == summary.grasps
    for record in found:
        poses = record["poses"]
        point = np.array(poses["point"])
        # inside what the network sees: the crop's footprint on the table (510 x 486 depth
        # pixels, about 0.87 x 0.83 m at 0.7 m), not only the 0.6 m workspace the cloth is
        # dropped in (issue 25's model chose a point 6 mm beyond it on this tiny recording)
        assert -0.01 <= point[2] < 0.6 and (np.abs(point[:2]) < 0.43).all(), point
        pregrasp = np.array(poses["pregrasp"])
        np.testing.assert_allclose(pregrasp[:3, 3], point + [0, 0, 0.10], atol=1e-6)
        depth_m = Observation(depth_mm=depths[record["name"]]).depth_m
        expected = grasp_poses(Grasp("ours", record["u"], record["v"], record["alpha"]),
                               depth_m, camera)
        np.testing.assert_allclose(point, expected.point, atol=1e-5)
        for name in ("pregrasp", "tilted", "pre_slide", "post_slide"):
            np.testing.assert_allclose(poses[name], getattr(expected, name), atol=1e-5)


def test_an_input_without_a_camera_pose_gets_no_poses(model_folder, depth_png, tmp_path):
    out = tmp_path / "png"
    predict(PredictConfig(model=model_folder, source=depth_png, out=out, progress=False))
    assert all("poses" not in record for record in _records(out))
