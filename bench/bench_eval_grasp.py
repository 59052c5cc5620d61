"""What a grasp attempt costs, and the evaluation tables' figures.

``one``: one dropped cloth and its methods' grasps in this process (one core), each grasp
timed by phase (wall and simulated seconds)::

    python bench/bench_eval_grasp.py one --method ours,canny-depth --attempts 2 [--no-sleep]

``summary OUT...``: per eval-grasp output folder, the success per method and the wall time per
attempt from its ``attempts.parquet`` (the drop shared by a cloth's methods counted once per
cloth)::

    python bench/bench_eval_grasp.py summary datasets/sim/eval/oracle-edges

``rejudge OUT...``: judge an evaluation again from its rows' facts (nothing is simulated), then
summarize it.

``compare A B``: two evaluations of the same cloths (the same seed and settings; B e.g. run
with ``PAINTLABEL_SIM_PERTURB_M=1e-9``, or on another machine): how many outcomes (success,
cause) differ, and which, beside the chosen pixels that differ::

    PAINTLABEL_SIM_PERTURB_M=1e-9 paintlabel eval-grasp ... --out B
    python bench/bench_eval_grasp.py compare A B

and, per method both ran, the paired count on those cloths (both / only A / only B /
neither) with the exact McNemar p — e.g. A the oracle's table and B the shipped model's.
"""

from __future__ import annotations

import argparse
import os
import time
from collections import Counter, defaultdict
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")


def one(args) -> None:
    from paintlabel.eval_grasp.attempt import AttemptRunner, Unit
    from paintlabel.eval_grasp.config import EvalGraspConfig

    os.environ.setdefault("OMP_NUM_THREADS", "1")
    config = EvalGraspConfig(segmenter=args.segmenter, methods=args.method, pinch=args.pinch,
                             vertices=args.vertices, task=args.task, sleep=args.sleep)
    started = time.perf_counter()
    runner = AttemptRunner(config)
    built = time.perf_counter() - started
    for attempt in range(args.first, args.first + args.attempts):
        phases = _PhaseClock()
        started = time.perf_counter()
        rows = runner.run(Unit(0, attempt), phases)
        total = time.perf_counter() - started
        if args.timers:  # MuJoCo's own timers over this attempt's drop and grasps
            print(_timer_shares(runner.world.scene.data), flush=True)
        print(f"attempt {attempt}: {total:.1f} s wall, drop and view "
              f"{rows[0]['drop_wall_s']:.1f} s (world built in {built:.1f} s)", flush=True)
        for row in rows:
            print(f"  {row['method']:27s} selection {row['select_wall_s']:.2f} s + execution "
                  f"{row['execute_wall_s']:.1f} s ({row['simulated_s']:.1f} s simulated); "
                  f"{row['status']}, {'success' if row['success'] else row['cause']}", flush=True)
            if row["method"] in phases.by_method:
                print("    " + phases.line(row["method"]), flush=True)
    runner.close()


class _PhaseClock:
    """A logger for AttemptRunner.run that only times each grasp's phases (wall and simulated
    seconds), from execute_grasp's observer calls every 0.1 simulated seconds."""

    def __init__(self):
        self.by_method: dict[str, dict[str, list[float]]] = {}

    def observer(self, method: str, world):
        phases = self.by_method.setdefault(method, {})
        last = [time.perf_counter(), 0.0]

        def observe(phase: str, simulated_s: float) -> None:
            now = time.perf_counter()
            wall, simulated = phases.setdefault(phase, [0.0, 0.0]), simulated_s - last[1]
            wall[0] += now - last[0]
            wall[1] += simulated
            last[:] = [now, simulated_s]
        return observe

    def seen(self, seen, maps) -> None:
        pass

    def outcome(self, method, grasp, row) -> None:
        pass

    def line(self, method: str) -> str:
        return ", ".join(f"{phase} {wall:.1f} s for {simulated:.1f} s"
                         for phase, (wall, simulated) in self.by_method[method].items())


def _timer_shares(data) -> str:
    """Where a simulation step's time went (mjData.timer since the drop's reset)."""
    import mujoco

    step = data.timer[mujoco.mjtTimer.mjTIMER_STEP]
    parts = [f"{step.duration / max(step.number, 1) * 1000:.1f} ms a step over {step.number}"]
    for name in ("CONSTRAINT", "POS_COLLISION", "POSITION", "VELOCITY"):
        timer = data.timer[getattr(mujoco.mjtTimer, f"mjTIMER_{name}")]
        parts.append(f"{name.lower()} {timer.duration / max(step.duration, 1e-12) * 100:.1f} %")
    return "  timers: " + ", ".join(parts)


def summary(args) -> None:
    import numpy as np
    import pyarrow.parquet as pq

    for out in args.outs:
        rows = pq.read_table(Path(out) / "attempts.parquet").to_pylist()
        by_method = defaultdict(list)
        for row in rows:
            by_method[row["method"]].append(row)
        cloths = {(row["trial"], row["attempt"]): row["drop_wall_s"] for row in rows}
        per_attempt = (sum(row["select_wall_s"] + row["execute_wall_s"] for row in rows)
                       + sum(cloths.values())) / len(rows)
        print(f"{out}: {len(rows)} attempts on {len(cloths)} cloths; {per_attempt:.1f} s wall "
              f"per attempt (drop and view {np.mean(list(cloths.values())):.1f} s per cloth, "
              f"execution {np.mean([r['execute_wall_s'] for r in rows]):.1f} s, "
              f"{np.mean([r['simulated_s'] for r in rows]):.1f} s simulated)")
        for method, mine in by_method.items():
            trials = sorted({row["trial"] for row in mine})
            rates = [np.mean([row["success"] for row in mine if row["trial"] == t])
                     for t in trials]
            causes = Counter(row["cause"] for row in mine if row["cause"])
            # how often the chosen point was on the real border / a corner (in UV): the
            # detection's precision, apart from what the arm then made of it
            band = 0.02 if mine[0]["task"] == "edges" else 0.05
            found = [row for row in mine if row["found"]]
            on = sum(row["chosen_m"] is not None and row["chosen_m"] <= band for row in found)
            off = sum(row["chosen_m"] is None for row in found)  # on the table beside it
            print(f"  {method:28s} {np.mean(rates):.2f} ± {np.std(rates):.2f} "
                  f"({sum(r['success'] for r in mine)}/{len(mine)}); chosen point on the "
                  f"feature {on}/{len(found)} (off the cloth {off}); {dict(causes)}")
        from paintlabel.eval_grasp.paired import paired_comparisons
        from paintlabel.eval_grasp.results import format_p

        for c in paired_comparisons(rows):  # ours against each, on the same cloths
            print(f"  ours vs {c.method:20s} on {c.cloths} cloths: only ours {c.only_reference}"
                  f", only {c.method} {c.only_method}, exact McNemar p = {format_p(c.p_value)}")


def rejudge(args) -> None:
    from paintlabel.eval_grasp.stage import rejudge as run

    for out in args.outs:
        rows = run(Path(out))
        print(f"{out}: {len(rows)} attempts judged again")
    summary(args)


def compare(args) -> None:
    import pyarrow.parquet as pq

    def keyed(out):
        rows = pq.read_table(Path(out) / "attempts.parquet").to_pylist()
        return {(row["trial"], row["attempt"], row["method"]): row for row in rows}

    a, b = keyed(args.a), keyed(args.b)
    shared = sorted(set(a) & set(b))
    pixels = sum((a[k]["u"], a[k]["v"]) != (b[k]["u"], b[k]["v"]) for k in shared)
    flips = [k for k in shared if (a[k]["success"], a[k]["cause"]) != (b[k]["success"],
                                                                       b[k]["cause"])]
    for trial, attempt, method in flips:
        x, y = a[(trial, attempt, method)], b[(trial, attempt, method)]
        print(f"  trial {trial} attempt {attempt} {method:26s} {x['cause'] or 'success':12s} "
              f"({x['detail']}) -> {y['cause'] or 'success'} ({y['detail']})")
    for name, rows in (("A", a), ("B", b)):
        done = [rows[k] for k in shared]
        print(f"{name}: {sum(r['success'] for r in done)}/{len(done)} successes")
    print(f"{len(flips)} of {len(shared)} outcomes differ; {pixels} chosen pixels differ")
    # the same cloths seen by two segmenters (A: --segmenter oracle, B: shipped): paired
    from paintlabel.eval_grasp.paired import exact_mcnemar

    for method in sorted({k[2] for k in shared}):
        keys = [k for k in shared if k[2] == method]
        won = [(a[k]["success"], b[k]["success"]) for k in keys]
        only_a = sum(x and not y for x, y in won)
        only_b = sum(y and not x for x, y in won)
        print(f"{method}: both {sum(x and y for x, y in won)}, only A {only_a}, only B "
              f"{only_b}, neither {sum(not x and not y for x, y in won)}; exact McNemar "
              f"p = {exact_mcnemar(only_a, only_b):.2g}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    single = commands.add_parser("one")
    single.add_argument("--method", default="ours")
    single.add_argument("--segmenter", default="oracle")
    single.add_argument("--pinch", default="attached", choices=("attached", "friction"))
    single.add_argument("--task", default="edges", choices=("edges", "corners"))
    from paintlabel.eval_grasp.config import EvalGraspConfig

    single.add_argument("--vertices", type=int, default=EvalGraspConfig().vertices,
                        help="default: eval-grasp's")
    single.add_argument("--attempts", type=int, default=1)
    single.add_argument("--first", type=int, default=0, help="the first attempt's index")
    single.add_argument("--no-sleep", dest="sleep", action="store_false",
                        help="step the resting cloth too (eval-grasp --no-sleep)")
    single.add_argument("--timers", action="store_true",
                        help="also print where a simulation step's time went")
    single.set_defaults(run=one)
    table = commands.add_parser("summary")
    table.add_argument("outs", nargs="+")
    table.set_defaults(run=summary)
    again = commands.add_parser("rejudge", help="judge OUT's attempts again from their facts")
    again.add_argument("outs", nargs="+")
    again.set_defaults(run=rejudge)
    pair = commands.add_parser("compare", help="outcomes that differ between two evaluations")
    pair.add_argument("a")
    pair.add_argument("b")
    pair.set_defaults(run=compare)
    args = parser.parse_args()
    args.run(args)


if __name__ == "__main__":
    main()
