"""Does the simulated cloth's look converge with its mesh resolution? (issue 24, item 1)

The paper's drop exactly as ``paintlabel eval-grasp`` performs it (``GraspWorld.drop`` in the
evaluation's world, ``EvalGraspConfig(vertices=N).scene_config()``, the arm parked; drop *k*
is the evaluation's seed 0, trial 0, attempt *k*), at several vertices per side; after each
settled drop the measures of ``cloth_look.py``: coverage, the share under two or more sheets,
heights of the top surface and of the vertices, and where the depth baselines' candidate
pixels lie (the cloth seen through the simulated Kinect as the evaluation sees it). One JSON
line per finished drop, appended as it finishes; drops already in the file are skipped, so an
interrupted study continues where it stopped. Work is ordered seed by seed across the
resolutions, so a study cut short still compares them all::

    python bench/bench_cloth_convergence.py --selfcheck
    python bench/bench_cloth_convergence.py --resolutions 13,17,25,33 --drops 30 --workers 2
    python bench/bench_cloth_convergence.py --summary docs/eval/cloth-convergence.jsonl

The summary: mean ± std (n) per resolution and each mean's relative difference from the
finest resolution's, and the coarsest resolution at which every metric is within 10 % of it.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
DEFAULT_OUT = REPO / "docs" / "eval" / "cloth-convergence.jsonl"
RULE = 0.10  # issue 24: every metric within 10 % (relative) of the finest resolution's
_WORLDS: dict = {}


def shape_metrics() -> list[str]:
    return ["coverage", "layers2_share", *(f"{w}_p{p}_mm" for w in ("top", "vertex")
                                           for p in (50, 90, 99))]


def candidate_metrics() -> list[str]:
    from cloth_look import METHODS

    return [f"{m}.{k}" for m in METHODS for k in ("pixels", "border", "inside", "off")]


def one_drop(job: tuple[int, int]) -> dict:
    """The row of drop ``seed`` at ``vertices`` per side (in a worker: one world each)."""
    from cloth_look import METHODS, candidate_mask, candidates_where, look

    from paintlabel.eval_grasp.attempt import Unit, method_seed
    from paintlabel.eval_grasp.config import EvalGraspConfig
    from paintlabel.eval_grasp.observe import see
    from sim_robot.grasp_world import GraspWorld

    vertices, seed = job
    config = EvalGraspConfig(vertices=vertices)
    if vertices not in _WORLDS:
        _WORLDS[vertices] = GraspWorld(config.scene_config())
    world = _WORLDS[vertices]
    drop_seed = [config.seed, 0, seed]  # the evaluation's [seed, trial, attempt]
    started = time.perf_counter()
    drop = world.drop(drop_seed)
    row = {"vertices": vertices, "seed": seed, "drop_wall_s": round(time.perf_counter()
                                                                    - started, 2),
           "stable": drop.stable, "tries": drop.tries, "problems": list(drop.problems),
           # simulated seconds after the script until still (GraspWorld.drop, issue 24)
           "settle_s": round(drop.settle_s, 3), "at_rest": drop.at_rest}
    if not drop.stable:
        return row
    started = time.perf_counter()
    world.restore(drop.state)
    row.update(look(world.scene.positions(), world.elements, world.config.cloth.side_m))
    # how still the cloth lies when it is seen (the rows before issue 24's settle: 1.7 s
    # after the release)
    row["vertex_speed_max_m_s"] = round(float(np.abs(world.scene.velocities()).max()), 4)
    seen = see(world, [*drop_seed, 1], authors_view=config.authors_view)
    unit = Unit(0, seed)
    for name in METHODS:
        method = method_seed(config.seed, unit, name)
        observation = seen.for_method(name)  # the view the evaluation gives the method
        where = candidates_where(world, observation, candidate_mask(name, observation, method),
                                 method)
        row.update({f"{name}.{k}": v for k, v in where.items()})
    row["measure_wall_s"] = round(time.perf_counter() - started, 2)
    return row


def _init_worker() -> None:
    os.environ["LP_NUM_THREADS"] = "1"  # Mesa's software rasteriser: one thread a worker


def study(resolutions: list[int], drops: int, workers: int, out: Path) -> None:
    from tqdm import tqdm

    done = {(r["vertices"], r["seed"]) for r in read_rows(out)} if out.is_file() else set()
    jobs = [(n, seed) for seed in range(drops) for n in resolutions if (n, seed) not in done]
    print(f"{len(jobs)} drops to run ({len(done)} already in {out}), {workers} workers",
          flush=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    bar = tqdm(total=len(jobs), unit="drop")
    with out.open("a") as sink:
        if workers <= 1:
            _init_worker()
            results = map(one_drop, jobs)
            pool = None
        else:
            pool = multiprocessing.get_context("spawn").Pool(workers, _init_worker)
            results = pool.imap_unordered(one_drop, jobs)  # in order given, one at a time
        try:
            for row in results:
                sink.write(json.dumps(row) + "\n")
                sink.flush()
                bar.set_postfix_str(f"{row['vertices']}: seed {row['seed']} "
                                    f"{row['drop_wall_s']:.0f} s")
                bar.update()
        finally:
            if pool is not None:
                pool.terminate()
    bar.close()


def read_rows(path: Path) -> list[dict]:
    rows = []
    for line in path.read_text().splitlines():
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:  # a line cut off by a killed run
            continue
    return rows


def summarise(rows: list[dict]) -> str:
    """The table (markdown) and the rule's verdict."""
    resolutions = sorted({r["vertices"] for r in rows})
    settled = {n: [r for r in rows if r["vertices"] == n and r["stable"]] for n in resolutions}
    finest = resolutions[-1]
    metrics = shape_metrics() + candidate_metrics()

    def values(n: int, metric: str) -> np.ndarray:
        v = np.array([r.get(metric, math.nan) for r in settled[n]], float)
        return v[np.isfinite(v)]

    def mean(n: int, metric: str) -> float:
        v = values(n, metric)
        return float(v.mean()) if len(v) else math.nan

    head = " | ".join(f"{n}" for n in resolutions)
    lines = [f"| metric | {head} |", "|---|" + "---|" * len(resolutions)]
    walls = {n: [r["drop_wall_s"] for r in rows if r["vertices"] == n] for n in resolutions}
    lines.append("| drops (settled / run) | " + " | ".join(
        f"{len(settled[n])} / {len(walls[n])}" for n in resolutions) + " |")
    lines.append("| drop wall time, median (s) | " + " | ".join(
        f"{np.median(walls[n]):.1f}" for n in resolutions) + " |")
    from cloth_look import METHODS

    for name in METHODS:  # Canny finding no edge at all: that drop's shares are undefined
        lines.append(f"| {name}: drops without a candidate pixel | " + " | ".join(
            f"{sum(r.get(f'{name}.pixels') == 0 for r in settled[n])}" for n in resolutions)
            + " |")
    worst: dict[int, tuple[float, str]] = {}
    # the differences the drops can tell from noise: beyond 2 standard errors
    distinct: dict[int, list[str]] = {n: [] for n in resolutions}
    for metric in metrics:
        cells = []
        reference = mean(finest, metric)
        for n in resolutions:
            v = values(n, metric)
            if not len(v):
                cells.append("–")
                continue
            sd = float(v.std(ddof=1)) if len(v) > 1 else math.nan
            text = f"{v.mean():.3g} ± {sd:.2g} ({len(v)})"
            if n != finest and reference and np.isfinite(reference):
                # the relative difference and its standard error (both means' spreads)
                rel = (v.mean() - reference) / abs(reference)
                ref = values(finest, metric)
                se = math.sqrt(np.var(v, ddof=1) / len(v) + np.var(ref, ddof=1) / len(ref)) \
                    / abs(reference) if len(v) > 1 and len(ref) > 1 else math.nan
                text += f", {rel * 100:+.0f} ± {se * 100:.0f} %"
                if np.isfinite(se) and abs(rel) > 2 * se:
                    distinct[n].append(f"{metric} {rel * 100:+.0f} %")
                if abs(rel) > worst.get(n, (-1.0, ""))[0]:
                    worst[n] = (abs(rel), metric)
            cells.append(text)
        lines.append(f"| {metric} | " + " | ".join(cells) + " |")
    verdict = [f"finest resolution measured: {finest}"]
    for n in resolutions[:-1]:
        if n in worst:
            verdict.append(f"{n}: largest relative difference {worst[n][0] * 100:.0f} % "
                           f"({worst[n][1]})")
    passing = [n for n in resolutions[:-1] if n in worst and worst[n][0] <= RULE]
    # the coarsest at which every metric is within the rule (and so is every finer one)
    chosen = None
    for n in resolutions[:-1]:
        if all(m in passing for m in resolutions[:-1] if m >= n):
            chosen = n
            break
    verdict.append(f"rule (every metric within {RULE * 100:.0f} % of {finest}): "
                   + (f"{chosen}" if chosen else "no coarser resolution qualifies"))
    for n in resolutions[:-1]:
        verdict.append(f"{n}: differs from {finest} beyond 2 standard errors in "
                       + (", ".join(distinct[n]) if distinct[n] else "no metric"))
    return "\n".join(lines) + "\n\n" + "\n".join(verdict)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--resolutions", default="13,17,25,33",
                        help="vertices per side, comma-separated (5..41)")
    parser.add_argument("--drops", type=int, default=30, help="seeds 0..drops-1 each")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="JSONL, appended")
    parser.add_argument("--summary", type=Path, metavar="FILE.jsonl",
                        help="print the table from saved rows and exit")
    parser.add_argument("--selfcheck", action="store_true",
                        help="the metrics on cases with known answers, then exit")
    args = parser.parse_args()
    if args.selfcheck:
        from cloth_look import selfcheck

        failures = selfcheck()
        print("selfcheck:", "passed" if not failures else f"FAILED: {', '.join(failures)}")
        sys.exit(1 if failures else 0)
    if args.summary is not None:
        print(summarise(read_rows(args.summary)))
        return
    resolutions = [int(x) for x in args.resolutions.split(",")]
    study(resolutions, args.drops, args.workers, args.out)
    print(summarise(read_rows(args.out)))


if __name__ == "__main__":
    main()
