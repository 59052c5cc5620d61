"""``paintlabel eval-grasp``: the paper's grasping experiments on the simulated Sawyer.

OUT/ holds ``eval.json`` (the settings that decide the results, checked on ``--resume``),
``parts/`` (one Parquet file per finished (trial, attempt), written atomically by the driver),
and, once every unit is done, ``attempts.parquet`` (attempts/2, sorted), ``results.md`` and
``results.png``; with ``--rrd``, ``rrd/<unit>.rrd`` per unit.
"""

from __future__ import annotations

import json
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from paintlabel import __version__
from paintlabel.config import result_settings
from paintlabel.errors import PaintlabelError
from paintlabel.eval_grasp.attempt import Unit, check_segmenter
from paintlabel.eval_grasp.config import EvalGraspConfig, ExecutionConfig
from paintlabel.eval_grasp.engine import run_units
from paintlabel.eval_grasp.results import results_chart, results_markdown, summary_line
from paintlabel.grasp.registry import METHODS
from paintlabel.io.atomic import atomic_path, atomic_write_bytes
from paintlabel.io.png import encode_png
from paintlabel.provenance import machine_facts
from paintlabel.text import count
from schemas.attempts import ATTEMPTS_V2

MANIFEST, PARTS, ATTEMPTS, RESULTS_MD, RESULTS_PNG, RRD = (
    "eval.json", "parts", "attempts.parquet", "results.md", "results.png", "rrd")


@dataclass
class EvalSummary:
    out: Path
    attempts: int  # rows in attempts.parquet
    resumed_units: int  # units found finished on disk
    ran_units: int
    seconds: float
    line_of_results: str

    def line(self) -> str:
        resumed = f" ({self.resumed_units} resumed)" if self.resumed_units else ""
        return (f"eval-grasp: {count(self.attempts, 'attempt')}{resumed} in "
                f"{self.seconds:.0f} s -> "
                f"{self.out / ATTEMPTS}; success {self.line_of_results}")


def _manifest(config: EvalGraspConfig, segmenter: str) -> dict:
    """The settings that decide the results, and where they were made: the same seed gives
    the same bytes only on the same CPU and software (docs/reproducibility.md)."""
    return {"paintlabel": __version__, "schema": ATTEMPTS_V2.id, "segmenter": segmenter,
            "settings": config.fingerprint(), "made_on": [machine_facts()]}


def _prepare(config: EvalGraspConfig, manifest: dict) -> Path:
    out = config.out_dir
    path = out / MANIFEST
    if config.overwrite and out.exists():
        if any(out.iterdir()) and not path.exists():
            raise PaintlabelError("is not an eval-grasp output (no eval.json): not replacing "
                                  "it", out)
        shutil.rmtree(out)
    if config.resume and path.exists():
        earlier = json.loads(path.read_text())
        # an output made before the [execution] table ran with its defaults (they were fixed)
        settings = {"execution": result_settings(ExecutionConfig()),
                    **earlier.get("settings", {})}
        for key in sorted(set(settings) | set(manifest["settings"])):
            before, now = settings.get(key), manifest["settings"].get(key)
            if before != now:
                raise PaintlabelError(f"was run with {key} = {before!r}, not {now!r}: resume "
                                      "it with the same settings, or --overwrite", out)
        machines = earlier.get("made_on", [])
        if manifest["made_on"][0] not in machines:  # resumed elsewhere: its rows are mixed
            earlier["made_on"] = [*machines, manifest["made_on"][0]]
            atomic_write_bytes(path, (json.dumps(earlier, indent=2, sort_keys=True)
                                      + "\n").encode())
        return out
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(path, (json.dumps(manifest, indent=2, sort_keys=True) + "\n").encode())
    return out


def _write_part(parts: Path, unit: Unit, rows: list[dict], metadata: dict) -> None:
    table = pa.Table.from_pylist(rows, schema=ATTEMPTS_V2.schema(metadata))
    with atomic_path(parts / f"{unit.name}.parquet") as tmp:
        pq.write_table(table, tmp)


def _merge(out: Path, units: list[Unit], metadata: dict) -> list[dict]:
    order = {name: i for i, name in enumerate(METHODS)}
    rows: list[dict] = []
    for unit in units:
        part = out / PARTS / f"{unit.name}.parquet"
        ATTEMPTS_V2.validate(pq.read_schema(part), part)
        rows.extend(pq.read_table(part).to_pylist())
    rows.sort(key=lambda row: (row["trial"], row["attempt"], order[row["method"]]))
    table = pa.Table.from_pylist(rows, schema=ATTEMPTS_V2.schema(metadata))
    with atomic_path(out / ATTEMPTS) as tmp:
        pq.write_table(table, tmp)
    return rows


def eval_grasp(config: EvalGraspConfig) -> EvalSummary:
    started = time.perf_counter()
    config.validate()
    segmentation = check_segmenter(config)  # a bad model folder fails before anything is written
    manifest = _manifest(config, segmentation.name)
    out = _prepare(config, manifest)
    parts = out / PARTS
    parts.mkdir(exist_ok=True)
    units = [Unit(t, i) for t in range(config.trials) for i in range(config.attempts)]
    done = {path.stem for path in parts.glob("*.parquet")}
    todo = [unit for unit in units if unit.name not in done]
    rrd_dir = None
    if config.rrd:
        rrd_dir = out / RRD
        rrd_dir.mkdir(exist_ok=True)
    metadata = {"paintlabel": __version__, "segmenter": segmentation.name,
                "settings": manifest["settings"]}
    methods = len(config.method_list())
    progress = _progress(config, len(units) * methods, (len(units) - len(todo)) * methods)
    runner = None
    if config.workers <= 1 and config.engine != "ray" and todo:
        from paintlabel.eval_grasp.attempt import AttemptRunner

        runner = AttemptRunner(config, segmentation)
    try:
        for unit, rows in run_units(config, todo, rrd_dir, runner):
            _write_part(parts, unit, rows, metadata)
            progress.update(len(rows))
            progress.set_postfix_str(_postfix(rows))
    finally:
        progress.close()
    rows = _merge(out, units, metadata)
    _write_results(out, rows, config, segmentation.name)
    return EvalSummary(out, len(rows), len(units) - len(todo), len(todo),
                       time.perf_counter() - started, summary_line(rows))


def rejudge(out: Path) -> list[dict]:
    """Judge a finished or interrupted evaluation again from its rows' facts (after a change
    of the judge, with nothing simulated): rewrites its parts, attempts.parquet and results."""
    from paintlabel.config import from_table
    from paintlabel.eval_grasp.attempt import verdict_fields, verdict_of_row

    out = Path(out)
    manifest = json.loads((out / MANIFEST).read_text())
    config = from_table(EvalGraspConfig, manifest["settings"], out / MANIFEST)
    metadata = {"paintlabel": __version__, "segmenter": manifest["segmenter"],
                "settings": manifest["settings"]}
    units = []
    for part in sorted((out / PARTS).glob("*.parquet")):
        rows = pq.read_table(part).to_pylist()
        for row in rows:
            row.setdefault("problem", None)
            # an attempts/1 row: no grasp-frame positions of the touches, judged from UV alone
            row.setdefault("pinched_local", [])
            row.update(verdict_fields(verdict_of_row(row, config)))
        unit = Unit(rows[0]["trial"], rows[0]["attempt"])
        _write_part(out / PARTS, unit, rows, metadata)
        units.append(unit)
    rows = _merge(out, sorted(units), metadata)
    _write_results(out, rows, config, manifest["segmenter"])
    return rows


def _write_results(out: Path, rows: list[dict], config: EvalGraspConfig, segmenter: str) -> None:
    made_on = json.loads((out / MANIFEST).read_text()).get("made_on", [])
    atomic_write_bytes(out / RESULTS_MD, results_markdown(rows, config.task, segmenter,
                                                          config.pinch, made_on).encode())
    atomic_write_bytes(out / RESULTS_PNG, encode_png(results_chart(rows, config.task)))


def _postfix(rows: list[dict]) -> str:
    return " ".join(f"{row['method']}:{'ok' if row['success'] else row['cause']}"
                    for row in rows)[:60]


def _progress(config: EvalGraspConfig, total: int, done: int):
    from tqdm import tqdm

    return tqdm(total=total, initial=done, unit="attempt", desc="eval-grasp",
                disable=not config.progress, dynamic_ncols=True)


# the stage protocol (paintlabel/stages.py): every stage is run(config) -> summary
run = eval_grasp
