"""A whole evaluation in Rerun (``paintlabel view EVAL``): each attempt's outcome per method
as a log, and each method's success rate so far as a curve, on the ``attempt`` timeline.
Each attempt's own scene is in ``EVAL/rrd/<unit>.rrd`` (``--rrd``)."""

from __future__ import annotations

from pathlib import Path

from paintlabel.rerun.layout import Layout, View, column

ATTEMPT_TIMELINE = "attempt"
# one color per method, apart from the class palette's blue, yellow, green and orange
METHOD_COLORS = ((255, 0, 255), (0, 200, 255), (255, 80, 80), (180, 180, 180),
                 (160, 110, 255), (255, 170, 200), (120, 255, 200), (200, 150, 90))


def summary_layout() -> Layout:
    return Layout(column(View("series", "success rate so far", "success_rate"),
                         View("log", "outcomes", "outcomes"), shares=(1.0, 1.0)),
                  ATTEMPT_TIMELINE)


def log_attempts(attempts: Path, out: Path, selection) -> None:
    import pyarrow.parquet as pq

    from paintlabel.rerun.log import RerunLog

    columns = ["method", "trial", "attempt", "success", "cause", "detail"]
    rows = sorted(pq.read_table(attempts, columns=columns).to_pylist(),
                  key=lambda row: (row["trial"], row["attempt"]))
    units = sorted({(row["trial"], row["attempt"]) for row in rows})
    shown = set(selection.pick(units))
    number_of = {unit: number for number, unit in enumerate(units)}
    methods = list(dict.fromkeys(row["method"] for row in rows))
    with RerunLog(out, application_id="paintlabel-eval-grasp", recording_id="eval") as log:
        log.layout(summary_layout())
        for number, method in enumerate(methods):
            log.series_style(f"success_rate/{method}", method,
                             METHOD_COLORS[number % len(METHOD_COLORS)])
        tally: dict[str, list[int]] = {method: [0, 0] for method in methods}
        for row in rows:
            unit = (row["trial"], row["attempt"])
            if unit not in shown:
                continue
            log.set_step(ATTEMPT_TIMELINE, number_of[unit])
            count = tally[row["method"]]
            count[0] += bool(row["success"])
            count[1] += 1
            log.scalars({f"success_rate/{row['method']}": count[0] / count[1]})
            verdict = "success" if row["success"] else f"failure ({row['cause']})"
            log.text(f"outcomes/{row['method']}", f"trial {row['trial']} attempt "
                     f"{row['attempt']}: {row['method']}: {verdict}: {row['detail']}")
