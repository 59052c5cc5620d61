"""Does a pinch's outcome hold under perturbations as small as another CPU's rounding, or a
millimetre of aim? Each hand-placed edge grasp of ``pinch_grasps.GRASPS`` (the flat cloth, the
evaluation's execution settings and judge) is run as placed, then again with one change each:
the cloth's start state moved by 1e-9 m noise, the grasp point 1 mm in / out and 1 mm along
the edge either way, the slide turned +-2 degrees, every friction coefficient +-5 %. Prints,
per grasp, the outcome as placed (success, cause, detail) and how many of the perturbed runs
gave another (success, cause); then the totals. Writes the rows as JSON with ``--json``::

    python bench/bench_pinch_perturb.py --mode attached --workers 2
    python bench/bench_pinch_perturb.py --mode friction --grasps 0-9
    python bench/bench_pinch_perturb.py --rejudge rows.json   # judge saved rows again
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import asdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
from pinch_grasps import (  # noqa: E402
    GRASPS,
    Aim,
    grasp_indices,
    grasp_of,
    judged_facts,
    place,
    verdict_of,
)

PERTURBATIONS = {
    "as placed": Aim(),
    "state 1e-9 m": Aim(state_noise_m=1e-9, noise_seed=1),
    "point +1 mm in": Aim(inward_m=0.001),
    "point -1 mm in": Aim(inward_m=-0.001),
    "point +1 mm along": Aim(along_m=0.001),
    "point -1 mm along": Aim(along_m=-0.001),
    "yaw +2 deg": Aim(yaw_deg=2.0),
    "yaw -2 deg": Aim(yaw_deg=-2.0),
    "friction +5 %": Aim(friction_scale=1.05),
    "friction -5 %": Aim(friction_scale=0.95),
}

_WORLD = None


def _world(vertices: int):
    global _WORLD
    if _WORLD is None:
        from sim_robot.cloth import ClothConfig
        from sim_robot.config import SceneConfig
        from sim_robot.grasp_world import GraspWorld

        _WORLD = GraspWorld(SceneConfig(paint=None, cloth=ClothConfig(vertices=vertices)))
    return _WORLD


def run_one(job: tuple[str, int, int, str]) -> dict:
    from paintlabel.eval_grasp.config import EvalGraspConfig
    from sim_robot.grasp_execution import execute_grasp

    mode, vertices, index, name = job
    world, aim = _world(vertices), PERTURBATIONS[name]
    place(world, aim)
    grasp, chosen_uv = grasp_of(world, GRASPS[index], aim)
    started = time.perf_counter()
    outcome = execute_grasp(world.scene, world.arm, grasp,
                            EvalGraspConfig(pinch=mode).execution_settings())
    facts = judged_facts(outcome, chosen_uv)
    verdict = verdict_of(facts, vertices, world.scene.vertex_uv)
    # what the judge read is saved with the row, to judge again offline (--rejudge)
    facts.update(pinched_uv=np.round(facts["pinched_uv"], 9).tolist(),
                 pinched_local=np.round(facts["pinched_local"], 9).tolist())
    return {"mode": mode, "grasp": index, "perturbation": name, "aim": asdict(aim),
            "held_by": outcome.held_by, "success": verdict.success, "cause": verdict.cause,
            "detail": verdict.detail, "opening_mm": round(outcome.opening_m * 1000, 3),
            "wall_s": round(time.perf_counter() - started, 2),
            "simulated_s": round(outcome.simulated_s, 3), **facts}


def report(rows: list[dict]) -> dict:
    """Per grasp and in total: outcome as placed, perturbed runs whose outcome changed."""
    summary = {"grasps": 0, "succeeded": 0, "kept_every": 0, "runs": 0, "changed": 0}
    for mode in sorted({r["mode"] for r in rows}):
        for index in sorted({r["grasp"] for r in rows if r["mode"] == mode}):
            mine = [r for r in rows if r["mode"] == mode and r["grasp"] == index]
            base = next(r for r in mine if r["perturbation"] == "as placed")
            others = [r for r in mine if r is not base]
            changed = [r for r in others
                       if (r["success"], r["cause"]) != (base["success"], base["cause"])]
            summary["grasps"] += 1
            summary["succeeded"] += base["success"]
            summary["kept_every"] += not changed
            summary["runs"] += len(others)
            summary["changed"] += len(changed)
            edge, offset, off = GRASPS[index]
            flips = ", ".join(f"{r['perturbation']}: {r['cause'] or 'success'}"
                              for r in changed)
            print(f"{mode:8s} #{index:2d} edge {edge:3d} deg {offset * 100:+5.1f} cm "
                  f"{off:+3d} deg  {'success' if base['success'] else base['cause']:12s} "
                  f"{base['detail'][:38]:38s} changed {len(changed)}/{len(others)}"
                  f"{'  (' + flips + ')' if flips else ''}")
    print(f"grasps {summary['grasps']}: {summary['succeeded']} succeeded as placed; "
          f"{summary['kept_every']} kept their outcome under every perturbation; "
          f"{summary['changed']} of {summary['runs']} perturbed runs changed outcome")
    walls = sorted(r["wall_s"] for r in rows)
    print(f"wall per grasp: median {walls[len(walls) // 2]:.1f} s, max {walls[-1]:.1f} s")
    return summary


def rejudge(rows: list[dict], vertices: int) -> list[dict]:
    """The rows judged again by the current judge from what they saved (no simulation)."""
    for row in rows:
        facts = {"found": True, "task": "edges", "chosen_off_cloth_m": 0.0, "problem": None,
                 **row}
        verdict = verdict_of(facts, vertices)
        row.update(success=verdict.success, cause=verdict.cause, detail=verdict.detail)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mode", choices=("friction", "attached", "both"), default="attached")
    parser.add_argument("--vertices", type=int, default=17)
    parser.add_argument("--grasps", default=f"0-{len(GRASPS) - 1}")
    parser.add_argument("--perturbations", default=",".join(PERTURBATIONS),
                        help="comma-separated names (as placed is always run)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", type=Path, help="write every run's row here")
    parser.add_argument("--rejudge", type=Path, metavar="JSON",
                        help="judge a --json file's rows again (after a change of the judge)")
    args = parser.parse_args()
    if args.rejudge:
        saved = json.loads(args.rejudge.read_text())
        report(rejudge(saved["rows"], args.vertices))
        return
    names = ["as placed"] + [n for n in args.perturbations.split(",")
                             if n in PERTURBATIONS and n != "as placed"]
    modes = ("attached", "friction") if args.mode == "both" else (args.mode,)
    jobs = [(mode, args.vertices, i, name) for mode in modes
            for i in grasp_indices(args.grasps) for name in names]
    import mujoco
    import numpy

    from paintlabel.provenance import cpu_model

    print(f"MuJoCo {mujoco.__version__}, numpy {numpy.__version__}, {cpu_model()}, "
          f"{len(jobs)} runs on {args.workers} workers", flush=True)
    if args.workers > 1:
        import multiprocessing

        with multiprocessing.get_context("forkserver").Pool(args.workers) as pool:
            rows = []
            for row in pool.imap_unordered(run_one, jobs):
                rows.append(row)
                print(f"  {row['mode']} #{row['grasp']} {row['perturbation']}: "
                      f"{row['cause'] or 'success'} ({row['detail']}) {row['wall_s']} s",
                      flush=True)
    else:
        rows = [run_one(job) for job in jobs]
    rows.sort(key=lambda r: (r["mode"], r["grasp"], names.index(r["perturbation"])))
    summary = report(rows)
    if args.json:
        from paintlabel.provenance import machine_facts

        args.json.write_text(json.dumps({"machine": machine_facts(), "summary": summary,
                                         "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
