"""``paintlabel grasp``: the figure, the JSON line, the Rerun file, clear errors."""

import json

from paintlabel.grasp.rerun_grasp import grasp_layout
from paintlabel.io.png import decode_png
from paintlabel.overlay import CLASS_IDS, MAGENTA, PALETTE
from tests.helpers import assert_clean_error, assert_nothing_written, run_cli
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
    assert figure.shape[1:] == (2 * 640 + 8, 3) and figure.shape[0] > 576  # + the legend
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


def test_the_figure_must_be_a_png_and_is_not_overwritten_unasked(simulated_dataset, tmp_path):
    """Issue 23: ``--out g8.jpg`` wrote PNG bytes under a .jpg name, and an existing figure
    was replaced without ``--overwrite``."""
    jpg = tmp_path / "g8.jpg"
    assert_clean_error(run_cli("grasp", simulated_dataset, "--out", jpg),
                       "g8.jpg", "PNG", "FILE.png")
    assert_nothing_written(jpg)
    out = tmp_path / "fig.png"
    out.write_bytes(b"mine")
    assert_clean_error(run_cli("grasp", simulated_dataset, "--split", "train", "--out", out),
                       "fig.png", "exists", "--overwrite")
    assert out.read_bytes() == b"mine"
    result = run_cli("grasp", simulated_dataset, "--split", "train", "--out", out,
                     "--overwrite")
    assert result.returncode == 0, result.stderr
    assert decode_png(out.read_bytes()).ndim == 3


def test_it_says_where_the_figure_went_on_stderr(simulated_dataset, tmp_path):
    out = tmp_path / "fig.png"
    rrd = tmp_path / "grasp.rrd"
    result = run_cli("grasp", simulated_dataset, "--split", "train", "--out", out, "--rrd", rrd)
    assert result.returncode == 0, result.stderr
    json.loads(result.stdout)  # stdout stays the one JSON line
    assert len(result.stdout.splitlines()) == 1
    assert f"figure: {out}" in result.stderr and f"Rerun recording: {rrd}" in result.stderr


def test_the_figure_has_a_legend_of_the_regions_and_the_grasp(simulated_dataset, tmp_path):
    out = tmp_path / "fig.png"
    result = run_cli("grasp", simulated_dataset, "--split", "train", "--out", out)
    assert result.returncode == 0, result.stderr
    figure = decode_png(out.read_bytes())
    assert figure.shape[0] > 576 and figure.shape[1] == 2 * 640 + 8
    legend = figure[576:]
    colors = {tuple(int(c) for c in pixel) for pixel in legend.reshape(-1, 3)}
    for name in ("corner", "outer_edge", "inner_edge", "outer_and_inner"):
        assert PALETTE[CLASS_IDS[name]] in colors, name  # a swatch of each region's color
    assert MAGENTA in colors  # the grasp arrow
    assert (legend < 100).all(axis=2).any()  # and dark text on the white strip
