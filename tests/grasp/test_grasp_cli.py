"""``paintlabel grasp``: the figure, the JSON line, the Rerun file, clear errors."""

import json

from paintlabel.grasp.rerun_grasp import grasp_layout
from paintlabel.io.png import decode_png
from tests.helpers import assert_clean_error, run_cli
from tests.rerun_helpers import Recording, assert_views_have_data


def test_figure_and_json_for_a_labelled_capture(simulated_dataset, tmp_path):
    out = tmp_path / "fig.png"
    rrd = tmp_path / "grasp.rrd"
    result = run_cli("grasp", simulated_dataset, "--split", "train", "--index", "1", "--out",
                     out, "--rrd", rrd)
    assert result.returncode == 0, result.stderr
    body = json.loads(result.stdout)
    assert body["method"] == "ours" and body["split"] == "train" and body["index"] == 1
    figure = decode_png(out.read_bytes())
    assert figure.shape == (576, 2 * 640 + 8, 3)
    if body["found"]:
        assert 0 <= body["u"] < 640 and 0 <= body["v"] < 576
        assert tuple(figure[body["v"], body["u"]]) == (255, 0, 255)  # the magenta grasp
    recording = Recording(rrd)
    assert recording.image_size("image/regions", "SegmentationImage") == (640, 576)
    assert recording.image_size("image/score", "Image") == (640, 576)
    if body["found"]:
        (origin,) = recording.values("image/grasps/ours", "Arrows2D:origins")
        assert origin == [[float(body["u"]), float(body["v"])]]
    (text,) = recording.values("grasp", "TextDocument:text")
    assert text[0].startswith("**ours**")
    assert_views_have_data(grasp_layout(None), recording)


def test_bad_arguments_are_one_line(simulated_dataset, tmp_path):
    out = tmp_path / "fig.png"
    assert_clean_error(run_cli("grasp", simulated_dataset, "--index", "999", "--out", out),
                       "out of range")
    assert_clean_error(run_cli("grasp", simulated_dataset, "--method", "magic", "--out", out),
                       "unknown --method 'magic'")
    assert_clean_error(run_cli("grasp", tmp_path, "--out", out), "labels/1")
    # the Harris baselines do corners only: refused with a hint, not "no grasp" in silence
    result = run_cli("grasp", simulated_dataset, "--method", "harris-depth", "--out", out)
    assert_clean_error(result, "--method harris-depth does corners only", "--task corners")
    assert result.returncode == 2 and not out.exists()


def test_harris_finds_corners_with_the_corner_task(simulated_dataset, tmp_path):
    out = tmp_path / "fig.png"
    result = run_cli("grasp", simulated_dataset, "--split", "train", "--method", "harris-depth",
                     "--task", "corners", "--out", out)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["found"] and out.is_file()
