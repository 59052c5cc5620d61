"""MuJoCo's levers on the cost of eval-grasp's drop: one seeded drop per variant, timed by phase.

Each variant changes one setting of the evaluation's world (25 x 25 cloth by default) and
drops the same cloth; per tenth of the steps it prints the wall time a step took, the contacts,
the constraint rows and Newton's iterations, and then MuJoCo's own timer shares (mjData.timer)
over the hanging cloth and over the landed one::

    python bench/bench_sim_levers.py --variants sleep,no-sleep,elliptic,cg200,tol1e-5,plane

Variants: ``sleep`` (eval-grasp's default), ``no-sleep``, ``elliptic`` (elliptic friction
cones), ``cg200`` (CG at up to 200 iterations), ``tol1e-5`` (Newton's tolerance 1e-5), and
``plane`` (the table as a plane: one contact per vertex instead of the box's element contacts;
docs/grasp_evaluation.md says why it is not used).
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("OMP_NUM_THREADS", "1")

TIMERS = ("POSITION", "POS_COLLISION", "CONSTRAINT", "VELOCITY")


def drop(variant: str, seed: list[int], vertices: int) -> None:
    import mujoco
    import numpy as np

    import sim_robot.robot as robot_module
    from paintlabel.eval_grasp.config import EvalGraspConfig
    from sim_robot.grasp_world import GraspWorld

    config = EvalGraspConfig(segmenter="oracle", vertices=vertices, sleep=variant != "no-sleep")
    scene_config = config.scene_config()
    original_xml = robot_module.scene_xml  # what the world with the arm is built from
    if variant == "plane":  # the same top face at z = 0, as a plane
        def plane_xml(*args, **kwargs):
            return original_xml(*args, **kwargs).replace(
                'type="box"', 'type="plane"', 1).replace('pos="0 0 -0.05"', 'pos="0 0 0"', 1)
        robot_module.scene_xml = plane_xml
    try:
        world = GraspWorld(scene_config)
    finally:
        robot_module.scene_xml = original_xml
    if variant == "plane":
        assert world.scene.model.geom("table").type == 0  # mjGEOM_PLANE
    model, data = world.scene.model, world.scene.data
    if variant == "elliptic":
        model.opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    elif variant == "cg200":
        model.opt.solver, model.opt.iterations = mujoco.mjtSolver.mjSOL_CG, 200
    elif variant == "tol1e-5":
        model.opt.tolerance = 1e-5
    steps, marks = [], {}
    step = world.scene.step

    def timed_step() -> None:
        marks[len(steps)] = [data.timer[getattr(mujoco.mjtTimer, f"mjTIMER_{name}")].duration
                             for name in ("STEP", *TIMERS)]
        started = time.perf_counter()
        step()
        steps.append((time.perf_counter() - started, data.ncon, data.nefc,
                      int(data.solver_niter[0])))

    world.scene.step = timed_step
    started = time.perf_counter()
    result = world.drop(seed)
    wall = time.perf_counter() - started
    heights = world.scene.positions()[:, 2] * 1000
    print(f"{variant}: drop {wall:.1f} s wall for {len(steps)} steps (settled {result.settle_s:.2f}"
          f" s after the script, still: {result.at_rest}, asleep: {world.scene.asleep()}); heights "
          f"median {np.median(heights):.1f} mm, 90th percentile {np.percentile(heights, 90):.1f}"
          " mm", flush=True)
    table = np.array(steps)
    chunk = max(len(table) // 10, 1)
    for start in range(0, len(table), chunk):
        part = table[start:start + chunk]
        print(f"  steps {start:5d}-{start + len(part):5d}: {part[:, 0].mean() * 1000:5.1f} ms a "
              f"step, {part[:, 1].mean():6.0f} contacts, {part[:, 2].mean():6.0f} rows, "
              f"{part[:, 3].mean():5.1f} iterations", flush=True)
    # the hanging cloth (steps 345-690 of the script: held, few contacts) and the landed one
    for name, (a, b) in (("hanging", (345, 690)), ("landed", (1000, len(steps) - 1))):
        if a in marks and b in marks and b > a:
            span = [later - earlier for earlier, later in zip(marks[a], marks[b], strict=True)]
            shares = ", ".join(f"{timer.lower()} {share / max(span[0], 1e-12) * 100:.0f} %"
                               for timer, share in zip(TIMERS, span[1:], strict=True))
            print(f"  {name}: {span[0] / (b - a) * 1000:.1f} ms a step; {shares}", flush=True)
    world.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", default="sleep,no-sleep,elliptic,cg200,tol1e-5,plane")
    parser.add_argument("--seed", default="0,0,0", help="the drop's seed list (eval: seed, "
                                                        "trial, attempt)")
    parser.add_argument("--vertices", type=int, default=25)
    args = parser.parse_args()
    seed = [int(x) for x in args.seed.split(",")]
    for variant in args.variants.split(","):
        drop(variant, seed, args.vertices)


if __name__ == "__main__":
    main()
