"""The training recipe (paintlabel.train.recipe): per-batch schedules that resume exactly,
the BCE + Dice loss, bfloat16 autocast, the height input, and old runs loading as they were
trained."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from paintlabel.errors import PaintlabelError
from paintlabel.train import recipe
from paintlabel.train.config import Preprocess, TrainConfig, from_dict, preset_config
from paintlabel.train.loop import train
from paintlabel.train.preprocess import HEIGHT_SCALE_MM, prepare_depth
from tests.tiny_training import tiny_config

CPU_RECIPE = dict(lr_schedule="onecycle", learning_rate=3e-3, dice_weight=1.0,
                  precision="bf16")


def _recipe_config(dataset, out, **changes):
    from dataclasses import replace

    config = tiny_config(dataset, out, **{**CPU_RECIPE, **changes})
    return replace(config, preprocess=Preprocess(crop=None, stride=4, normalize="height"))


def test_a_per_batch_schedule_resumes_step_for_step(tiny_dataset, tmp_path, monkeypatch):
    whole = train(_recipe_config(tiny_dataset, tmp_path / "whole", epochs=3))
    # the same run killed during its second epoch, after the first epoch's checkpoint
    stopped = tmp_path / "stopped"
    import paintlabel.train.loop as loop

    real, calls = loop.evaluate, []

    class Killed(Exception):
        pass

    def evaluate_then_die(*args, **kwargs):
        calls.append(1)
        if len(calls) > 1:
            raise Killed
        return real(*args, **kwargs)

    monkeypatch.setattr(loop, "evaluate", evaluate_then_die)
    with pytest.raises(Killed):
        train(_recipe_config(tiny_dataset, stopped, epochs=3))
    monkeypatch.setattr(loop, "evaluate", real)
    resumed = train(_recipe_config(tiny_dataset, stopped, epochs=3, resume=True))
    assert resumed.epochs_run == 3 and whole.epochs_run == 3
    a = torch.load(whole.out / "checkpoint.pt", weights_only=False)
    b = torch.load(stopped / "checkpoint.pt", weights_only=False)
    for key in a["model"]:
        assert torch.equal(a["model"][key], b["model"][key]), key
    assert a["schedule"]["last_epoch"] == b["schedule"]["last_epoch"] == a["total_steps"]
    rates = [h["learning_rate"] for h in json.loads(
        (whole.out / "metrics.json").read_text())["history"]]
    assert rates[-1] < 3e-3 / 50  # annealed to the end of the run, not left at the top


def test_resuming_a_per_batch_schedule_with_other_epochs_is_refused(tiny_dataset, tmp_path):
    out = tmp_path / "run"
    train(_recipe_config(tiny_dataset, out, epochs=1))
    with pytest.raises(PaintlabelError, match="planned over"):
        train(_recipe_config(tiny_dataset, out, epochs=4, resume=True))


def test_cosine_warms_up_then_anneals_to_zero():
    config = TrainConfig(lr_schedule="cosine", learning_rate=1.0, epochs=10)
    optimizer = torch.optim.SGD([torch.nn.Parameter(torch.zeros(1))], lr=1.0)
    schedule = recipe.build_schedule(config, optimizer, batches_per_epoch=10)
    rates = []
    for _ in range(100):
        rates.append(optimizer.param_groups[0]["lr"])
        optimizer.step()
        schedule.step()
    peak = int(np.argmax(rates))
    assert 0 < peak <= 6 and rates[peak] == pytest.approx(1.0)
    assert all(a >= b for a, b in zip(rates[peak:-1], rates[peak + 1:], strict=True))
    assert rates[-1] < 1e-3


def test_the_loss_is_the_papers_bce_plus_dice():
    torch.manual_seed(0)
    targets = (torch.rand(2, 3, 16, 16) > 0.8).float()
    logits = torch.randn(2, 3, 16, 16)
    bce_only = TrainConfig(pos_weight=20.0, dice_weight=0.0)
    manual = -(20 * targets * torch.nn.functional.logsigmoid(logits)
               + (1 - targets) * torch.nn.functional.logsigmoid(-logits)).mean()
    assert recipe.segmentation_loss(logits, targets, bce_only).item() == pytest.approx(
        manual.item(), rel=1e-5)
    with_dice = TrainConfig(pos_weight=20.0, dice_weight=1.0)
    right, wrong = 20 * (2 * targets - 1), -20 * (2 * targets - 1)
    assert recipe.segmentation_loss(right, targets, with_dice).item() < 1e-3
    # all wrong: the BCE's share plus a Dice term of about 1
    extra = (recipe.segmentation_loss(wrong, targets, with_dice)
             - recipe.segmentation_loss(wrong, targets, bce_only)).item()
    assert extra == pytest.approx(1.0, abs=5e-3)  # the +1 smoothing keeps it below 1


def test_a_marked_silhouette_costs_more_with_the_dice_term():
    """An edge band inside a blob: predicting the whole blob is cheap under BCE with
    pos_weight 20 but not once Dice counts the false positives."""
    targets = torch.zeros(1, 3, 32, 32)
    targets[:, :, 8:24, 8:10] = 1
    blob = torch.full_like(targets, -8.0)
    blob[:, :, 8:24, 8:24] = 8.0
    exact = torch.where(targets > 0, 8.0, -8.0)
    gap = {}
    for weight in (0.0, 1.0):
        config = TrainConfig(dice_weight=weight)
        gap[weight] = (recipe.segmentation_loss(blob, targets, config)
                       - recipe.segmentation_loss(exact, targets, config)).item()
    assert gap[1.0] > gap[0.0] + 0.5


def test_bf16_autocast_runs_the_network_in_bfloat16():
    from paintlabel.train.config import NetworkConfig
    from paintlabel.train.unet import build_model

    model = build_model(NetworkConfig(4, 2, "same"))
    x = torch.rand(1, 1, 32, 32)
    with recipe.autocast(TrainConfig(precision="bf16")):
        assert model(x).dtype == torch.bfloat16
    with recipe.autocast(TrainConfig(precision="fp32")):
        assert model(x).dtype == torch.float32
    assert not recipe.uses_grad_scaler(TrainConfig(precision="bf16", device="cuda"))


def test_height_input_gives_a_step_the_same_value_whatever_else_is_in_view():
    table = np.full((64, 64), 1000, np.uint16)
    table[10:20, 10:20] = 998  # a flat cloth: a 2 mm step
    tall = table.copy()
    tall[40:50, 40:50] = 900  # and a 10 cm fold elsewhere
    tall[0, 0] = 0  # a hole: the table
    height = Preprocess(crop=None, stride=1, normalize="height")
    minmax = Preprocess(crop=None, stride=1, normalize="minmax")
    for image in (table, tall):
        x = prepare_depth(image, height)
        assert x[15, 15] == pytest.approx(2 / HEIGHT_SCALE_MM) and x[30, 30] == 0
    assert prepare_depth(tall, height)[0, 0] == 0
    # min-max: the same step is 1.0 alone and 0.02 beside the fold
    assert prepare_depth(table, minmax)[15, 15] != pytest.approx(
        prepare_depth(tall, minmax)[15, 15], abs=0.5)


def test_a_run_saved_before_the_recipe_settings_loads_as_it_was_trained():
    saved = preset_config("authors").to_dict()
    for key in recipe_keys():
        saved.pop(key)
    saved["preprocess"].pop("normalize")
    config = from_dict(saved)
    assert (config.lr_schedule, config.dice_weight, config.precision,
            config.preprocess.normalize) == ("step", 0.0, "auto", "minmax")
    assert config == preset_config("authors")


def recipe_keys() -> tuple[str, ...]:
    return ("lr_schedule", "optimizer", "weight_decay", "dice_weight", "precision", "compile")


def test_the_default_is_the_cpu_preset_and_the_old_presets_are_unchanged():
    assert TrainConfig() == preset_config("cpu")
    authors = preset_config("authors")
    assert (authors.learning_rate, authors.lr_schedule, authors.lr_step_epochs,
            authors.epochs, authors.dice_weight, authors.preprocess.normalize,
            authors.precision) == (1e-3, "step", 30, 250, 0.0, "minmax", "auto")
    paper = preset_config("paper")
    assert (paper.network.base_channels, paper.network.padding, paper.learning_rate,
            paper.lr_schedule) == (64, "valid", 1e-5, "step")
