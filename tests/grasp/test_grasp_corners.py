"""``paintlabel grasp --task corners``: the methods that read the corner masks grasp a
labelled corner, and options that cannot work are one line that writes no figure."""

from __future__ import annotations

import json

import numpy as np
import pytest

from paintlabel.grasp import run_method
from paintlabel.grasp.dataset import read_capture, split_size
from paintlabel.grasp.inputs import binary
from paintlabel.grasp.registry import METHODS
from tests.helpers import assert_clean_error, run_cli, run_cli_here

# the corner methods that take the (here ground-truth) region masks; the Harris baselines
# look at depth or color alone and are often a fold away from any painted corner, which is
# the paper's point about them (tests/grasp/test_grasp_cli.py checks they find one)
MASK_CORNER_METHODS = [name for name, method in METHODS.items()
                       if "corners" in method.tasks and "outer" in method.needs]


def _distance_to_corner(capture, u: int, v: int) -> float:
    rows, cols = np.nonzero(binary(capture.observation.corner))
    assert rows.size, "the capture has no labelled corner"
    return float(np.hypot(cols - u, rows - v).min())


def test_ours_on_the_command_line_grasps_a_labelled_corner(simulated_dataset, tmp_path):
    out = tmp_path / "corner.png"
    result = run_cli("grasp", simulated_dataset, "--split", "train", "--index", "1",
                     "--task", "corners", "--out", out)
    assert result.returncode == 0, result.stderr
    body = json.loads(result.stdout)
    assert body["method"] == "ours" and body["found"] and out.is_file()
    capture = read_capture(simulated_dataset, "train", 1)
    assert _distance_to_corner(capture, body["u"], body["v"]) == 0.0  # on a corner pixel


@pytest.mark.parametrize("method", MASK_CORNER_METHODS)
def test_every_mask_corner_method_grasps_a_labelled_corner_in_every_capture(
        simulated_dataset, method):
    assert {"ours", "no-direction-prediction", "no-directional-uncertainty"} <= set(
        MASK_CORNER_METHODS)
    for split in ("train", "validation", "test"):
        for index in range(split_size(simulated_dataset, split)):
            capture = read_capture(simulated_dataset, split, index)
            grasp = run_method(method, capture.observation, task="corners")
            assert grasp.found, (split, index, grasp)
            assert _distance_to_corner(capture, grasp.u, grasp.v) == 0.0, (split, index)


def test_bad_grasp_options_are_one_line_and_write_no_figure(simulated_dataset, tmp_path,
                                                            capsys):
    out = tmp_path / "fig.png"
    # one through a real subprocess, the rest through the same main() in this process
    assert_clean_error(run_cli("grasp", "--out", out), "no dataset given")
    cases = [
        (["--task", "diagonal"], "Invalid value for '--task': 'diagonal' is not one of"),
        (["--split", "bogus"], "Invalid value for '--split': 'bogus' is not one of"),
        (["--index", "-1"], "--index must be at least 0 (got -1)"),
        (["--index", "one"], "Invalid value for '--index'"),
        # an edge-only baseline asked for corners: a hint, not "no grasp" in silence
        (["--task", "corners", "--method", "canny-depth"],
         "--method canny-depth does edges only: add --task edges"),
    ]
    for options, message in cases:
        result = run_cli_here(capsys, "grasp", simulated_dataset, *options, "--out", out)
        assert_clean_error(result, message)
        assert not out.exists(), options
    folder = tmp_path / "a-folder"
    folder.mkdir()
    assert_clean_error(run_cli_here(capsys, "grasp", simulated_dataset, "--out", folder),
                       "output path is a folder")
    assert list(folder.iterdir()) == [] and not out.exists()
