"""Benchmark grasp selection (issue 5's figures).

    python bench/bench_grasp.py [--work DIR] [--seed 7] [--captures 12] [--shapes-only]

First, on synthetic edge shapes (tests/grasp/shapes.py, 640 x 576 masks, three seeds each):
the median time of ``select_grasp`` on one pinned core (OpenCV on one thread too) — a long
thin band (a star-shaped cloth of radius 120-230 px with 4 px outer and inner bands, about
5 000 outer pixels), 2 px and 1 px edges of the same cloth, 40 small pieces with 3 px bands,
a dense 8 px band, and a larger clutter of 45 pieces. Then (skipped with --shapes-only), on
captures of a simulated recording whose ground-truth outer edge has about 5 000 pixels: the
same timing, against a straightforward reference written here the way the authors' code
works — a k-d tree (scikit-learn's, as theirs) with one k = 100 query per outer-edge pixel,
and one nearest inner-edge query per pixel — and whether both give the same uncertainty at
every pixel up to distance ties; then the time of every baseline on the same captures.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np
import pyarrow.parquet as pq

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import REPO, simulated_recording  # noqa: E402

K = 100


def truth_masks(truth_path: Path, target: int, count: int):
    """(capture_index, corner, outer, inner) of the captures whose outer edge (overlap
    removed) is nearest ``target`` pixels."""
    rows = pq.read_table(truth_path, columns=["capture_index", "mask"]).to_pylist()
    masks = []
    for row in rows:
        mask = cv2.imdecode(np.frombuffer(row["mask"]["bytes"], np.uint8),
                            cv2.IMREAD_COLOR)[:, :, ::-1] > 0
        masks.append((row["capture_index"], mask[:, :, 0], mask[:, :, 1], mask[:, :, 2]))
    masks.sort(key=lambda m: abs(int((m[2] & ~m[3]).sum()) - target))
    return masks[:count]


def reference_selection(outer: np.ndarray, inner: np.ndarray, k: int = K):
    """The authors' way, exact: k-d trees, one query per pixel, numpy's covariance. The
    k-d tree orders equally distant neighbours as it likes, so the k nearest may differ from
    paintlabel's row-major choice where the k-th and (k+1)-th are equally far."""
    from sklearn.neighbors import KDTree

    both = outer & inner
    outer, inner = outer & ~both, inner & ~both
    rows, cols = np.nonzero(outer)
    points = np.stack([rows, cols], axis=1)
    inner_points = np.stack(np.nonzero(inner), axis=1)
    inner_tree = KDTree(inner_points, leaf_size=2)
    directions = np.zeros((rows.size, 2))
    for i in range(rows.size):
        # the nearest inner pixel; among equally near ones the first in row-major order
        # (the rule paintlabel documents), so directions are comparable
        distance, index = inner_tree.query(points[i:i + 1], k=16)
        near = index[0][distance[0] == distance[0, 0]]
        q = min(map(tuple, inner_points[near]))
        v = np.array([q[1] - cols[i], q[0] - rows[i]], float)
        directions[i] = v / np.linalg.norm(v)
    tree = KDTree(points, leaf_size=2)
    uncertainty = np.zeros(rows.size)
    for i in range(rows.size):
        _, index = tree.query(points[i:i + 1], k=k)
        uncertainty[i] = np.trace(np.cov(directions[index[0]].T, ddof=1))
    best = int(np.argmin(uncertainty))
    return rows, cols, uncertainty, (rows[best], cols[best])


def median_ms(outer, inner, repeat: int) -> float:
    """Median wall time of select_grasp (after one warm-up call), in milliseconds."""
    from paintlabel.grasp import select_grasp

    select_grasp(outer, inner)
    times = []
    for _ in range(repeat):
        started = time.perf_counter()
        select_grasp(outer, inner)
        times.append(time.perf_counter() - started)
    return 1e3 * statistics.median(times)


def shapes_section(repeat: int, seeds: int = 3) -> None:
    """select_grasp on the synthetic shapes: the median over seeds of each one's median."""
    from tests.grasp.shapes import LARGE_SHAPES, SHAPES

    print(f"synthetic shapes (640 x 576, k = {K}; median of {seeds} seeds x {repeat} runs, "
          "one core):")
    for name, make in {**SHAPES, **LARGE_SHAPES}.items():
        times, sizes = [], []
        for seed in range(seeds):
            outer, inner = make(seed)
            sizes.append(int((outer & ~inner).sum()))
            times.append(median_ms(outer, inner, repeat))
        each = ", ".join(f"{t:.2f}" for t in times)
        print(f"  {name:26s} {statistics.median(times):7.2f} ms  (seeds {each}; outer-edge "
              f"pixels {min(sizes)}-{max(sizes)})", flush=True)


def tied(rows, cols, i, k=K):
    d = np.sort((rows - rows[i]) ** 2 + (cols - cols[i]) ** 2)
    return d.size > k and d[k - 1] == d[k]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "bench_label")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--captures", type=int, default=12)
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--shapes-only", action="store_true",
                        help="time the synthetic shapes only (no simulated recording)")
    args = parser.parse_args()
    sys.path.insert(0, str(REPO))
    os.sched_setaffinity(0, {0})
    cv2.setNumThreads(1)
    shapes_section(args.repeat)
    if args.shapes_only:
        return
    from paintlabel.grasp import select_grasp

    frames, truth = simulated_recording(args.work, args.seed, args.seconds)
    chosen = truth_masks(truth, 5000, args.captures)
    sizes = [int((o & ~i).sum()) for _, _, o, i in chosen]
    print(f"{len(chosen)} captures, outer-edge pixels {min(sizes)}-{max(sizes)} "
          f"(median {statistics.median(sizes):.0f}); k = {K}")

    try:  # the k-d-tree reference needs scikit-learn (the bench extra)
        import sklearn  # noqa: F401
        with_reference = True
    except ImportError:
        with_reference = False
    ours_ms, reference_ms, agreement, same_pixel = [], [], [], 0
    for _, _, outer, inner in chosen:
        ours_ms.append(median_ms(outer, inner, args.repeat))
        if not with_reference:
            continue
        grasp = select_grasp(outer, inner)
        started = time.perf_counter()
        rows, cols, uncertainty, best = reference_selection(outer, inner)
        reference_ms.append(1e3 * (time.perf_counter() - started))
        ours_u = grasp.extra["directions"].uncertainty
        equal = np.abs(ours_u - uncertainty) < 1e-9
        explained = all(tied(rows, cols, i) for i in np.flatnonzero(~equal)[:200])
        agreement.append((equal.mean(), explained))
        ours_best = grasp.extra["directions"].uncertainty.min()
        same_pixel += (grasp.v, grasp.u) == tuple(best) or abs(
            uncertainty.min() - ours_best) < 1e-9
    print(f"select_grasp (ours): median {statistics.median(ours_ms):.2f} ms "
          f"(per capture {min(ours_ms):.2f}-{max(ours_ms):.2f} ms) on one core")
    if not with_reference:
        print("reference skipped: scikit-learn is not installed (pip install -e .[bench])")
    else:
        print_reference(reference_ms, ours_ms, agreement, same_pixel, len(chosen))
    baselines(frames, chosen)


def print_reference(reference_ms, ours_ms, agreement, same_pixel, captures) -> None:
    print(f"reference (k-d tree, one query per pixel): median "
          f"{statistics.median(reference_ms):.0f} ms -> "
          f"x{statistics.median(reference_ms) / statistics.median(ours_ms):.0f} faster")
    print(f"uncertainty equal to 1e-9 on {100 * min(a for a, _ in agreement):.2f}-"
          f"{100 * max(a for a, _ in agreement):.2f} % of pixels; every difference at a "
          f"k-th-neighbour distance tie: {all(e for _, e in agreement)}; same grasp (or an "
          f"equally certain one) on {same_pixel}/{captures} captures")


def baselines(frames, chosen) -> None:
    """Every baseline on the same captures (depth and color as the label stage makes them)."""
    import paintlabel.grasp as grasp_lib
    from paintlabel.grasp import METHODS, run_method
    from paintlabel.grasp.dataset import camera_of
    from paintlabel.label.capture import RecordingFacts, label_capture
    from paintlabel.label.paint_file import load_paint
    from schemas.frames import frames_shards
    from schemas.parquet import iter_rows

    shards, meta = frames_shards(frames)
    facts = RecordingFacts(meta["recording"], meta["calibration"], meta["depth_mode"],
                           meta["color_mode"], load_paint("sim"))
    camera = camera_of({"recordings": {meta["recording"]: {
        "calibration": meta["calibration"], "depth_mode": meta["depth_mode"],
        "color_mode": meta["color_mode"]}}}, meta["recording"])
    wanted = {index: (corner, outer, inner) for index, corner, outer, inner in chosen}
    observations = []
    for row in iter_rows(shards):
        if row["capture_index"] in wanted:
            labelled = label_capture(row, facts, keep_images=True)
            corner, outer, inner = wanted[row["capture_index"]]
            observations.append(grasp_lib.Observation(
                depth_mm=labelled.images["depth"], color=labelled.images["color"],
                corner=corner, outer=outer, inner=inner, camera=camera))
    print("baselines (median ms per capture, one core):")
    for name, method in METHODS.items():
        task = method.tasks[0]
        times, found = [], 0
        for observation in observations:
            started = time.perf_counter()
            grasp = run_method(name, observation, task=task, seed=0)
            times.append(time.perf_counter() - started)
            found += grasp.found
        print(f"  {name:27s} {task:7s} {1e3 * statistics.median(times):7.2f} ms  "
              f"(a grasp on {found}/{len(observations)})")


if __name__ == "__main__":
    main()
