"""``paintlabel eval-grasp``: the paper's grasp experiments (Tables I–III) on a simulated Sawyer.

Per attempt the unpainted cloth is dropped with the paper's protocol, seen through the
simulated Kinect, a method picks a grasp (paintlabel.grasp), the arm executes the sliding pinch
(sim_robot.grasp_execution) and the judge (:mod:`paintlabel.eval_grasp.judge`) decides from the
simulator's state. See docs/grasp_evaluation.md.
"""

from paintlabel.eval_grasp.config import EvalGraspConfig
from paintlabel.eval_grasp.judge import JudgeRules, Verdict, judge

__all__ = ["EvalGraspConfig", "JudgeRules", "Verdict", "eval_grasp", "judge"]


def eval_grasp(config: EvalGraspConfig):
    from paintlabel.eval_grasp.stage import eval_grasp as run

    return run(config)
