"""predict --rrd read back, and ``paintlabel view`` of a predict folder: the regions and the
grasp where predict.json and the grasp files say they are."""

import json

import numpy as np

from paintlabel.predict.rerun_predict import predict_layout
from tests.helpers import run_cli
from tests.rerun_helpers import Recording, assert_views_have_data


def test_predict_recording_and_the_view_of_its_folder(model_folder, frames, tmp_path):
    out, rrd = tmp_path / "p", tmp_path / "p.rrd"
    result = run_cli("predict", frames, "--model", model_folder, "--out", out, "--rrd", rrd)
    assert result.returncode == 0, result.stderr
    records = [json.loads(line)
               for line in (out / "predictions.jsonl").read_text().splitlines()]
    recording = Recording(rrd)
    assert len(recording.values("camera/depth", "DepthImage:format")) == len(records)
    for cls in ("corner", "outer_edge", "inner_edge"):
        assert recording.image_size(f"probability/{cls}", "Image") == \
            recording.image_size("camera/depth", "DepthImage")
    _assert_grasps(recording, records)
    assert_views_have_data(predict_layout(), recording)

    saved = tmp_path / "view.rrd"
    shown = run_cli("view", out, "--save", saved)
    assert shown.returncode == 0, shown.stderr
    assert shown.stdout.startswith("predict: written")
    view = Recording(saved)
    _assert_grasps(view, records)
    assert_views_have_data(predict_layout(base="camera/overlay"), view)


def _assert_grasps(recording, records) -> None:
    found = [record for record in records if record["found"]]
    origins = recording.values("camera/grasps/ours", "Arrows2D:origins")
    assert len(origins) == len(found)
    for origin, record in zip(origins, found, strict=True):
        assert np.allclose(origin[0], [record["u"], record["v"]])
