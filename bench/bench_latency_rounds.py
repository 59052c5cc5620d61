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
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import median_ms, onnx_session  # noqa: E402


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
                    s = onnx_session(path, threads, spinning)
                    shape = [1, 1, *s.get_inputs()[0].shape[2:]]
                    feed = {s.get_inputs()[0].name: np.random.default_rng(0).random(
                        shape, dtype=np.float32)}
                    results.setdefault((str(path), threads, spinning), []).append(
                        median_ms(lambda s=s, f=feed: s.run(None, f), args.runs))
    print("| model | threads | spinning | median of the rounds | range |")
    print("|---|---|---|---|---|")
    for (path, threads, spinning), medians in results.items():
        print(f"| {path} | {threads} | {'yes' if spinning else 'no'} | "
              f"{statistics.median(medians):.1f} ms | {min(medians):.1f}–{max(medians):.1f} |")


if __name__ == "__main__":
    main()
