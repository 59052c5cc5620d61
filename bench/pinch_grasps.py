"""The hand-placed edge grasps of the pinch benches, built and judged one way for both
(``bench_pinch.py``: reliability and cost; ``bench_pinch_perturb.py``: does the outcome hold
under perturbations as small as another CPU's last bits, or a millimetre of aim).

Twenty grasps at the flat cloth's edge: all four edges, 0 to 10 cm from an edge's middle, the
slide 0 to 17 degrees off the edge's inward normal. The first ten are the original
``bench_pinch`` set.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

# (edge: the outward normal's direction in degrees, offset along the edge (m), slide's angle
# off the inward normal (degrees))
GRASPS = [(0, 0.0, 0), (0, 0.08, 10), (90, 0.0, 0), (90, -0.05, 17), (180, 0.03, 0),
          (180, -0.10, 10), (270, 0.0, 0), (270, 0.06, -12), (0, -0.04, -17), (90, 0.10, 5),
          (0, 0.05, 5), (90, 0.04, -8), (180, 0.0, -5), (180, 0.06, 8), (270, -0.04, 8),
          (270, 0.09, 0), (0, -0.09, 0), (90, -0.09, -10), (180, -0.05, -15), (270, -0.08, -5)]


@dataclass(frozen=True)
class Aim:
    """A change to a hand-placed grasp: the grasp point moved (m, along the edge's inward
    normal and along the edge), the slide turned (degrees), the cloth's friction scaled,
    the cloth's start state perturbed by noise of this size (m)."""

    inward_m: float = 0.0
    along_m: float = 0.0
    yaw_deg: float = 0.0
    friction_scale: float = 1.0
    state_noise_m: float = 0.0
    noise_seed: int = 0


def grasp_indices(text: str) -> list[int]:
    """Grasp numbers from "0-9,12" (out-of-range numbers left out)."""
    picked: list[int] = []
    for part in text.split(","):
        first, _, last = part.partition("-")
        picked += list(range(int(first), int(last or first) + 1))
    return [i for i in picked if 0 <= i < len(GRASPS)]


def grasp_of(world, grasp: tuple[float, float, float], aim: Aim = Aim()):
    """(SlideGrasp, the flat-cloth UV under the grasp point) of hand-placed grasp ``grasp``
    on ``world``'s flat cloth, changed by ``aim``."""
    from sim_robot.grasp_settings import SlideGrasp

    edge_deg, offset, off_deg = grasp
    side = world.config.cloth.side_m
    normal = np.array([math.cos(math.radians(edge_deg)), math.sin(math.radians(edge_deg))])
    along = np.array([-normal[1], normal[0]])
    point = np.r_[normal * side / 2 + along * (offset + aim.along_m) - normal * aim.inward_m,
                  0.002]
    angle = math.radians(off_deg + aim.yaw_deg)
    inward = -normal
    direction = np.array([inward[0] * math.cos(angle) - inward[1] * math.sin(angle),
                          inward[0] * math.sin(angle) + inward[1] * math.cos(angle)])
    return SlideGrasp.toward(point, direction), world.surface_uv(point)[0]


PADS = ("pad_pos", "pad_neg")


def place(world, aim: Aim = Aim()) -> None:
    """The flat cloth at the origin, with ``aim``'s start-state noise, and every friction
    coefficient a pinch meets (the cloth's and the pads') scaled by ``aim.friction_scale``."""
    from sim_robot.scene import perturb_cloth

    model, arm = world.scene.model, world.arm
    pads = [model.geom(arm.prefix + name).id for name in PADS]
    if not hasattr(world, "bench_friction"):
        world.bench_friction = (float(model.flex_friction[0, 0]),
                                model.geom_friction[pads, 0].copy())
    cloth, pad = world.bench_friction
    model.flex_friction[0, 0] = cloth * aim.friction_scale
    model.geom_friction[pads, 0] = pad * aim.friction_scale
    world.scene.place_flat(np.zeros(2), 0.0)
    if aim.state_noise_m:
        perturb_cloth(world.scene, aim.state_noise_m, aim.noise_seed)


def judged_facts(outcome, chosen_uv) -> dict:
    """What the evaluation's judge reads of a hand grasp, as an attempts/2 row holds it (see
    ``paintlabel.eval_grasp.attempt.verdict_of_row``): the grasp point is on the cloth."""
    from paintlabel.eval_grasp.attempt import held_points

    held = held_points(outcome)
    return {"found": True, "task": "edges", "status": outcome.status.value,
            "problem": outcome.instability, "chosen_uv": [float(x) for x in chosen_uv],
            "chosen_off_cloth_m": 0.0,
            "pinched_pad": [] if held is None else held.pad.tolist(),
            "pinched_uv": [] if held is None else held.uv.tolist(),
            "pinched_local": [] if held is None else held.local.tolist(),
            "between_vertices": [int(v) for v in outcome.between]}


def verdict_of(facts: dict, vertices: int, vertex_uv: np.ndarray | None = None):
    """The evaluation's own verdict of a hand grasp's ``facts`` (:func:`judged_facts`, or a
    saved row of them) on the flat cloth of ``vertices`` per side."""
    from paintlabel.eval_grasp.attempt import verdict_of_row
    from paintlabel.eval_grasp.config import EvalGraspConfig

    return verdict_of_row(facts, EvalGraspConfig(vertices=vertices), vertex_uv=vertex_uv)
