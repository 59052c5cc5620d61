"""Was a grasp a success, and if not, why — judged from the simulator's state.

The paper's rules (docs/grasp_evaluation.md): a grasp succeeds when the cloth is lifted 30 cm
with the gripper (held between the pads after the lift, hanging from them or bunched up round
them: a crumpled cloth does not always unfold as it hangs; ``GraspStatus.held`` in
``sim_robot.grasp_outcome``, the one definition the rows' ``held_by`` uses too) and the
gripper holds what the task asks for — for edges the cloth's border (the pinch reaches within
2 cm of it), in one layer or folded over by at most 2 cm; for corners a corner (within 5 cm),
folded by at most 5 cm. More than that folded between the fingers, or two separate layers, is
a failure.

Everything is measured on the flat cloth (UV, metres from a corner), where "the border" and
"a corner" are exact. *What is pinched* is where the pads' inner faces touch the cloth after
the lift (``sim_robot.pinch.pinched_points``: contact points mapped into their elements, so
finer than the vertex grid; sampled over the hold's last 0.1 s). A single layer between two
pads is touched by both at the same cloth points where the touches face each other; when the
two pads touch cloth far apart in UV there, two layers lie between them and the layer nearer
the border in UV is a fold's flap: the fold is as long as that flap reaches.

Failure causes: *no grasp* (the method found nothing), *unreachable* (the arm could not reach
it, after one re-plan), *unstable* (the simulation failed), *misdetection* (the chosen point
was not on the cloth's border or a corner — an inner fold, a crease, the table), *grasp
error* (a real edge or corner, missed, slipped, or folded more than allowed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

CAUSES = ("misdetection", "grasp error", "no grasp", "unreachable", "unstable")


@dataclass(frozen=True)
class JudgeRules:
    edge_band_m: float = 0.02  # the edge rule: within 2 cm of the border, folds up to 2 cm
    corner_band_m: float = 0.05  # the corner rule: within 5 cm of a corner, folds up to 5 cm
    # the pads touch points this far apart in UV: two layers between them, not one
    layer_gap_m: float = 0.03
    off_cloth_m: float = 0.015  # a chosen point farther from the cloth is not on it

    def band(self, task: str) -> float:
        return self.edge_band_m if task == "edges" else self.corner_band_m


@dataclass(frozen=True)
class Verdict:
    success: bool
    cause: str | None  # one of CAUSES for a failure
    detail: str  # a short sentence: what was held, or what went wrong
    layers: int = 0  # between the pads after the lift (0: nothing touched both pads)
    reach_m: float = math.nan  # the pinch's nearest point to the border (edges) / a corner
    fold_m: float = math.nan  # how far a fold's flap reaches (0: one layer)
    chosen_m: float = math.nan  # the chosen point's distance (in UV) to the border / a corner


def feature_distance(uv: np.ndarray, side_m: float, task: str) -> np.ndarray:
    """Distance (m) of flat-cloth points (N, 2) to the border (edges) or the nearest corner."""
    uv = np.atleast_2d(np.asarray(uv, float))
    if task == "edges":
        return np.minimum(uv, side_m - uv).min(axis=1)
    corners = np.array([[0.0, 0.0], [0.0, side_m], [side_m, 0.0], [side_m, side_m]])
    return np.linalg.norm(uv[:, None, :] - corners[None], axis=2).min(axis=1)


def pinch_layers(uv_pos: np.ndarray, uv_neg: np.ndarray, side_m: float, task: str,
                 rules: JudgeRules, local_pos: np.ndarray | None = None,
                 local_neg: np.ndarray | None = None) -> tuple[int, float]:
    """(layers, fold length in m) from the UV points each pad touches: one layer when the
    pads touch the same cloth; else two, and the fold is as long as the flap (the pad's
    points nearer the feature) reaches from it.

    With the touches' grasp-frame positions (``local_*``, (K, 3)), "the same cloth" is read
    where it is defined, across the pads: each touch is compared (in UV) with the other pad's
    touch nearest it in the grasp frame (across the pads' width and along the fingers), and
    the pads hold one layer when either pad's touches are mostly across from the same cloth
    (the median gap of either pad within ``rules.layer_gap_m``). A single layer lying along
    one pad and touched by the other only near the tip is then one layer, however many places
    the first pad touches farther up; two layers are across from each other at every touch.
    Without positions (attempts/1 rows) each touch is compared with the other pad's nearest
    in UV, all touches pooled, as before."""
    if len(uv_pos) == 0 or len(uv_neg) == 0:
        return 0, math.nan
    gaps = np.linalg.norm(uv_pos[:, None, :] - uv_neg[None], axis=2)
    if local_pos is not None and local_neg is not None and len(local_pos) == len(uv_pos) \
            and len(local_neg) == len(uv_neg):
        apart = np.linalg.norm(np.asarray(local_pos)[:, None, 1:]
                               - np.asarray(local_neg)[None, :, 1:], axis=2)
        across_pos = gaps[np.arange(len(uv_pos)), apart.argmin(axis=1)]
        across_neg = gaps[apart.argmin(axis=0), np.arange(len(uv_neg))]
        separation = float(min(np.median(across_pos), np.median(across_neg)))
    else:
        separation = float(np.median(np.concatenate([gaps.min(axis=1), gaps.min(axis=0)])))
    if separation <= rules.layer_gap_m:
        return 1, 0.0
    depths = [feature_distance(points, side_m, task) for points in (uv_pos, uv_neg)]
    flap = min(depths, key=np.median)
    return 2, float(flap.max())


def judge(*, found: bool, reachable: bool, stable: bool, lifted: bool, task: str,
          side_m: float, pinched_pos: np.ndarray, pinched_neg: np.ndarray,
          chosen_uv: np.ndarray | None, chosen_off_cloth_m: float,
          between_uv: np.ndarray | None = None, rules: JudgeRules = JudgeRules(),
          status: str = "", problem: str | None = None, local_pos: np.ndarray | None = None,
          local_neg: np.ndarray | None = None) -> Verdict:
    """The verdict of one attempt (see the module docstring). ``pinched_*``: UV points the +x
    and -x pads' inner faces touch after the lift; ``between_uv``: UV of the cloth vertices
    lying between the pads (the pads press a coarse cloth at a few points only, so what they
    hold reaches as far as either); ``chosen_uv``: the flat-cloth point under the method's
    grasp point, ``chosen_off_cloth_m`` how far that point was from the cloth; ``problem`` what
    made it unreachable or unstable, for the detail; ``local_*`` the touches' grasp-frame
    positions, when known (see :func:`pinch_layers`)."""
    band = rules.band(task)
    feature = "the border" if task == "edges" else "a corner"
    if not found:
        return Verdict(False, "no grasp", "the method found no grasp")
    if not reachable:
        return Verdict(False, "unreachable", problem or "out of the arm's reach")
    if not stable:
        return Verdict(False, "unstable", f"the simulation went unstable ({problem})" if problem
                       else "the simulation went unstable")
    chosen = math.inf if chosen_uv is None or chosen_off_cloth_m > rules.off_cloth_m else float(
        feature_distance(chosen_uv, side_m, task)[0])
    on_feature = chosen <= band
    points = np.concatenate([np.reshape(pinched_pos, (-1, 2)), np.reshape(pinched_neg, (-1, 2)),
                             np.reshape([] if between_uv is None else between_uv, (-1, 2))])
    reach = float(feature_distance(points, side_m, task).min()) if len(points) else math.nan
    layers, fold = pinch_layers(np.reshape(pinched_pos, (-1, 2)),
                                np.reshape(pinched_neg, (-1, 2)), side_m, task, rules,
                                local_pos, local_neg)
    facts = dict(layers=layers, reach_m=reach, fold_m=fold, chosen_m=chosen)
    if lifted and layers >= 1 and reach <= band and fold <= band:
        held = "one layer" if layers == 1 else f"folded {fold * 100:.1f} cm"
        return Verdict(True, None, f"lifted by {feature}, {held}", **facts)
    if not on_feature:
        where = "off the cloth" if math.isinf(chosen) else f"{chosen * 100:.1f} cm from {feature}"
        return Verdict(False, "misdetection", f"the chosen point was {where}", **facts)
    if not lifted:
        # (a tangled cloth is lifted: sim_robot.grasp_outcome.GraspStatus.held)
        what = {"dropped": "slipped out of the gripper",
                "missed": "the pads missed the cloth"}.get(status, status or "not lifted")
        return Verdict(False, "grasp error", what, **facts)
    if layers == 0:
        return Verdict(False, "grasp error", "lifted, but not between both pads", **facts)
    if reach > band:
        return Verdict(False, "grasp error", f"held {reach * 100:.1f} cm from {feature}",
                       **facts)
    return Verdict(False, "grasp error", f"folded {fold * 100:.1f} cm between the fingers",
                   **facts)
