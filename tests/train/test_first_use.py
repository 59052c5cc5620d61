"""What a new user trips over in ``paintlabel train`` and ``export`` (issue 23): no PyTorch,
a short one-cycle run, a run that fails before its first checkpoint, ``--device cuda``
without CUDA, ``--resume`` of nothing, ``--resume --overwrite``, a frames folder given as
the dataset, the summary's words and the progress bar's total."""

from __future__ import annotations

import json
import shutil
from dataclasses import replace

import pytest
import torch

import paintlabel.train.loop as loop
from paintlabel.errors import PaintlabelError
from paintlabel.train import recipe
from paintlabel.train.config import TrainConfig
from paintlabel.train.loop import TrainSummary, train
from tests.helpers import (
    assert_clean_error,
    assert_nothing_written,
    blocked_import_env,
    run_cli,
    run_cli_here,
)
from tests.tiny_training import tiny_config

# the tiny run's network and preprocessing (tests/tiny_training.py tiny_config) as options
TINY = ("--width", "4", "--depth", "2", "--crop", "none", "--stride", "4", "--batch-size", "4",
        "--loader-workers", "0")


def test_without_torch_train_and_export_are_one_line_naming_the_extra(tiny_run, tiny_dataset,
                                                                       tmp_path):
    env = blocked_import_env(tmp_path / "blocked", "torch")
    out = tmp_path / "run"
    result = run_cli("train", tiny_dataset, "--out", out, env=env)
    assert_clean_error(result, "train needs torch: pip install 'paintlabel[train]'")
    assert_nothing_written(out)
    result = run_cli("export", tiny_run[0], env=env)
    assert_clean_error(result, "export needs torch: pip install 'paintlabel[train]'")


@pytest.mark.parametrize("steps", range(1, 13))
def test_a_onecycle_schedule_of_any_length_steps_to_its_end(steps):
    """OneCycleLR divides by zero where its warm-up ends at step 0 (4 steps at 25 %): the
    ``--epochs 2 --max-batches 2`` and ``--epochs 4 --max-batches 1`` of a first try."""
    config = TrainConfig(lr_schedule="onecycle", learning_rate=1.0, epochs=steps,
                         max_batches=1)
    assert recipe.total_steps(config, batches_per_epoch=6) == steps
    optimizer = torch.optim.SGD([torch.nn.Parameter(torch.zeros(1))], lr=1.0)
    schedule = recipe.build_schedule(config, optimizer, batches_per_epoch=6)
    rates = []  # the learning rate of each batch
    for _ in range(steps):
        rates.append(optimizer.param_groups[0]["lr"])
        optimizer.step()
        schedule.step()
    if steps > 1:
        assert max(rates) > 0.7  # toward the peak --lr ...
        assert rates[-1] < 0.01  # ... and annealed by the last batch


def test_a_short_onecycle_run_trains_and_its_bar_counts_the_batches_run(
        tiny_dataset, tmp_path, capsys, monkeypatch):
    """``train DATASET --epochs 2 --max-batches 2`` (the tiny dataset has 6 training batches
    of 4): it trains, and each epoch's bar ends at 2/2, not at 2/6."""
    totals, real = [], loop.tqdm

    def recording(*args, **kwargs):
        bar = real(*args, **kwargs)
        totals.append(bar.total)
        return bar

    monkeypatch.setattr(loop, "tqdm", recording)
    out = tmp_path / "short"
    result = run_cli_here(capsys, "train", tiny_dataset, *TINY, "--epochs", "2",
                          "--max-batches", "2", "--lr-schedule", "onecycle", "--out", out)
    assert result.returncode == 0, result.stderr
    assert totals == [2, 2]
    assert "2/2" in result.stderr and "/6" not in result.stderr
    assert result.stdout.startswith(f"trained 2 epochs to {out} ")
    checkpoint = torch.load(out / "checkpoint.pt", weights_only=False)
    assert checkpoint["total_steps"] == 4 == checkpoint["schedule"]["last_epoch"]


class Killed(Exception):
    pass


def _die_in_the_first_epoch(monkeypatch):
    def evaluate(*args, **kwargs):
        raise Killed

    monkeypatch.setattr(loop, "evaluate", evaluate)


def test_a_fresh_run_that_fails_before_its_first_checkpoint_leaves_nothing(
        tiny_dataset, tmp_path, monkeypatch):
    """A run folder this run made is removed (the next plain run is not refused with "run
    folder exists"); an empty folder the user made is left empty."""
    _die_in_the_first_epoch(monkeypatch)
    out = tmp_path / "runs" / "cpu"
    with pytest.raises(Killed):
        train(tiny_config(tiny_dataset, out, max_batches=1))
    assert_nothing_written(out)
    made = tmp_path / "mine"
    made.mkdir()
    with pytest.raises(Killed):
        train(tiny_config(tiny_dataset, made, max_batches=1))
    assert list(made.iterdir()) == []
    # overwritten: the old run's files are gone already, and none of the new one's is left
    old = tmp_path / "old"
    old.mkdir()
    (old / "config.json").write_text("{}")
    with pytest.raises(Killed):
        train(tiny_config(tiny_dataset, old, max_batches=1, overwrite=True))
    assert list(old.iterdir()) == []


def test_device_cuda_without_cuda_is_one_line_and_writes_nothing(tiny_dataset, tmp_path,
                                                                 capsys, monkeypatch):
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    out = tmp_path / "gpu"
    result = run_cli_here(capsys, "train", tiny_dataset, *TINY, "--device", "cuda", "--out",
                          out)
    assert_clean_error(result, "--device cuda: no CUDA device is available")
    assert_nothing_written(out)


def test_resume_of_nothing_is_refused(tiny_dataset, tmp_path, capsys):
    missing = tmp_path / "missing"
    result = run_cli_here(capsys, "train", tiny_dataset, *TINY, "--resume", "--out", missing)
    assert_clean_error(result, f"nothing to resume in {missing}: run without --resume to "
                               "start")
    assert_nothing_written(missing)
    empty = tmp_path / "empty"
    empty.mkdir()
    result = run_cli_here(capsys, "train", tiny_dataset, *TINY, "--resume", "--out", empty)
    assert_clean_error(result, f"nothing to resume in {empty}")
    assert list(empty.iterdir()) == []
    # what a run that failed before its first checkpoint used to leave
    started = tmp_path / "started"
    started.mkdir()
    (started / "config.json").write_text(json.dumps(
        {"format": 1, "config": tiny_config(tiny_dataset, started).to_dict()}))
    result = run_cli_here(capsys, "train", tiny_dataset, *TINY, "--resume", "--out", started)
    assert_clean_error(result, f"nothing to resume in {started} (no checkpoint.pt)",
                       "--overwrite")
    assert [p.name for p in started.iterdir()] == ["config.json"]


def test_resume_and_overwrite_exclude_each_other(tiny_run, tiny_dataset, capsys):
    with pytest.raises(PaintlabelError, match="--resume and --overwrite exclude each other"):
        TrainConfig(resume=True, overwrite=True).validate()
    out, _ = tiny_run
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    result = run_cli_here(capsys, "train", tiny_dataset, *TINY, "--epochs", "5", "--resume",
                          "--overwrite", "--out", out)
    assert_clean_error(result, "--resume and --overwrite exclude each other")
    assert before == {p.name: p.stat().st_mtime_ns for p in out.iterdir()}


def test_a_frames_folder_is_not_a_dataset_and_the_message_says_what_to_run(
        tiny_dataset, tmp_path, capsys):
    frames = tiny_dataset.parent / "frames" / "tiny"
    out = tmp_path / "run"
    for given in (frames, frames.parent):  # a frames folder, or a folder of them
        result = run_cli_here(capsys, "train", given, *TINY, "--out", out)
        line = assert_clean_error(result, f"{given}: not a labels dataset (a ",
                                  f"frames folder{'s' if given == frames.parent else ''}: run "
                                  f"paintlabel label {given} first")
        assert "/data" not in line, line
        assert_nothing_written(out)
    # anything else: what is accepted
    result = run_cli_here(capsys, "train", tmp_path, *TINY, "--out", out)
    assert_clean_error(result, f"{tmp_path}: not a labels dataset", "labels/1",
                       "paintlabel label")


def test_the_summary_counts_epochs_in_words():
    summary = TrainSummary(out="r", epochs_run=1, best_epoch=1, best_score=0.5,
                           captures_per_second=3.0, epochs_trained=1)
    assert summary.line().startswith("trained 1 epoch to r (best epoch 1")
    assert "3.0 captures/s" in summary.line()
    two = replace(summary, epochs_run=2, epochs_trained=2)
    assert two.line().startswith("trained 2 epochs to r ")
    more = replace(summary, epochs_run=3, epochs_trained=1)
    assert more.line().startswith("trained 1 more epoch to r (3 in all; best epoch 1")
    done = replace(summary, epochs_run=2, epochs_trained=0, captures_per_second=0.0)
    assert done.line().startswith("r was already complete (2 epochs): nothing left to "
                                  "train; best epoch 1")
    assert "captures/s" not in done.line()


def test_resuming_a_complete_run_says_it_was_complete(tiny_run, tiny_dataset, tmp_path):
    copy = tmp_path / "run"
    shutil.copytree(tiny_run[0], copy)  # the package's run is shared: resume a copy
    summary = train(tiny_config(tiny_dataset, copy, resume=True))
    assert summary.epochs_trained == 0 and summary.epochs_run == 2
    assert summary.line().startswith(f"{copy} was already complete (2 epochs)")
