"""The training recipe: optimiser, learning-rate schedule, loss and numeric precision.

The ``authors`` and ``paper`` presets keep the authors' Adam with StepLR(30, 0.5) stepped
once per epoch and the paper's BCE with ``pos_weight`` 20. ``onecycle`` and ``cosine`` are
stepped once per *batch*, over exactly ``epochs x`` the batches an epoch runs (at most
``--max-batches``) steps (so a short run still anneals to the end instead of stopping at the
top of a StepLR staircase); the
schedule's state is in the checkpoint, so ``--resume`` continues it step for step.
"""

from __future__ import annotations

import contextlib
import math

import torch

from paintlabel.errors import PaintlabelError
from paintlabel.train.config import TrainConfig

PER_BATCH_SCHEDULES = ("onecycle", "cosine")
WARMUP_SHARE = 0.05  # cosine: a linear warm-up over the first 5 % of the steps
ONECYCLE_WARMUP = 0.25  # onecycle: the learning rate rises over the first quarter


def build_optimizer(config: TrainConfig, parameters) -> torch.optim.Optimizer:
    if config.optimizer == "adamw":
        return torch.optim.AdamW(parameters, lr=config.learning_rate,
                                 weight_decay=config.weight_decay)
    return torch.optim.Adam(parameters, lr=config.learning_rate,
                            weight_decay=config.weight_decay)


def epoch_batches(config: TrainConfig, loader_batches: int) -> int:
    """The batches an epoch runs: the loader's, at most ``max_batches``."""
    if config.max_batches is None:
        return loader_batches
    return min(loader_batches, config.max_batches)


def total_steps(config: TrainConfig, batches_per_epoch: int) -> int:
    """The optimiser steps of the whole run (``batches_per_epoch``: the loader's; at most
    ``max_batches`` of them run): what a per-batch schedule is laid out over."""
    return max(1, config.epochs * epoch_batches(config, batches_per_epoch))


def onecycle_warmup(steps: int) -> float:
    """OneCycleLR's ``pct_start``: the first quarter of the steps — but where that puts the
    peak at step 0 (its warm-up ends at step ``pct_start * steps - 1``: a run of 4 steps,
    such as ``--epochs 2 --max-batches 2``), OneCycleLR divides by zero; there the peak is
    at step 1."""
    return 2 / steps if ONECYCLE_WARMUP * steps == 1 else ONECYCLE_WARMUP


def build_schedule(config: TrainConfig, optimizer: torch.optim.Optimizer,
                   batches_per_epoch: int):
    """The schedule; :func:`per_batch` says whether it steps per batch or per epoch."""
    if config.lr_schedule == "step":
        return torch.optim.lr_scheduler.StepLR(optimizer, config.lr_step_epochs, config.lr_gamma)
    steps = total_steps(config, batches_per_epoch)
    if config.lr_schedule == "onecycle":
        # the peak is --lr; it starts at lr/25 and ends at lr/25e4 (PyTorch's defaults)
        return torch.optim.lr_scheduler.OneCycleLR(optimizer, max_lr=config.learning_rate,
                                                   total_steps=steps,
                                                   pct_start=onecycle_warmup(steps))
    if config.lr_schedule == "cosine":
        warmup = max(1, round(WARMUP_SHARE * steps))

        def factor(step: int) -> float:
            if step < warmup:
                return (step + 1) / warmup
            progress = min(1.0, (step - warmup) / max(1, steps - warmup))
            return 0.5 * (1.0 + math.cos(math.pi * progress))

        return torch.optim.lr_scheduler.LambdaLR(optimizer, factor)
    raise PaintlabelError(f"unknown lr_schedule {config.lr_schedule!r} (known: step, "
                          f"{', '.join(PER_BATCH_SCHEDULES)})")


def per_batch(config: TrainConfig) -> bool:
    return config.lr_schedule in PER_BATCH_SCHEDULES


def check_resumable(config: TrainConfig, saved: dict, batches_per_epoch: int) -> None:
    """A per-batch schedule is laid out over the whole run: resuming it with another number
    of epochs (or batches) would not continue the same run."""
    if not per_batch(config):
        return
    planned = saved.get("total_steps")
    steps = total_steps(config, batches_per_epoch)
    if planned is not None and planned != steps:
        raise PaintlabelError(f"--resume of a {config.lr_schedule} run planned over {planned} "
                              f"steps with settings that give {steps} (keep --epochs, "
                              "--batch-size and --max-batches as the run started)")


def segmentation_loss(logits: torch.Tensor, targets: torch.Tensor,
                      config: TrainConfig) -> torch.Tensor:
    """The paper's loss — per class, the mean pixel-wise BCE with positive weight
    ``pos_weight``, averaged over the classes — plus ``dice_weight`` times the soft Dice
    loss per class (1 - 2|P∩T| / (|P| + |T|) over the batch), which rewards overlap directly
    and so is not satisfied by marking a whole silhouette as edge."""
    logits = logits.float()
    weight = torch.full((logits.shape[1], 1, 1), config.pos_weight, device=logits.device)
    per_pixel = torch.nn.functional.binary_cross_entropy_with_logits(
        logits, targets, pos_weight=weight, reduction="none")
    loss = per_pixel.mean(dim=(0, 2, 3)).mean()
    if config.dice_weight > 0:
        probabilities = torch.sigmoid(logits)
        overlap = (probabilities * targets).sum(dim=(0, 2, 3))
        sizes = probabilities.sum(dim=(0, 2, 3)) + targets.sum(dim=(0, 2, 3))
        dice = 1.0 - (2.0 * overlap + 1.0) / (sizes + 1.0)
        loss = loss + config.dice_weight * dice.mean()
    return loss


def autocast(config: TrainConfig):
    """The forward pass's precision: ``auto`` is float16 autocast on CUDA and float32 on the
    CPU; ``bf16`` is bfloat16 autocast on either (fast where the CPU has AVX-512 BF16 or
    AMX, slower where it must emulate it); ``fp32`` turns autocast off."""
    device = "cuda" if config.device == "cuda" else "cpu"
    if config.precision == "bf16":
        return torch.autocast(device, dtype=torch.bfloat16)
    if config.precision == "auto" and device == "cuda":
        return torch.autocast("cuda", dtype=torch.float16)
    return contextlib.nullcontext()


def uses_grad_scaler(config: TrainConfig) -> bool:
    """float16 needs loss scaling; bfloat16 has float32's range and does not."""
    return config.device == "cuda" and config.precision == "auto"
