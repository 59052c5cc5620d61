"""Running a network over a split: probabilities and the metrics."""

from __future__ import annotations

import numpy as np
import torch

from paintlabel.train.distributed import Distributed, all_reduce_sum
from paintlabel.train.metrics import CORNER_GRID, SegmentationMetrics, choose_thresholds


def target_window(model, targets: torch.Tensor) -> torch.Tensor:
    """The part of the targets the output covers: all of it, with either padding (the
    ``valid`` network mirrors its input by its border first)."""
    net = model.module if hasattr(model, "module") else model
    top, left, height, width = net.output_window(*targets.shape[-2:])
    return targets[..., top:top + height, left:left + width]


@torch.no_grad()
def accumulate(model, loader, device, stride: int, state: Distributed = Distributed(),
               corner_thresholds=(0.5,)) -> SegmentationMetrics:
    """The metrics' counters over a whole split (summed over the processes under DDP)."""
    model.eval()
    metrics = SegmentationMetrics(stride, corner_thresholds)
    for x, y, _ in loader:
        logits = model(x.to(device))
        probabilities = torch.sigmoid(logits).float().cpu().numpy()
        metrics.add(probabilities, target_window(model, y).numpy())
    if state.enabled:  # every process saw its share: add the counters up
        metrics.reduce(lambda counter: all_reduce_sum(counter, state))
    return metrics


def evaluate(model, loader, device, stride: int, state: Distributed = Distributed()) -> dict:
    return accumulate(model, loader, device, stride, state).result()


def score_best(model, evaluation: dict, device, stride: int,
               state: Distributed = Distributed()) -> tuple[dict, dict]:
    """(metrics per split, thresholds): the operating point chosen on the validation split
    (:func:`~paintlabel.train.metrics.choose_thresholds`), then validation and test scored
    at 0.5 / 0.6 and at that point (test: held-out figures at validation's thresholds)."""
    validation = accumulate(model, evaluation["validation"], device, stride, state,
                            CORNER_GRID)
    thresholds = choose_thresholds(validation)
    test = accumulate(model, evaluation["test"], device, stride, state,
                      (thresholds["corner"],))
    return ({"validation": validation.result(thresholds), "test": test.result(thresholds)},
            thresholds)


def batch_probabilities(model, depth: np.ndarray, device) -> np.ndarray:
    """(3, H', W') probabilities for one prepared depth image."""
    model.eval()
    with torch.no_grad():
        logits = model(torch.from_numpy(depth[None, None]).to(device))
    return torch.sigmoid(logits)[0].float().cpu().numpy()
