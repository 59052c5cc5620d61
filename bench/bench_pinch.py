"""How reliably the sliding pinch lifts a flat cloth by its edge, and what a grasp costs.

The twenty hand-placed grasps of ``pinch_grasps.GRASPS`` at the edge of the flat cloth — all
four edges, 0 to 10 cm from an edge's middle, the slide 0 to 17 degrees off the edge's normal —
executed with exactly the settings ``paintlabel eval-grasp`` uses
(``EvalGraspConfig.execution_settings``: its ``[execution]`` table's defaults), judged by its
judge with its rule for a held cloth. Prints per grasp the status, the verdict and the
wall/simulated time, then the totals per mode. ``bench_pinch_perturb.py`` repeats each grasp
perturbed::

    python bench/bench_pinch.py                  # both modes, the evaluation's 17 x 17 cloth
    python bench/bench_pinch.py --mode friction --grasps 0-9
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402
from pinch_grasps import (  # noqa: E402
    GRASPS,
    grasp_indices,
    grasp_of,
    judged_facts,
    place,
    verdict_of,
)


def run(mode: str, vertices: int, indices: list[int]) -> None:
    from paintlabel.eval_grasp.config import EvalGraspConfig
    from sim_robot.cloth import ClothConfig
    from sim_robot.config import SceneConfig
    from sim_robot.grasp_execution import execute_grasp
    from sim_robot.grasp_world import GraspWorld

    world = GraspWorld(SceneConfig(paint=None, cloth=ClothConfig(vertices=vertices)))
    settings = EvalGraspConfig(pinch=mode).execution_settings()
    lifted = succeeded = 0
    walls, simulated = [], []
    for index in indices:
        edge_deg, offset, off_deg = GRASPS[index]
        place(world)
        grasp, chosen_uv = grasp_of(world, GRASPS[index])
        started = time.perf_counter()
        outcome = execute_grasp(world.scene, world.arm, grasp, settings)
        walls.append(time.perf_counter() - started)
        simulated.append(outcome.simulated_s)
        verdict = verdict_of(judged_facts(outcome, chosen_uv), vertices, world.scene.vertex_uv)
        lifted += outcome.held
        succeeded += verdict.success
        print(f"{mode:8s} #{index:2d} edge {edge_deg:3d} deg, {offset * 100:+5.1f} cm, "
              f"{off_deg:+3d} deg: {outcome.status:9s} held by {outcome.mode:8s} "
              f"{verdict.detail:40s} {walls[-1]:5.1f} s wall, {simulated[-1]:.1f} s simulated",
              flush=True)
    print(f"{mode}: lifted {lifted}/{len(indices)}, judged a success {succeeded}/{len(indices)}; "
          f"{np.mean(walls):.1f} s wall per grasp (median {np.median(walls):.1f}), "
          f"{np.mean(simulated):.1f} s simulated", flush=True)
    world.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mode", choices=("friction", "attached", "both"), default="both")
    parser.add_argument("--vertices", type=int, default=17)
    parser.add_argument("--grasps", default=f"0-{len(GRASPS) - 1}", help="e.g. 0-9,12")
    args = parser.parse_args()
    for mode in ("attached", "friction") if args.mode == "both" else (args.mode,):
        run(mode, args.vertices, grasp_indices(args.grasps))


if __name__ == "__main__":
    main()
