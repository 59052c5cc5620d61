"""Depth in, cloth regions out: a trained segmenter as grasp selection sees it.

:func:`segment` is the one way paintlabel runs a trained network on a depth image — the
``paintlabel predict`` command and the grasp evaluation both call it, so what a method is
evaluated on is exactly what ``predict`` shows. It applies the run's own preprocessing (crop,
stride, hole filling, min-max; docs/algorithm.md), runs the network and maps the
probabilities back into the full depth frame (0 outside the crop).

**The operating point.** Training chooses a probability threshold per class on the
validation split (``RUN/thresholds.json``; 0.5 for a run without one), because the loss's
positive weight of 20 puts the best threshold far above 0.5. :func:`probability_maps` gives
the true probabilities (8-bit, ``p * 255`` rounded: what ``predict`` writes as PNGs). The
:class:`~paintlabel.grasp.Observation` :func:`segment` returns carries **operating-point
maps** instead (:func:`operating_maps`): each class's probability rescaled piecewise
linearly, [0, t] -> [0, 0.5] and [t, 1] -> [0.5, 1], so that grasp selection's default
threshold 0.5 (``paintlabel.grasp.inputs.binary``: an 8-bit value above 127.5) selects
exactly the pixels with ``p > t`` — the run's operating point, with no threshold to pass.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from paintlabel.errors import PaintlabelError
from paintlabel.grasp.inputs import Camera, Observation
from schemas.labels import MASK_CLASSES


@dataclass(frozen=True, eq=False)
class Segmenter:
    """A trained network, the preprocessing it was trained with and its operating point
    (from a run folder)."""

    model: object  # torch.nn.Module ready for inference (batch norm folded)
    config: object  # paintlabel.train.TrainConfig of the run
    device: str = "cpu"
    # probability threshold per class: the run's thresholds.json, else 0.5 each
    thresholds: dict = field(default_factory=lambda: dict.fromkeys(MASK_CLASSES, 0.5))
    thresholds_chosen: bool = False  # False: the run has no thresholds.json (0.5 each)

    @property
    def input_shape(self) -> tuple[int, int]:
        return tuple(self.model.input_shape)


def load_segmenter(run: Path, device: Literal["cpu", "cuda"] = "cpu") -> Segmenter:
    """The best weights of a ``paintlabel train`` run folder and its thresholds;
    PaintlabelError if it is not one."""
    from paintlabel.train.run_folder import load_run, load_thresholds

    model, config = load_run(run, device)
    thresholds, chosen = load_thresholds(run)
    return Segmenter(model, config, device, thresholds, chosen)


def probabilities(segmenter: Segmenter, depth_mm: np.ndarray, name: str = "depth"
                  ) -> np.ndarray:
    """(3, H, W) float32 probabilities (corner, outer edge, inner edge) in the depth
    image's own frame; PaintlabelError if the image does not give the network's input
    size."""
    from paintlabel.train.evaluate import batch_probabilities
    from paintlabel.train.preprocess import prepare_depth, to_native

    pre = segmenter.config.preprocess
    x = prepare_depth(depth_mm, pre)
    if tuple(x.shape) != segmenter.input_shape:
        raise PaintlabelError(f"depth image {name} is {depth_mm.shape[1]}x{depth_mm.shape[0]}: "
                              f"the network expects input {segmenter.input_shape} after its "
                              "crop and stride")
    network = batch_probabilities(segmenter.model, x, segmenter.device)
    top, left, height, width = segmenter.model.output_window(*x.shape)
    full = np.zeros((3, *x.shape), np.float32)
    full[:, top:top + height, left:left + width] = network
    return np.clip(to_native(full, depth_mm.shape, pre), 0, 1)


def to_uint8(probability: np.ndarray) -> np.ndarray:
    """Probabilities as 8-bit maps, ``p * 255`` rounded."""
    return (np.clip(probability, 0, 1) * 255 + 0.5).astype(np.uint8)


def probability_maps(segmenter: Segmenter, depth_mm: np.ndarray, name: str = "depth"
                     ) -> np.ndarray:
    """(3, H, W) uint8 probabilities (``p * 255``, rounded) in the depth image's frame."""
    return to_uint8(probabilities(segmenter, depth_mm, name))


def operating_maps(probability: np.ndarray, thresholds: dict) -> np.ndarray:
    """(3, H, W) uint8 operating-point maps of (3, H, W) probabilities: class c's ``p``
    rescaled so that its threshold ``t`` lands on 0.5 (``p / t / 2`` up to ``t``, ``0.5 +
    (p - t) / (1 - t) / 2`` above), times 255, rounded — and then kept at 128 or more
    exactly where ``p > t`` and at 127 or less elsewhere, so ``map > 127.5`` is ``p > t``
    pixel for pixel despite the rounding. With ``t = 0.5`` it is the 8-bit probability
    (but for ``p`` exactly 0.5)."""
    out = np.empty(probability.shape, np.uint8)
    for c, name in enumerate(MASK_CLASSES):
        p, t = probability[c], float(thresholds[name])
        if not 0 < t < 1:
            raise PaintlabelError(f"the {name} threshold must be in (0, 1) (got {t})")
        above = p > t
        scaled = np.where(above, 0.5 + 0.5 * (p - t) / (1 - t), 0.5 * p / t)
        q = to_uint8(scaled)
        out[c] = np.where(above, np.maximum(q, 128), np.minimum(q, 127))
    return out


def segment_with_probabilities(segmenter: Segmenter, depth_mm: np.ndarray,
                               color: np.ndarray | None = None, camera: Camera | None = None,
                               name: str = "depth") -> tuple[Observation, np.ndarray]:
    """:func:`segment`'s Observation and the uint8 probability maps (one network run)."""
    probability = probabilities(segmenter, depth_mm, name)
    maps = operating_maps(probability, segmenter.thresholds)
    observation = Observation(depth_mm=depth_mm, color=color, corner=maps[0], outer=maps[1],
                              inner=maps[2], camera=camera)
    return observation, to_uint8(probability)


def segment(segmenter: Segmenter, depth_mm: np.ndarray, color: np.ndarray | None = None,
            camera: Camera | None = None, name: str = "depth") -> Observation:
    """One depth image (uint16 mm) -> the Observation grasp selection runs on: the network's
    corner / outer-edge / inner-edge maps at the run's operating point (thresholding them at
    0.5 gives ``p > t`` per class; :func:`operating_maps`), with the depth (and color,
    camera) passed along."""
    return segment_with_probabilities(segmenter, depth_mm, color, camera, name)[0]
