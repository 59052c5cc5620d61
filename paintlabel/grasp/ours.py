"""Our method: the most certain grasp direction on the predicted edge (or corner)."""

from __future__ import annotations

import numpy as np

from paintlabel.grasp.direction import EdgeDirections, directional_uncertainty
from paintlabel.grasp.inputs import Observation, binary
from paintlabel.grasp.record import Grasp

TASKS = ("edges", "corners")


def prepare_masks(outer, inner, corner=None, threshold: float = 0.5,
                  remove_overlap: bool = True):
    """Thresholded masks; pixels both outer and inner edge dropped from both, as the authors
    did (they are the ones the network cannot place)."""
    outer, inner, corner = binary(outer, threshold), binary(inner, threshold), binary(
        corner, threshold)
    if remove_overlap and outer is not None and inner is not None:
        both = outer & inner
        if both.any():
            outer, inner = outer & ~both, inner & ~both
    return outer, inner, corner


def select_grasp(outer, inner, corner=None, *, task: str = "edges", threshold: float = 0.5,
                 k: int = 100, remove_overlap: bool = True, unsigned: bool = False,
                 method: str = "ours") -> Grasp:
    """The pixel of least directional uncertainty (ties: row-major), or "no grasp" with the
    reason. Maps are probabilities or masks (see :func:`~paintlabel.grasp.inputs.binary`).
    The per-pixel result rides along in ``grasp.extra["directions"]``."""
    if task not in TASKS:
        raise ValueError(f"task must be one of {TASKS} (got {task!r})")
    outer_mask, inner_mask, corner_mask = prepare_masks(outer, inner, corner, threshold,
                                                        remove_overlap)
    if outer_mask is None or inner_mask is None:
        return Grasp.none(method, "needs outer- and inner-edge maps")
    if task == "corners":
        if corner_mask is None or not corner_mask.any():
            return Grasp.none(method, "no corner pixels")
        found = directional_uncertainty(outer_mask, inner_mask, k, unsigned,
                                        candidates=corner_mask)
    else:
        found = directional_uncertainty(outer_mask, inner_mask, k, unsigned)
    return grasp_from(found, method)


def grasp_from(found: EdgeDirections, method: str) -> Grasp:
    if found.reason is not None:
        return Grasp.none(method, found.reason)
    best = int(np.argmin(found.uncertainty))  # first of equal minima: row-major
    return Grasp.at(method, found.rows[best], found.cols[best], *found.direction[best],
                    uncertainty=found.uncertainty[best],
                    inner=(int(found.inner_rows[best]), int(found.inner_cols[best])),
                    directions=found)


def ours(observation: Observation, *, task: str = "edges", seed: int = 0,
         threshold: float = 0.5, k: int = 100, unsigned: bool = False) -> Grasp:
    del seed  # deterministic
    return select_grasp(observation.outer, observation.inner, observation.corner, task=task,
                        threshold=threshold, k=k, unsigned=unsigned,
                        method="ours-unsigned" if unsigned else "ours")
