"""``paintlabel run PIPELINE.toml``: run the stages whose inputs changed, in order, and record
what each ran on in ``<workspace>/pipeline.lock.json`` (like ``dvc.lock``).

A stage re-runs when it never ran, was forced, or its fingerprint changed: paintlabel's
version, its settings (less those that only say how it runs, paintlabel.config.RUN_ONLY), the
content of its inputs — or its output is gone or was changed. A stage's entry is written only
after it finished, so a run killed at any point leaves every finished stage recorded and
nothing half-written taken as done: the next run re-runs the killed stage (replacing what it
left, or continuing it where the stage can resume) and what follows."""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from paintlabel import __version__
from paintlabel.errors import PaintlabelError
from paintlabel.io.atomic import atomic_write_bytes
from paintlabel.pipeline.digest import DigestCache
from paintlabel.pipeline.kinds import for_rerun, settings_of, train_under_torchrun
from paintlabel.pipeline.spec import Pipeline, Stage

LOCK = "pipeline.lock.json"


@dataclass
class RunSummary:
    ran: list[str] = field(default_factory=list)
    up_to_date: list[str] = field(default_factory=list)
    seconds: float = 0.0
    tables: list[str] = field(default_factory=list)  # eval-grasp results, in markdown

    def line(self) -> str:
        return (f"pipeline: {len(self.ran)} stage(s) ran, {len(self.up_to_date)} up to date, "
                f"in {self.seconds:.0f} s")


class Lock:
    def __init__(self, workspace: Path):
        self.path = Path(workspace) / LOCK
        body = {}
        if self.path.is_file():
            try:
                body = json.loads(self.path.read_text())
            except ValueError:
                body = {}  # a damaged lock only costs re-running
        self.stages: dict = body.get("stages", {})
        self.cache = DigestCache(body.get("digests"))

    def save(self) -> None:
        body = {"paintlabel": __version__, "stages": self.stages, "digests": self.cache.entries}
        atomic_write_bytes(self.path, (json.dumps(body, indent=1, sort_keys=True) + "\n").encode())


def fingerprint(stage: Stage, cache: DigestCache) -> dict:
    return {"paintlabel": __version__, "kind": stage.kind.name,
            "settings": settings_of(stage.config),
            "inputs": {str(path): cache.path(path) for _, path in stage.inputs}}


def why_run(stage: Stage, lock: Lock, forced: bool) -> str | None:
    """Why the stage must run, or None when it is up to date."""
    if forced:
        return "forced"
    entry = lock.stages.get(stage.name)
    if entry is None:
        return "never ran"
    if "failed" in entry:
        return "failed the last time"
    if "fingerprint" not in entry:  # marked as started, never recorded as finished
        return "did not finish: stopped or killed"
    now, then = fingerprint(stage, lock.cache), entry["fingerprint"]
    if now["paintlabel"] != then["paintlabel"]:
        return f"paintlabel {then['paintlabel']} -> {now['paintlabel']}"
    if now["kind"] != then["kind"]:
        return "another kind of stage"
    changed = sorted(key for key in set(now["settings"]) | set(then["settings"])
                     if now["settings"].get(key) != then["settings"].get(key))
    if changed:
        return f"settings changed: {', '.join(changed)}"
    inputs = [path for path in set(now["inputs"]) | set(then["inputs"])
              if now["inputs"].get(path) != then["inputs"].get(path)]
    if inputs:
        return f"input changed: {', '.join(sorted(inputs))}"
    if lock.cache.path(stage.output) != entry.get("output_digest"):
        return f"its output {stage.output} is missing or changed"
    return None


def foreign_output(stage: Stage, lock: Lock) -> str | None:
    """Why running the stage would replace something this pipeline did not write: its output
    exists, yet the lock has no entry of the stage (never started here) — e.g. a recording
    made by the README's stage-by-stage commands. None when the output is the pipeline's own
    (or absent, or an empty folder)."""
    output = stage.output
    if stage.name in lock.stages or not output.exists():
        return None
    if output.is_dir() and not any(output.iterdir()):
        return None
    return (f"its output {output} exists and this pipeline has no record of writing it "
            f"(not in {LOCK}): --force {stage.name} replaces it, or move it away first")


def _can_resume(stage: Stage) -> bool:
    """eval-grasp continues a killed run whose settings match (its parts are finished units)."""
    if not stage.kind.resumable:
        return False
    manifest = stage.output / "eval.json"
    if not manifest.is_file():
        return False
    try:
        return json.loads(manifest.read_text()).get("settings") == stage.config.fingerprint()
    except ValueError:
        return False


def run_pipeline(pipeline: Pipeline, *, until: str | None = None, force: tuple[str, ...] = (),
                 dry_run: bool = False, echo: Callable[[str], None] = print) -> RunSummary:
    started = time.perf_counter()
    for name in (*force, *([until] if until else [])):
        pipeline.stage(name)  # a name that is no stage is one clear error, before anything runs
    stages = pipeline.stages
    if until is not None:
        stages = stages[:[s.name for s in stages].index(until) + 1]
    for stage in stages:  # a missing extra is one line before anything runs, not mid-pipeline
        stage.kind.check_needs()
    lock = Lock(pipeline.workspace)
    summary = RunSummary()
    pending: set[str] = set()  # dry run: stages that would run (their outputs may change)
    for number, stage in enumerate(stages, 1):
        prefix = f"[{number}/{len(stages)}] {stage.name}"
        reason = why_run(stage, lock, stage.name in force)
        foreign = None if reason == "forced" or reason is None else foreign_output(stage, lock)
        if dry_run:
            upstream = [u for u in stage.upstream if u in pending]
            if reason is None and upstream:
                reason = f"if {', '.join(upstream)} writes other outputs"
            if foreign is not None:
                echo(f"{prefix}: would stop ({reason}, but {foreign})")
            else:
                echo(f"{prefix}: {'would run (' + reason + ')' if reason else 'up to date'}")
            if reason:
                pending.add(stage.name)
            continue
        if foreign is not None:
            raise PaintlabelError(f"stage {stage.name}: {foreign}", pipeline.path)
        if reason is None:
            echo(f"{prefix}: up to date")
            summary.up_to_date.append(stage.name)
        else:
            echo(f"{prefix}: running ({reason})")
            # marked before it runs: a stage killed midway left its own output, which the
            # next run may replace (or continue), unlike an output the pipeline never wrote
            lock.stages[stage.name] = {"output": str(stage.output), "started": True}
            lock.save()
            stage_started = time.perf_counter()
            config = for_rerun(stage.kind, stage.config, _can_resume(stage))
            try:
                if stage.torchrun > 1:
                    line = train_under_torchrun(config, stage.torchrun)
                else:
                    line = stage.kind.run(config).line()
            except PaintlabelError as exc:  # its one line stays the user's; the lock says why
                lock.stages[stage.name]["failed"] = str(exc)
                lock.save()
                raise
            lock.stages[stage.name] = {"fingerprint": fingerprint(stage, lock.cache),
                                       "output": str(stage.output),
                                       "output_digest": lock.cache.path(stage.output),
                                       "summary": line}
            lock.save()
            echo(f"{prefix}: ran in {time.perf_counter() - stage_started:.0f} s: {line}")
            summary.ran.append(stage.name)
        if stage.kind.name == "eval-grasp" and (stage.output / "results.md").is_file():
            summary.tables.append((stage.output / "results.md").read_text())
    summary.seconds = time.perf_counter() - started
    return summary


def check_pipeline_file(path: Path) -> None:
    if not Path(path).is_file():
        raise PaintlabelError("no such pipeline file", path)
