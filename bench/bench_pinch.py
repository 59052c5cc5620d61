"""How reliably the sliding pinch lifts a flat cloth by its edge, and what a grasp costs.

Ten hand-placed grasps at the edge of the flat 13 x 13 cloth — all four edges, 0 to 10 cm from
an edge's middle, the slide 0 to 17 degrees off the edge's normal — executed with exactly the
settings ``paintlabel eval-grasp`` uses (paintlabel.eval_grasp.attempt.execution_settings),
judged by its judge. Prints per grasp the status, the verdict and the wall/simulated time, then
the totals per mode::

    python bench/bench_pinch.py                  # both modes
    python bench/bench_pinch.py --mode friction
"""

from __future__ import annotations

import argparse
import math
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from paintlabel.eval_grasp.attempt import execution_settings, held_points  # noqa: E402
from paintlabel.eval_grasp.judge import judge  # noqa: E402

# (edge: the outward normal's direction in degrees, offset along the edge (m), slide's angle
# off the inward normal (degrees))
GRASPS = [(0, 0.0, 0), (0, 0.08, 10), (90, 0.0, 0), (90, -0.05, 17), (180, 0.03, 0),
          (180, -0.10, 10), (270, 0.0, 0), (270, 0.06, -12), (0, -0.04, -17), (90, 0.10, 5)]


def run(mode: str, vertices: int) -> None:
    from sim_robot.cloth import ClothConfig
    from sim_robot.config import SceneConfig
    from sim_robot.grasp_execution import execute_grasp
    from sim_robot.grasp_settings import SlideGrasp
    from sim_robot.grasp_world import GraspWorld

    world = GraspWorld(SceneConfig(paint=None, cloth=ClothConfig(vertices=vertices)))
    side = world.config.cloth.side_m
    settings = execution_settings(mode)
    lifted = succeeded = 0
    walls, simulated = [], []
    for edge_deg, offset, off_deg in GRASPS:
        world.scene.place_flat(np.zeros(2), 0.0)
        normal = np.array([math.cos(math.radians(edge_deg)), math.sin(math.radians(edge_deg))])
        along = np.array([-normal[1], normal[0]])
        point = np.r_[normal * side / 2 + along * offset, 0.002]
        inward = -normal
        angle = math.radians(off_deg)
        direction = np.array([inward[0] * math.cos(angle) - inward[1] * math.sin(angle),
                              inward[0] * math.sin(angle) + inward[1] * math.cos(angle)])
        chosen_uv = world.surface_uv(point)[0]
        started = time.perf_counter()
        outcome = execute_grasp(world.scene, world.arm, SlideGrasp.toward(point, direction),
                                settings)
        walls.append(time.perf_counter() - started)
        simulated.append(outcome.simulated_s)
        pinched = held_points(outcome)
        uv = world.scene.vertex_uv
        verdict = judge(found=True, reachable=outcome.reached and outcome.status != "blocked",
                        stable=outcome.status != "unstable", lifted=outcome.held, task="edges",
                        side_m=side, pinched_pos=np.zeros((0, 2)) if pinched is None
                        else pinched.on(0).uv, pinched_neg=np.zeros((0, 2)) if pinched is None
                        else pinched.on(1).uv, chosen_uv=chosen_uv,
                        chosen_off_cloth_m=0.0, between_uv=uv[outcome.between],
                        status=outcome.status)
        lifted += outcome.held
        succeeded += verdict.success
        print(f"{mode:8s} edge {edge_deg:3d} deg, {offset * 100:+5.1f} cm, {off_deg:+3d} deg: "
              f"{outcome.status:9s} held by {outcome.mode:8s} {verdict.detail:40s} "
              f"{walls[-1]:5.1f} s wall, {simulated[-1]:.1f} s simulated", flush=True)
    print(f"{mode}: lifted {lifted}/{len(GRASPS)}, judged a success {succeeded}/{len(GRASPS)}; "
          f"{np.mean(walls):.1f} s wall per grasp (median {np.median(walls):.1f}), "
          f"{np.mean(simulated):.1f} s simulated", flush=True)
    world.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mode", choices=("friction", "attached", "both"), default="both")
    parser.add_argument("--vertices", type=int, default=13)
    args = parser.parse_args()
    for mode in ("attached", "friction") if args.mode == "both" else (args.mode,):
        run(mode, args.vertices)


if __name__ == "__main__":
    main()
