"""train.rrd read back: the curves per epoch in the classes' colors, and validation
predictions registered to the depth they were made from."""

import json

from paintlabel.overlay import class_color
from paintlabel.train.rerun_train import train_layout
from tests.rerun_helpers import Recording, assert_views_have_data, packed_rgb


def test_curves_and_validation_captures(tiny_run):
    out, _ = tiny_run
    recording = Recording(out / "train.rrd")
    history = json.loads((out / "metrics.json").read_text())["history"]
    # one point per epoch, the value metrics.json holds for it
    iou = recording.values("curves/iou/outer_edge", "Scalars:scalars")
    assert [value[0] for value in iou] == [
        record["validation"]["outer_edge"]["iou@0.5"] for record in history]
    assert recording.values("curves/loss", "epoch") == [record["epoch"] for record in history]
    for cls in ("corner", "outer_edge", "inner_edge"):
        (colors,) = recording.values(f"curves/iou/{cls}", "SeriesLines:colors")
        assert packed_rgb(colors[0]) == class_color(cls)
    # predicted and true masks lie on the network's input: the same size
    (index,) = {entity.split("/")[2] for entity in recording.entities
                if entity.startswith("/validation/")}
    depth = recording.image_size(f"validation/{index}/input", "Image")
    assert recording.image_size(f"validation/{index}/predicted", "SegmentationImage") == depth
    assert recording.image_size(f"validation/{index}/true", "SegmentationImage") == depth
    assert recording.annotation_colors()[0][3] == 0
    assert_views_have_data(train_layout([int(index)]), recording)


def test_view_of_a_run_is_its_train_recording(tiny_run, tmp_path):
    from tests.helpers import run_cli

    out, _ = tiny_run
    saved = tmp_path / "run.rrd"
    result = run_cli("view", out, "--save", saved)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("run: written")
    assert saved.read_bytes() == (out / "train.rrd").read_bytes()
