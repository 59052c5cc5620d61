"""Depth in, cloth regions out: a trained segmenter as grasp selection sees it.

:func:`segment` is the one way paintlabel runs a trained network on a depth image — the
``paintlabel predict`` command and the grasp evaluation both call it, so what a method is
evaluated on is exactly what ``predict`` shows. It applies the run's own preprocessing (crop,
stride, hole filling, min-max; docs/algorithm.md), runs the network, maps the probabilities
back into the full depth frame (0 outside the crop) and returns them as a grasp
:class:`~paintlabel.grasp.Observation` with 8-bit probability maps (``p * 255``, rounded).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from paintlabel.errors import PaintlabelError
from paintlabel.grasp.inputs import Camera, Observation


@dataclass(frozen=True, eq=False)
class Segmenter:
    """A trained network and the preprocessing it was trained with (from a run folder)."""

    model: object  # torch.nn.Module ready for inference (batch norm folded)
    config: object  # paintlabel.train.TrainConfig of the run
    device: str = "cpu"

    @property
    def input_shape(self) -> tuple[int, int]:
        return tuple(self.model.input_shape)


def load_segmenter(run: Path, device: Literal["cpu", "cuda"] = "cpu") -> Segmenter:
    """The best weights of a ``paintlabel train`` run folder; PaintlabelError if it is not one."""
    from paintlabel.train.run_folder import load_run

    model, config = load_run(run, device)
    return Segmenter(model, config, device)


def probability_maps(segmenter: Segmenter, depth_mm: np.ndarray, name: str = "depth"
                     ) -> np.ndarray:
    """(3, H, W) uint8 probabilities (corner, outer edge, inner edge) in the depth image's
    own frame; PaintlabelError if the image does not give the network's input size."""
    from paintlabel.train.evaluate import batch_probabilities
    from paintlabel.train.preprocess import prepare_depth, to_native

    pre = segmenter.config.preprocess
    x = prepare_depth(depth_mm, pre)
    if tuple(x.shape) != segmenter.input_shape:
        raise PaintlabelError(f"depth image {name} is {depth_mm.shape[1]}x{depth_mm.shape[0]}: "
                              f"the network expects input {segmenter.input_shape} after its "
                              "crop and stride")
    probabilities = batch_probabilities(segmenter.model, x, segmenter.device)
    top, left, height, width = segmenter.model.output_window(*x.shape)
    full = np.zeros((3, *x.shape), np.float32)
    full[:, top:top + height, left:left + width] = probabilities
    native = to_native(full, depth_mm.shape, pre)
    return (np.clip(native, 0, 1) * 255 + 0.5).astype(np.uint8)


def segment(segmenter: Segmenter, depth_mm: np.ndarray, color: np.ndarray | None = None,
            camera: Camera | None = None, name: str = "depth") -> Observation:
    """One depth image (uint16 mm) -> the Observation grasp selection runs on: the network's
    corner / outer-edge / inner-edge maps, with the depth (and color, camera) passed along."""
    maps = probability_maps(segmenter, depth_mm, name)
    return Observation(depth_mm=depth_mm, color=color, corner=maps[0], outer=maps[1],
                       inner=maps[2], camera=camera)
