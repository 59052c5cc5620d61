"""The network's input, made the same way in training and in ``predict`` (one function).

The authors filled depth holes with the image maximum when training but with 0 at inference,
so the network saw holes it was never trained on; here both go through
:func:`prepare_depth`: crop to the workspace, subsample by the stride, fill holes with the
farthest valid depth of the crop (a hole is most often the table seen past an edge), then
min-max normalise each image to [0, 1].
"""

from __future__ import annotations

import numpy as np

from paintlabel.errors import PaintlabelError
from paintlabel.train.config import Preprocess

# "height" input: 1.0 is this far above the table (a bunched cloth's folds stand 2-10 cm)
HEIGHT_SCALE_MM = 50.0


def _window(image: np.ndarray, pre: Preprocess) -> np.ndarray:
    if pre.crop is not None:
        top, left, height, width = pre.crop
        if top + height > image.shape[0] or left + width > image.shape[1]:
            raise PaintlabelError(f"the image is {image.shape[1]}x{image.shape[0]}, smaller "
                                  f"than the network's crop {pre.crop} (top, left, height, "
                                  "width)")
        image = image[top:top + height, left:left + width]
    return image[::pre.stride, ::pre.stride]


def prepare_depth(depth_mm: np.ndarray, pre: Preprocess) -> np.ndarray:
    """(H', W') float32 in [0, 1] from a uint16 depth image in millimetres (0 = hole)."""
    depth = np.asarray(depth_mm)
    if depth.ndim != 2 or depth.dtype != np.uint16:
        raise PaintlabelError(f"depth must be a 16-bit single-channel image (got {depth.dtype} "
                              f"{depth.shape})")
    window = _window(depth, pre).astype(np.float32)
    valid = window > 0
    if not valid.any():
        return np.zeros(window.shape, np.float32)
    if pre.normalize == "height":
        table = float(np.median(window[valid]))
        height = np.where(valid, table - window, 0.0) / HEIGHT_SCALE_MM
        return height.astype(np.float32)
    window = np.where(valid, window, window[valid].max())
    low, high = float(window.min()), float(window.max())
    if high <= low:
        return np.zeros(window.shape, np.float32)
    return ((window - low) / (high - low)).astype(np.float32)


def prepare_mask(mask: np.ndarray, pre: Preprocess) -> np.ndarray:
    """(3, H', W') float32 0/1 targets from a labels/1 mask (H, W, 3; 255 = on)."""
    return np.ascontiguousarray(_window(np.asarray(mask), pre).transpose(2, 0, 1) > 0,
                                dtype=np.float32)


def input_shape(image_shape: tuple[int, int], pre: Preprocess) -> tuple[int, int]:
    height, width = image_shape if pre.crop is None else pre.crop[2:]
    return (-(-height // pre.stride), -(-width // pre.stride))


def to_native(probabilities: np.ndarray, image_shape: tuple[int, int], pre: Preprocess
              ) -> np.ndarray:
    """Network-resolution maps (C, H', W') placed back into the full depth image (C, H, W):
    each value repeated over its stride x stride pixels, 0 outside the crop."""
    channels = probabilities.shape[0]
    out = np.zeros((channels, *image_shape), probabilities.dtype)
    top, left = (0, 0) if pre.crop is None else pre.crop[:2]
    height, width = image_shape if pre.crop is None else pre.crop[2:]
    up = probabilities.repeat(pre.stride, axis=1).repeat(pre.stride, axis=2)
    out[:, top:top + height, left:left + width] = up[:, :height, :width]
    return out
