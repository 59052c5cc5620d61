"""An unreachable grasp's cause says what was tried, as the row's ``replanned`` and the run's
``--replan`` have it: never "re-planned once" for a run that re-plans nothing."""

from paintlabel.eval_grasp.attempt import _problem
from sim_robot.grasp_outcome import GraspOutcome, GraspStatus


def unreachable() -> GraspOutcome:
    return GraspOutcome(mode="attached", reached=False, status=GraspStatus.UNREACHABLE,
                        unreachable="pre-slide")


def test_the_cause_says_whether_the_grasp_was_re_planned():
    assert _problem(unreachable(), replanned=True, replan=True) == \
        "unreachable: pre-slide (re-planned once)"
    assert _problem(unreachable(), replanned=False, replan=False) == \
        "unreachable: pre-slide (not re-planned: --no-replan)"
    assert _problem(unreachable(), replanned=False, replan=True) == \
        "unreachable: pre-slide (no next-best grasp)"


def test_a_reached_grasp_has_only_its_instability_as_problem():
    outcome = GraspOutcome(mode="attached", reached=True, status=GraspStatus.UNSTABLE,
                           instability="cloth passed through the table")
    assert _problem(outcome, replanned=False, replan=True) == "cloth passed through the table"
