"""Running a network over a split: probabilities and the metrics."""

from __future__ import annotations

import numpy as np
import torch

from paintlabel.train.distributed import Distributed, all_reduce_sum
from paintlabel.train.metrics import SegmentationMetrics


def target_window(model, targets: torch.Tensor) -> torch.Tensor:
    """The part of the targets the output covers (all of it with same padding)."""
    net = model.module if hasattr(model, "module") else model
    top, left, height, width = net.output_window(*targets.shape[-2:])
    return targets[..., top:top + height, left:left + width]


@torch.no_grad()
def evaluate(model, loader, device, stride: int, state: Distributed = Distributed()) -> dict:
    model.eval()
    metrics = SegmentationMetrics(stride)
    for x, y, _ in loader:
        logits = model(x.to(device))
        probabilities = torch.sigmoid(logits).float().cpu().numpy()
        metrics.add(probabilities, target_window(model, y).numpy())
    if state.enabled:  # every process saw its share: add the counters up
        for key in metrics.counts:
            metrics.counts[key] = all_reduce_sum(metrics.counts[key], state)
        metrics.positive_hist = all_reduce_sum(metrics.positive_hist, state)
        metrics.negative_hist = all_reduce_sum(metrics.negative_hist, state)
        metrics.corner = all_reduce_sum(metrics.corner, state)
    return metrics.result()


def class_loss(logits: torch.Tensor, targets: torch.Tensor, pos_weight: float) -> torch.Tensor:
    """Mean over the 3 classes of pixel-wise BCE with positive weight ``pos_weight``."""
    weight = torch.full((logits.shape[1], 1, 1), pos_weight, device=logits.device)
    per_pixel = torch.nn.functional.binary_cross_entropy_with_logits(
        logits.float(), targets, pos_weight=weight, reduction="none")
    return per_pixel.mean(dim=(0, 2, 3)).mean()


def batch_probabilities(model, depth: np.ndarray, device) -> np.ndarray:
    """(3, H', W') probabilities for one prepared depth image."""
    model.eval()
    with torch.no_grad():
        logits = model(torch.from_numpy(depth[None, None]).to(device))
    return torch.sigmoid(logits)[0].float().cpu().numpy()
