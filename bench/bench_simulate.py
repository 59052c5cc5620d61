"""Benchmark ``paintlabel simulate`` (issue 3's figures).

    python bench/bench_simulate.py [--seconds 20] [--drops 50]

1. captures/s written at the default settings (5 fps, 13 x 13 cloth, paper paint), the
   process pinned to one core (Mesa's llvmpipe rasteriser limited to one thread too), and
   with ``--workers 2`` on two cores;
2. how crumpled the paper's drop protocol leaves the cloth, over ``--drops`` drops: the
   area the cloth covers on the table / its flat area, the area covered by two or more
   layers (folds and overlapping edges) / flat area, and its height range.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

CHILD = r"""
import json, os, sys
os.sched_setaffinity(0, {int(c) for c in sys.argv[1].split(",")})
from paintlabel.simulate import SimulateConfig, simulate
summary = simulate(SimulateConfig(out=sys.argv[2], seconds=float(sys.argv[3]),
                                  workers=int(sys.argv[4]), overwrite=True, progress=False))
print(json.dumps({"captures": summary.captures, "seconds": summary.seconds,
                  "discarded": summary.discarded}))
"""


def throughput(seconds: float, cpus: str, workers: int, out: Path) -> dict:
    env = dict(os.environ, LP_NUM_THREADS=str(len(cpus.split(","))))
    result = subprocess.run([sys.executable, "-c", CHILD, cpus, str(out), str(seconds),
                             str(workers)], capture_output=True, text=True, check=True, env=env)
    return json.loads(result.stdout.strip().splitlines()[-1])


def coverage(vertices: np.ndarray, triangles: np.ndarray, side: float) -> tuple[float, float]:
    """(covered area, area under >= 2 layers) / flat area, rasterised top-down at 1 mm.

    Layers are counted with every triangle shrunk by 8 % about its centre, so that
    neighbouring triangles, which share an edge, never count as two layers."""
    import cv2

    scale = 1000.0
    origin = vertices[:, :2].min(axis=0) - 0.01
    size = np.ceil((vertices[:, :2].max(axis=0) - origin + 0.02) * scale).astype(int)
    union = np.zeros((size[1], size[0]), np.uint8)
    layers = np.zeros_like(union)
    for triangle in triangles:
        corners = (vertices[triangle, :2] - origin) * scale
        cv2.fillConvexPoly(union, np.round(corners).astype(np.int32), 1)
        shrunk = corners.mean(axis=0) + (corners - corners.mean(axis=0)) * 0.92
        single = np.zeros_like(union)
        cv2.fillConvexPoly(single, np.round(shrunk).astype(np.int32), 1)
        layers += single
    flat = side * side * scale * scale
    return float(union.sum() / flat), float((layers > 1).sum() / flat)


def drop_statistics(drops: int) -> dict:
    from sim_robot.episodes import EpisodePlanner, run_episode
    from sim_robot.scene import ClothScene, SceneConfig

    scene = ClothScene(SceneConfig())
    model = scene.model
    triangles = model.flex_elem[: model.flex_elemnum[0] * 3].reshape(-1, 3)
    rng = np.random.default_rng(2026)
    covered, doubled, heights = [], [], []
    side = scene.config.cloth.side_m
    for _ in range(drops):
        scene.place_flat(rng.uniform(-0.05, 0.05, 2), float(rng.uniform(0, np.pi)))
        episode = EpisodePlanner(scene, rng).plan("drop")
        frames, problem = run_episode(scene, episode, 25, 0, 0, 10_000)
        if problem is not None:
            continue
        final = frames[-1].vertices
        area, overlap = coverage(final, triangles, side)
        covered.append(area)
        doubled.append(overlap)
        heights.append(float(final[:, 2].max() - final[:, 2].min()))
    return {"drops": len(covered), "covered": covered, "doubled": doubled, "height": heights}


def describe(values: list[float], unit: str = "") -> str:
    q = np.quantile(values, [0.1, 0.5, 0.9])
    return (f"median {q[1]:.2f}{unit} (10-90%: {q[0]:.2f}-{q[2]:.2f}{unit}), "
            f"mean {statistics.mean(values):.2f}{unit}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--drops", type=int, default=50)
    args = parser.parse_args()
    cores = sorted(os.sched_getaffinity(0))
    with tempfile.TemporaryDirectory(prefix="paintlabel-bench-") as tmp:
        out = Path(tmp) / "sim.mkv"
        one = throughput(args.seconds, str(cores[0]), 1, out)
        rate_one = one["captures"] / one["seconds"]
        print(f"   1 worker, 1 core: {rate_one:.2f} captures/s ({one['captures']} captures, "
              f"{one['discarded']} episodes discarded)", flush=True)
        if len(cores) > 1:
            two = throughput(args.seconds, ",".join(map(str, cores[:2])), 2, out)
            rate_two = two["captures"] / two["seconds"]
            print(f" 2 workers, 2 cores: {rate_two:.2f} captures/s (x{rate_two / rate_one:.2f})",
                  flush=True)
    if args.drops <= 0:
        return
    stats = drop_statistics(args.drops)
    print(f"drops simulated: {stats['drops']} of {args.drops}")
    print(f"  covered area / flat area: {describe(stats['covered'])}")
    print(f"  area under 2+ layers / flat area: {describe(stats['doubled'])}")
    print(f"  height range: {describe([h * 100 for h in stats['height']], ' cm')}")


if __name__ == "__main__":
    main()
