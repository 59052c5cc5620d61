"""One definition of a held cloth: an attempt's row (``held_by``) and its verdict (the judge's
*lifted*) read the same ``GraspStatus.held``, so a tangled lift that succeeds says what held it.

Built from a hand-made outcome (no simulation): a single layer pinched at the +u border."""

from dataclasses import replace

import numpy as np
import pytest

from paintlabel.eval_grasp.attempt import Unit, _row, verdict_of_row
from paintlabel.eval_grasp.config import EvalGraspConfig
from paintlabel.grasp.record import Grasp, GraspPoses
from sim_robot.grasp_outcome import GraspOutcome, GraspStatus
from sim_robot.pinch import PinchedPoints

CONFIG = EvalGraspConfig(segmenter="oracle", pinch="attached")
SIDE = CONFIG.cloth_size_m


def border_pinch() -> PinchedPoints:
    """Both pads on one layer, 0 to 3 cm in from the +u border, across from each other."""
    along = np.linspace(0.0, 0.03, 5)
    uv = np.stack([SIDE - along, np.full_like(along, 0.15)], axis=1)
    local = np.stack([np.zeros_like(along), np.zeros_like(along), -0.06 + along], axis=1)
    return PinchedPoints(np.repeat([0, 1], len(along)), np.vstack([uv, uv]),
                         np.vstack([local, local]))


def row_of(status: GraspStatus) -> dict:
    pose = np.eye(4)
    grasp = replace(Grasp.at("ours", 10, 20, 1.0, 0.0), poses=GraspPoses(
        np.zeros(3), np.array([1.0, 0.0, 0.0]), pose, pose, pose, pose))
    points = border_pinch()
    outcome = GraspOutcome(mode="attached", reached=status.reached, status=status,
                           attached=np.array([1, 2]), pinched_points=points,
                           closed_points=points)
    return _row(Unit(0, 0), "ours", CONFIG, "oracle", 0, grasp, outcome, False,
                np.array([SIDE - 0.005, 0.15]), 0.0, 1, True)


def test_a_tangled_lift_is_held_in_its_row_and_a_success_in_its_verdict():
    row = row_of(GraspStatus.TANGLED)
    verdict = verdict_of_row(row, CONFIG)
    assert row["status"] == "tangled"
    assert row["held_by"] == "attached"
    assert verdict.success and verdict.layers == 1


@pytest.mark.parametrize("status", list(GraspStatus))
def test_every_status_is_held_in_its_row_exactly_when_its_verdict_says_lifted(status):
    # the pinch is perfect, so the verdict is a success exactly when the cloth was lifted
    row = row_of(status)
    assert (row["held_by"] is not None) is status.held
    assert verdict_of_row(row, CONFIG).success is status.held


def test_the_status_strings_are_the_rows_strings():
    # attempts tables store these words: an enum value renamed would orphan published rows
    assert [s.value for s in GraspStatus] == ["lifted", "tangled", "dropped", "missed",
                                             "unreachable", "blocked", "unstable"]
    assert {s for s in GraspStatus if s.held} == {GraspStatus.LIFTED, GraspStatus.TANGLED}
