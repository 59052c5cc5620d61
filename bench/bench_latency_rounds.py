"""Model folders' ONNX Runtime latency in interleaved rounds, for a machine whose speed drifts.

    python bench/bench_latency_rounds.py FOLDER_OR_ONNX [...] [--rounds 5] [--runs 50]

Each round builds one session per model, thread count (2, 1) and spinning setting (ONNX
Runtime's default, and ``session.intra_op.allow_spinning = 0``), runs it 5 times, then times
``--runs`` runs of one 1 x 1 x H x W input and keeps their median. Interleaving puts every
model under the same drift of a shared machine; the table gives the median of the rounds'
medians and their range (docs/figures.md, *Inference latency*).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np


def session(path: Path, threads: int, spinning: bool):
    import onnxruntime as ort

    options = ort.SessionOptions()
    options.intra_op_num_threads, options.inter_op_num_threads = threads, 1
    options.log_severity_level = 3
    options.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
    if not spinning:
        options.add_session_config_entry("session.intra_op.allow_spinning", "0")
    return ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("models", type=Path, nargs="+")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--runs", type=int, default=50)
    args = parser.parse_args()
    paths = [m / "model.onnx" if m.is_dir() else m for m in args.models]
    results: dict[tuple, list[float]] = {}
    for _ in range(args.rounds):
        for path in paths:
            for threads in (2, 1):
                for spinning in (True, False):
                    s = session(path, threads, spinning)
                    shape = [1, 1, *s.get_inputs()[0].shape[2:]]
                    feed = {s.get_inputs()[0].name: np.random.default_rng(0).random(
                        shape, dtype=np.float32)}
                    for _ in range(5):
                        s.run(None, feed)
                    times = []
                    for _ in range(args.runs):
                        started = time.perf_counter()
                        s.run(None, feed)
                        times.append(time.perf_counter() - started)
                    results.setdefault((str(path), threads, spinning), []).append(
                        1e3 * statistics.median(times))
    print("| model | threads | spinning | median of the rounds | range |")
    print("|---|---|---|---|---|")
    for (path, threads, spinning), medians in results.items():
        print(f"| {path} | {threads} | {'yes' if spinning else 'no'} | "
              f"{statistics.median(medians):.1f} ms | {min(medians):.1f}–{max(medians):.1f} |")


if __name__ == "__main__":
    main()
