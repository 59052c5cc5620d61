"""A method's next-best grasp, for when the robot cannot reach its first choice.

The paper re-planned once when a grasp was out of the arm's reach. What "next best" means
depends on the method: ours takes the pixel of least directional uncertainty farther than
``exclude_px`` from the first choice, the Harris baselines the strongest corner there, and the
methods that pick a random pixel draw again with another seed.
"""

from __future__ import annotations

import numpy as np

from paintlabel.grasp.inputs import Observation
from paintlabel.grasp.poses import SlideSettings, with_poses
from paintlabel.grasp.record import Grasp
from paintlabel.grasp.registry import METHODS, run_method

EXCLUDE_PX = 20  # about 3 cm on the cloth seen from 0.7 m: elsewhere, not the next pixel
RESEED = 7919  # the redraw's seed offset (any fixed number: the redraw is reproducible)


def next_best(first: Grasp, observation: Observation, *, task: str = "edges", seed: int = 0,
              exclude_px: float = EXCLUDE_PX, slide: SlideSettings = SlideSettings()) -> Grasp:
    """The method's best grasp away from ``first`` (a found grasp), with poses."""
    name = first.method
    if name == "ours" and "directions" in first.extra:
        found = first.extra["directions"]
        far = (found.rows - first.v) ** 2 + (found.cols - first.u) ** 2 > exclude_px ** 2
        if not far.any():
            return Grasp.none(name, f"no other candidate farther than {exclude_px} px")
        uncertainty = np.where(far, found.uncertainty, np.inf)
        best = int(np.argmin(uncertainty))
        grasp = Grasp.at(name, found.rows[best], found.cols[best], *found.direction[best],
                         uncertainty=found.uncertainty[best], directions=found)
        return with_poses(grasp, observation.depth_m, observation.camera, slide)
    if name in ("harris-depth", "harris-color"):
        return run_method(name, observation, task=task, seed=seed, slide=slide,
                          exclude=(first.v, first.u, exclude_px))
    if name not in METHODS:
        raise ValueError(f"unknown grasp method {name!r}")
    return run_method(name, observation, task=task, seed=seed + RESEED, slide=slide)
