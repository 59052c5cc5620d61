"""The judge on hand-made pinches: which cloth points each pad touches after the lift, in UV on
a 30.5 cm cloth. Each rule of the paper (2 cm of the border, folds of at most 2 cm, 5 cm of a
corner) is checked on both sides of its bound, and each failure cause once."""

import math

import numpy as np
import pytest

from paintlabel.eval_grasp.judge import JudgeRules, feature_distance, judge, pinch_layers

SIDE = 0.305


def strip(u0: float, u1: float, v: float = 0.15, n: int = 6) -> np.ndarray:
    """Points along u from u0 to u1 at height v (a pad's contacts on one layer)."""
    return np.stack([np.linspace(u0, u1, n), np.full(n, v)], axis=1)


def verdict(pos, neg, task="edges", chosen=(0.005, 0.15), lifted=True, **kw):
    args = dict(found=True, reachable=True, stable=True, lifted=lifted, task=task, side_m=SIDE,
                pinched_pos=np.asarray(pos, float).reshape(-1, 2),
                pinched_neg=np.asarray(neg, float).reshape(-1, 2),
                chosen_uv=None if chosen is None else np.asarray(chosen, float),
                chosen_off_cloth_m=0.0)
    args.update(kw)
    return judge(**args)


def test_distances_to_the_border_and_to_the_corners():
    uv = np.array([[0.0, 0.1], [0.3, 0.15], [0.15, 0.15], [0.02, 0.02]])
    assert np.allclose(feature_distance(uv, SIDE, "edges"), [0.0, 0.005, 0.15, 0.02])
    assert np.allclose(feature_distance(uv, SIDE, "corners"),
                       [0.1, math.hypot(0.005, 0.15), math.hypot(0.15, 0.15),
                        math.hypot(0.02, 0.02)])


def test_one_layer_held_at_the_border_is_a_success():
    result = verdict(strip(0.0, 0.04), strip(0.002, 0.038))
    assert result.success and result.cause is None
    assert result.layers == 1 and result.fold_m == 0.0 and result.reach_m == 0.0


@pytest.mark.parametrize("inner_edge, success", [(0.019, True), (0.021, False)])
def test_the_pinch_must_reach_within_2_cm_of_the_border(inner_edge, success):
    result = verdict(strip(inner_edge, 0.06), strip(inner_edge, 0.06))
    assert result.success is success
    if not success:
        assert result.cause == "grasp error" and "from the border" in result.detail


def test_between_vertices_count_toward_the_reach():
    # the pads press the cloth 2.5 cm in, but a border vertex lies between them
    pads = strip(0.025, 0.05)
    assert not verdict(pads, pads).success
    assert verdict(pads, pads, between_uv=np.array([[0.0, 0.15]])).success


@pytest.mark.parametrize("fold, success", [(0.018, True), (0.025, False)])
def test_a_fold_of_the_edge_may_be_2_cm_long(fold, success):
    # the edge folded over at ``fold``: one pad touches the flap (border .. fold), the other
    # the cloth under it, farther than the layer gap from the flap in UV
    flap, under = strip(0.0, fold), strip(fold + 0.03, fold + 0.06)
    layers, length = pinch_layers(flap, under, SIDE, "edges", JudgeRules())
    assert layers == 2 and length == pytest.approx(fold)
    result = verdict(flap, under)
    assert result.success is success and result.layers == 2
    if not success:
        assert "folded" in result.detail


def test_two_layers_of_the_middle_are_a_failure():
    # a fold of the cloth's middle pinched: each pad touches a different, interior layer
    result = verdict(strip(0.10, 0.13), strip(0.18, 0.21), chosen=(0.12, 0.15))
    assert not result.success and result.layers == 2
    assert result.cause == "misdetection"  # the chosen point was 12 cm from the border


def test_the_chosen_point_decides_misdetection_or_grasp_error():
    inside = strip(0.05, 0.08)
    assert verdict(inside, inside, chosen=(0.01, 0.15)).cause == "grasp error"
    assert verdict(inside, inside, chosen=(0.05, 0.15)).cause == "misdetection"
    off = verdict(inside, inside, chosen=(0.0, 0.15), chosen_off_cloth_m=0.03)
    assert off.cause == "misdetection" and "off the cloth" in off.detail
    # a grasp off the cloth that still lifts it by the border is a success
    assert verdict(strip(0, .04), strip(0, .04), chosen=None, chosen_off_cloth_m=math.inf).success


def test_not_lifted_is_a_grasp_error_with_what_happened():
    border = strip(0.0, 0.04)
    result = verdict(border, border, lifted=False, status="dropped")
    assert not result.success and result.cause == "grasp error"
    assert "slipped" in result.detail
    assert verdict([], [], lifted=True).cause == "grasp error"  # lifted, nothing between pads


def test_no_grasp_unreachable_and_unstable_come_first():
    border = strip(0.0, 0.04)
    assert verdict(border, border, found=False).cause == "no grasp"
    assert verdict(border, border, reachable=False).cause == "unreachable"
    assert verdict(border, border, stable=False).cause == "unstable"


@pytest.mark.parametrize("distance, success", [(0.045, True), (0.055, False)])
def test_corners_within_5_cm_of_a_corner(distance, success):
    corner = np.array([SIDE, SIDE])
    towards = np.array([-1.0, -1.0]) / math.sqrt(2)
    points = corner + towards * np.linspace(distance, distance + 0.03, 5)[:, None]
    result = verdict(points, points, task="corners", chosen=corner + towards * 0.01)
    assert result.success is success
    if not success:
        assert result.cause == "grasp error"
    # the same pinch at an edge's middle is no corner grasp
    middle = verdict(strip(0.0, 0.04), strip(0.0, 0.04), task="corners", chosen=(0.0, 0.15))
    assert not middle.success and middle.cause == "misdetection"


def along_fingers(uv: np.ndarray, z0: float, z1: float) -> np.ndarray:
    """Grasp-frame positions of touches spread along the fingers from z0 to z1 (m), at the
    pads' middle across their width."""
    return np.stack([np.zeros(len(uv)), np.zeros(len(uv)), np.linspace(z0, z1, len(uv))], 1)


def test_one_layer_lying_along_a_pad_touched_by_the_other_near_the_tip_is_one_layer():
    # the cloth's edge rode up the lower pad: it touches the layer from the border (up the
    # finger) to 4.5 cm in (at the tip); the upper pad touches it only near the tip, where
    # the two face each other. Every touch counted: most of the lower pad's are 2-4.5 cm from
    # any upper touch, so it read as a fold; the facing touches say one layer
    lower = np.concatenate([strip(0.0, 0.01, n=6), strip(0.04, 0.045, n=2)])
    upper = strip(0.04, 0.045, n=2)
    lower_local = np.concatenate([along_fingers(lower[:6], -0.02, -0.03),
                                  along_fingers(lower[6:], -0.064, -0.068)])
    upper_local = along_fingers(upper, -0.064, -0.068)
    assert pinch_layers(upper, lower, SIDE, "edges", JudgeRules())[0] == 2  # UV alone
    layers, fold = pinch_layers(upper, lower, SIDE, "edges", JudgeRules(), upper_local,
                                lower_local)
    assert layers == 1 and fold == 0.0
    result = verdict(upper, lower, local_pos=upper_local, local_neg=lower_local)
    assert result.success and result.layers == 1


def test_two_layers_facing_each_other_are_still_a_fold():
    # a 2.5 cm flap folded under: the pads face each other along the same stretch of the
    # fingers, one touching the flap, the other the cloth 3 cm and more away from it in UV
    flap, under = strip(0.0, 0.025), strip(0.055, 0.08)
    local = along_fingers(flap, -0.03, -0.06)
    layers, fold = pinch_layers(flap, under, SIDE, "edges", JudgeRules(), local, local)
    assert layers == 2 and fold == pytest.approx(0.025)
    assert not verdict(flap, under, local_pos=local, local_neg=local).success


def test_two_layers_touched_at_different_stretches_of_the_fingers_are_still_two():
    # one pad touches the flap high up the fingers, the other the cloth under it near the
    # tips: whatever each touch is compared with across the pads is the other layer
    flap, under = strip(0.0, 0.025), strip(0.055, 0.08)
    layers, _ = pinch_layers(flap, under, SIDE, "edges", JudgeRules(),
                             along_fingers(flap, -0.01, -0.02), along_fingers(under, -0.05, -0.06))
    assert layers == 2


def test_a_touch_is_compared_with_the_touch_across_from_it_not_the_nearest_in_uv():
    # the upper pad's one touch lies across from the lower pad's touch 1.3 cm away in UV, and
    # 6 cm along the fingers from a lower touch on the very same UV spot: across decides
    upper = np.array([[0.076, 0.038]])
    lower = np.array([[0.0674, 0.0475], [0.076, 0.0385], [0.0, 0.04]])
    upper_local = np.array([[0.003, 0.0, -0.007]])
    lower_local = np.array([[-0.003, -0.01, 0.0], [-0.003, 0.0, -0.067], [-0.003, 0.005, -0.045]])
    layers, _ = pinch_layers(upper, lower, SIDE, "edges", JudgeRules(), upper_local, lower_local)
    assert layers == 1
    far = np.array([[0.0, 0.04], [0.076, 0.0385], [0.0, 0.04]])  # across from it: the border
    assert pinch_layers(upper, far, SIDE, "edges", JudgeRules(), upper_local, lower_local)[0] == 2
