"""``paintlabel predict INPUT --model RUN`` with a training run folder as the model: every
kind of source (a labels dataset, a depth PNG, a frames folder, a recording), and one clear
line for depth the network cannot take and for a run of another paintlabel version."""

import json

import numpy as np
import pytest
import torch

from paintlabel.io.png import encode_png
from tests.helpers import assert_clean_error, run_cli

PER_CAPTURE = ("corner.png", "outer_edge.png", "inner_edge.png", "grasp.json", "overlay.png")


def test_predict_on_a_labels_dataset_and_a_png(tiny_run, tiny_dataset, tmp_path):
    png = tmp_path / "one.png"
    png.write_bytes(encode_png(np.full((288, 320), 700, np.uint16)))
    _predict_on(tiny_run[0], ((tiny_dataset, None), (png, 1)), tmp_path)


@pytest.mark.slow  # 72 predictions in two more processes: about 40 s (frames are also
# predicted on in tests/predict/test_rerun_predict.py)
def test_predict_on_frames_and_recordings(tiny_run, tiny_dataset, tmp_path):
    workspace = tiny_dataset.parent
    _predict_on(tiny_run[0], ((workspace / "frames" / "tiny", 36),
                              (workspace / "recordings" / "tiny.mkv", 36)), tmp_path)


def _predict_on(out, sources, tmp_path) -> None:
    for source, count in sources:
        target = tmp_path / f"pred-{source.name}"
        result = run_cli("predict", source, "--model", out, "--out", target)
        assert result.returncode == 0, result.stderr
        lines = (target / "predictions.jsonl").read_text().splitlines()
        assert count is None or len(lines) == count
        first = json.loads(lines[0])["name"]
        for suffix in PER_CAPTURE:
            assert (target / f"{first}.{suffix}").is_file()


def test_bad_depth_and_an_old_run_are_one_clear_line(tiny_run, tmp_path):
    out, _ = tiny_run
    wrong = tmp_path / "wrong.png"
    wrong.write_bytes(encode_png(np.zeros((10, 12), np.uint16)))
    # the old form 'predict RUN INPUT' (= 'predict INPUT --model RUN') still works
    assert_clean_error(run_cli("predict", out, wrong, "--out", tmp_path / "p"),
                       "network expects input")
    rgb = tmp_path / "rgb.png"
    rgb.write_bytes(encode_png(np.zeros((288, 320, 3), np.uint8)))
    assert_clean_error(run_cli("predict", rgb, "--model", out, "--out", tmp_path / "q"),
                       "not a 16-bit single-channel depth PNG")
    old = tmp_path / "old-run"
    old.mkdir()
    saved = torch.load(out / "model.pt", weights_only=False)
    torch.save({**saved, "format": 0}, old / "model.pt")
    assert_clean_error(run_cli("predict", wrong, "--model", old, "--out", tmp_path / "s"),
                       "another paintlabel version")
