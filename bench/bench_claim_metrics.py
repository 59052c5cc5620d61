"""The paper's claim on held-out simulated captures: a segmenter against Canny-Depth.

    python bench/bench_claim_metrics.py MODEL HELDOUT_LABELS TRUTH [TRUTH ...]
                                        [--splits train,validation,test] [--json FILE]
                                        [--by-episode]

MODEL is a model folder (``paintlabel/models/sim-cloth-cpu``) or a run folder; HELDOUT_LABELS
a ``labels/1`` dataset of ``paintlabel simulate`` recordings never trained or tuned on; each
TRUTH the ``.truth.parquet`` beside such a recording. Prints a markdown table — of the fold
pixels (on the cloth, > 2 cm in UV from its border, a depth step or ridge > 3 mm) the share
called outer edge, outer-edge precision and recall at the operating point against the HSV
labels and the simulator's truth, and the share of captures whose selected grasp point lies
within 2 cm (UV) of the cloth's border — for the model (ours on its maps) and Canny-Depth
(the authors' parameters), and in how many simulated episodes a majority of the grasp
points (and every one) was within; ``--by-episode`` adds one row per episode; ``--json``
writes every figure, the definitions and one record per capture
(``paintlabel.eval_grasp.claim_metrics``; docs/claim_metrics.md).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from paintlabel.eval_grasp.claim_metrics import claim_metrics  # noqa: E402

ROWS = (
    ("fold pixels called outer edge", "fold_outer_share"),
    ("fold pixels within 2 px of one called outer edge", "fold_outer_share_near"),
    ("pixels called outer edge that are fold pixels", "outer_on_fold_share"),
    ("outer-edge precision (HSV labels)", "outer_precision_labels"),
    ("outer-edge recall (HSV labels)", "outer_recall_labels"),
    ("outer-edge precision (simulator truth)", "outer_precision_truth"),
    ("outer-edge recall (simulator truth)", "outer_recall_truth"),
)


def _cell(value) -> str:
    return "–" if value is None else f"{100 * value:.1f} %"


def table(result: dict) -> str:
    model, canny = result["model"], result["canny_depth"]
    lines = [f"{result['captures']} captures ({result['skipped']} skipped: no truth or "
             f"camera pose); grid: crop {result['segmenter']['crop']}, stride "
             f"{result['segmenter']['stride']}; {model['fold_pixels']} fold pixels; outer "
             f"edge at p > {model['threshold']:.3f}", "",
             "| | model (ours) | Canny-Depth |", "|---|---|---|"]
    lines += [f"| {label} | {_cell(model[key])} | {_cell(canny[key])} |" for label, key in ROWS]
    lines.append(f"| pixels called outer edge | {model['outer_pixels']} | "
                 f"{canny['outer_pixels']} |")
    grasp = {name: result[name]["grasp_within_2cm"] for name in ("model", "canny_depth")}
    lines.append("| grasp point within 2 cm of the border | " + " | ".join(
        f"{g['within']} / {g['captures']} ({_cell(g['share'])}; {g['found']} found, "
        f"{g['off_cloth']} off the cloth)" for g in grasp.values()) + " |")
    episodes = result.get("by_episode") or []
    for rule, keep in (("a majority of", lambda e, n: 2 * e[n] > e["captures"]),
                       ("every one of", lambda e, n: e[n] == e["captures"])):
        lines.append(f"| episodes with {rule} their grasp points within 2 cm | " + " | ".join(
            f"{sum(keep(e, name) for e in episodes)} / {len(episodes)}"
            for name in ("model", "canny_depth")) + " |")
    return "\n".join(lines)


def episode_table(result: dict) -> str:
    """One row per simulated episode: its captures, and each method's grasp points within
    2 cm of the border (misses cluster by episode: docs/claim_metrics.md)."""
    lines = ["| recording | episode | captures | model (ours) within | Canny-Depth within |",
             "|---|---|---|---|---|"]
    lines += [f"| {e['recording']} | {e['episode']} | {e['captures']} | {e['model']} | "
              f"{e['canny_depth']} |" for e in result["by_episode"]]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("model", type=Path)
    parser.add_argument("labels", type=Path)
    parser.add_argument("truths", type=Path, nargs="+")
    parser.add_argument("--splits", default="train,validation,test",
                        help="the splits of LABELS to score (default: all; a held-out "
                             "recording is all held out)")
    parser.add_argument("--json", type=Path, default=None, help="write every figure here")
    parser.add_argument("--by-episode", action="store_true",
                        help="also print one row per simulated episode")
    args = parser.parse_args()
    started = time.perf_counter()
    result = claim_metrics(args.model, args.labels, args.truths,
                           tuple(s.strip() for s in args.splits.split(",") if s.strip()))
    result["seconds"] = round(time.perf_counter() - started, 1)
    print(table(result))
    if args.by_episode:
        print("\n" + episode_table(result))
    print(f"\n({result['seconds']} s)")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
