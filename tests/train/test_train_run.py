"""``paintlabel train`` end to end on a tiny dataset: the run folder, resume, ONNX, torchrun
with two CPU processes, bad input. (Predicting with the run: tests/predict/
test_predict_on_a_run.py.)"""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
import torch

from paintlabel.train.loop import train
from paintlabel.train.run_folder import load_run
from tests.helpers import assert_clean_error, run_cli
from tests.tiny_training import tiny_config


def test_the_run_folder_is_complete(tiny_run):
    out, summary = tiny_run
    for name in ("config.json", "model.pt", "metrics.json", "model.onnx", "train.rrd",
                 "checkpoint.pt", "thresholds.json", "onnx.json"):
        assert (out / name).is_file(), name
    metrics = json.loads((out / "metrics.json").read_text())
    for split in ("validation", "test"):
        for cls in ("corner", "outer_edge", "inner_edge"):
            assert set(metrics[split][cls]) >= {"iou@0.5", "iou@0.6", "precision", "recall",
                                                 "f1", "average_precision"}
        assert "f1@20px" in metrics[split]["corner"]
    assert len(metrics["history"]) == 2 and summary.epochs_run == 2
    config = json.loads((out / "config.json").read_text())["config"]
    assert config["preprocess"] == {"crop": None, "stride": 4, "normalize": "height"}
    assert config["pos_weight"] == 20
    assert 0 <= metrics["training"]["loader_share"] <= 1


def test_resume_continues_without_losing_or_repeating_an_epoch(tiny_dataset, tmp_path, tiny_run):
    out, _ = tiny_run
    partial = tmp_path / "partial"
    train(tiny_config(tiny_dataset, partial, epochs=1))
    resumed = train(tiny_config(tiny_dataset, partial, epochs=2, resume=True))
    history = json.loads((partial / "metrics.json").read_text())["history"]
    assert [h["epoch"] for h in history] == [1, 2] and resumed.epochs_run == 2
    whole = torch.load(out / "checkpoint.pt", weights_only=False)["model"]
    again = torch.load(partial / "checkpoint.pt", weights_only=False)["model"]
    for key in whole:
        assert torch.equal(whole[key], again[key]), key


def test_finish_ends_a_stopped_run_where_its_checkpoint_stands(tiny_dataset, tmp_path):
    stopped = tmp_path / "stopped"
    train(tiny_config(tiny_dataset, stopped, epochs=1))
    finished = json.loads((stopped / "metrics.json").read_text())
    # what the end of a run writes, gone: as a run stopped (Ctrl-C) after its checkpoint
    for name in ("metrics.json", "thresholds.json", "model.onnx", "onnx.json"):
        (stopped / name).unlink()
    # --finish trains nothing more, whatever --epochs the run had planned
    summary = train(tiny_config(tiny_dataset, stopped, epochs=3, resume=True, finish=True))
    assert summary.epochs_trained == 0 and summary.epochs_run == 1
    assert "ended after 1 epoch (--finish)" in summary.line()
    again = json.loads((stopped / "metrics.json").read_text())
    assert [h["epoch"] for h in again["history"]] == [1]
    assert again["training"]["ended_by"] == "--resume --finish"
    assert again["test"] == finished["test"] and again["thresholds"] == finished["thresholds"]
    assert (stopped / "model.onnx").is_file() and (stopped / "thresholds.json").is_file()
    assert_clean_error(run_cli("train", tiny_dataset, "--out", stopped, "--finish"),
                       "--finish", "--resume")


def test_init_from_starts_from_another_runs_best_weights(tiny_dataset, tmp_path, tiny_run):
    source, _ = tiny_run
    best = torch.load(source / "model.pt", weights_only=False)["state_dict"]
    warm = tmp_path / "warm"
    # no epoch run: --max-batches 1 and lr so small that the weights barely move
    summary = train(tiny_config(tiny_dataset, warm, epochs=1, max_batches=1,
                                learning_rate=1e-12, init_from=source))
    assert summary.epochs_run == 1
    started = torch.load(warm / "checkpoint.pt", weights_only=False)["model"]
    cold = tmp_path / "cold"
    train(tiny_config(tiny_dataset, cold, epochs=1, max_batches=1, learning_rate=1e-12))
    random = torch.load(cold / "checkpoint.pt", weights_only=False)["model"]
    key = next(k for k in best if k.endswith("weight"))
    assert torch.allclose(started[key], best[key], atol=1e-6)
    assert not torch.allclose(random[key], best[key], atol=1e-3)
    saved = json.loads((warm / "config.json").read_text())["config"]
    assert saved["init_from"] == str(source)
    # another network, or a folder that is not a run: one line, exit 2, nothing started
    wide = tmp_path / "wide"
    result = run_cli("train", tiny_dataset, "--out", wide, "--preset", "authors", "--width",
                     "8", "--depth", "2", "--crop", "none", "--stride", "4",
                     "--init-from", source)
    assert_clean_error(result, "--init-from", "network.base_channels 4 -> 8")
    assert not wide.exists()
    assert_clean_error(run_cli("train", tiny_dataset, "--out", wide, "--crop", "none",
                               "--init-from", tmp_path), "--init-from", "no model.pt")
    assert not wide.exists()


def test_onnx_runtime_matches_pytorch(tiny_run):
    ort = pytest.importorskip("onnxruntime")
    out, _ = tiny_run
    model, _ = load_run(out)
    x = np.random.default_rng(0).random((2, 1, *model.input_shape)).astype(np.float32)
    session = ort.InferenceSession(str(out / "model.onnx"))
    onnx_out = session.run(None, {"depth": x})[0]
    with torch.no_grad():
        torch_out = model(torch.from_numpy(x)).numpy()
    assert np.abs(onnx_out - torch_out).max() < 1e-4


def test_bad_input_is_one_clear_line(tiny_run, tiny_dataset, tmp_path):
    out, _ = tiny_run
    assert_clean_error(run_cli("train", tmp_path, "--out", tmp_path / "r"), "labels/1")
    # (the default crop is NFOV_UNBINNED's: refused first on this 2x2-binned dataset)
    assert_clean_error(run_cli("train", tiny_dataset, "--out", out), "does not fit")
    assert_clean_error(run_cli("train", tiny_dataset, "--out", out, "--crop", "none"),
                       "--resume or --overwrite")


def test_an_empty_split_is_refused(tiny_dataset, tmp_path):
    from paintlabel.label import LabelConfig, SplitRule, label

    one_block = tmp_path / "one-block"
    label(LabelConfig(frames=[tiny_dataset.parent / "frames"], out=one_block, progress=False,
                      split=SplitRule(block_seconds=60.0, guard_seconds=0.0)))
    result = run_cli("train", one_block, "--out", tmp_path / "r", "--epochs", "1")
    assert_clean_error(result, "split is empty")


def test_torchrun_trains_with_two_cpu_processes(tiny_dataset, tmp_path):
    out = tmp_path / "ddp"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    result = subprocess.run(
        [sys.executable, "-m", "torch.distributed.run", "--nproc-per-node", "2",
         "--master-port", "29533", "-m", "paintlabel", "train", str(tiny_dataset), "--out",
         str(out), "--epochs", "1", "--width", "4", "--depth", "2", "--crop", "none",
         "--stride", "4", "--batch-size", "4", "--loader-workers", "0"],
        capture_output=True, text=True, env=env, timeout=120)
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.count("trained 1 epoch to") == 1  # rank 0 reports
    assert (out / "model.pt").is_file() and (out / "metrics.json").is_file()
