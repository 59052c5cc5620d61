"""Grasp selection: our directional-uncertainty method, the paper's baselines and ablations,
and the sliding grasp's poses. Depends on numpy and OpenCV only, so a robot can import it
cheaply.

    from paintlabel.grasp import select_grasp
    grasp = select_grasp(outer_prob, inner_prob)          # the most certain edge grasp
    grasp.found, (grasp.u, grasp.v), grasp.alpha, grasp.reason

    from paintlabel.grasp import Observation, run_method
    run_method("canny-depth", Observation(depth_mm=depth), seed=3)
"""

from paintlabel.grasp.direction import EdgeDirections, directional_uncertainty
from paintlabel.grasp.inputs import Camera, Observation, binary
from paintlabel.grasp.ours import select_grasp
from paintlabel.grasp.poses import SlideSettings, grasp_poses, with_poses
from paintlabel.grasp.record import Grasp, GraspPoses
from paintlabel.grasp.registry import METHODS, method_names, run_method

__all__ = ["METHODS", "Camera", "EdgeDirections", "Grasp", "GraspPoses", "Observation",
           "SlideSettings", "binary", "directional_uncertainty", "grasp_poses",
           "method_names", "run_method", "select_grasp", "with_poses"]
