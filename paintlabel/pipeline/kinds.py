"""The stages a pipeline can chain, each as its own config dataclass and stage function.

A stage kind knows three things the runner needs: its settings (the stage's own config class,
read with the one config loader, so a pipeline table *is* that stage's ``--config`` file), where
its inputs and outputs lie (the workspace layout of docs/workspace.md unless the table says
otherwise; ``"stage:NAME"`` names another stage's output), and how to run it so that a rerun
after a crash replaces what a killed run left (``overwrite``; ``resume`` where the stage can).
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from paintlabel.errors import PaintlabelError

REFERENCE = "stage:"
# settings that decide how a stage runs, not what it writes (outputs are byte-identical for
# any worker count or engine; tested per stage): a change of them does not re-run a stage
VOLATILE = ("workers", "engine", "progress", "overwrite", "resume", "rrd", "loader_workers")


@dataclass(frozen=True)
class Kind:
    name: str
    config: Callable[[], type]  # the config dataclass (imported lazily)
    inputs: tuple[str, ...]  # fields holding input paths (a path or a list of paths)
    output: str  # the field holding the output path
    run: Callable[[Any], str]  # config -> the stage's one-line summary
    base: Callable[[dict], Any] | None = None  # table -> the config the table is laid over
    resumable: bool = False  # reruns with resume=True when its output says it can


def _simulate(config) -> str:
    from paintlabel.simulate import simulate

    return simulate(config).line()


def _extract(config) -> str:
    from paintlabel.extract import extract

    return extract(config).line()


def _label(config) -> str:
    from paintlabel.label import label

    return label(config).line()


def _train(config) -> str:
    from paintlabel.train.loop import train

    return train(config).line()


def train_under_torchrun(config, processes: int) -> str:
    """``torchrun --nproc-per-node N -m paintlabel train --config SETTINGS.json``: the stage
    in N processes (DistributedDataParallel; paintlabel/train/distributed.py)."""
    import subprocess
    import sys
    import tempfile

    from paintlabel.config import to_table

    with tempfile.TemporaryDirectory(prefix="paintlabel-train-") as tmp:
        settings = Path(tmp) / "train.json"
        settings.write_text(json.dumps(to_table(config)))
        command = [sys.executable, "-m", "torch.distributed.run", "--standalone",
                   f"--nproc-per-node={processes}", "-m", "paintlabel", "train", "--config",
                   str(settings)]
        result = subprocess.run(command, stdout=subprocess.PIPE, text=True)
    if result.returncode != 0:
        raise PaintlabelError(f"train under torchrun ({processes} processes) failed with exit "
                              f"code {result.returncode}")
    lines = [line for line in result.stdout.splitlines() if line.strip()]
    return f"{lines[-1] if lines else 'trained'} ({processes} processes under torchrun)"


def _train_base(table: dict):
    from paintlabel.train import preset_config

    return preset_config(str(table.get("preset", "cpu")))


def _predict(config) -> str:
    from paintlabel.predict.stage import predict

    return predict(config).line()


def _eval_grasp(config) -> str:
    from paintlabel.eval_grasp.stage import eval_grasp

    summary = eval_grasp(config)
    return summary.line()


def _config(module: str, name: str) -> Callable[[], type]:
    def load() -> type:
        return getattr(__import__(module, fromlist=[name]), name)

    return load


KINDS: dict[str, Kind] = {kind.name: kind for kind in (
    Kind("simulate", _config("paintlabel.simulate.config", "SimulateConfig"), (), "out",
         _simulate),
    Kind("extract", _config("paintlabel.extract.config", "ExtractConfig"), ("recording",), "out",
         _extract),
    Kind("label", _config("paintlabel.label.config", "LabelConfig"), ("frames",), "out", _label),
    Kind("train", _config("paintlabel.train.config", "TrainConfig"), ("dataset",), "out", _train,
         base=_train_base),
    Kind("predict", _config("paintlabel.predict.config", "PredictConfig"), ("source", "model"),
         "out", _predict),
    Kind("eval-grasp", _config("paintlabel.eval_grasp.config", "EvalGraspConfig"),
         ("segmenter",), "out", _eval_grasp, resumable=True),
)}


def default_output(kind: str, stage: str, workspace: Path, config) -> Path:
    """Where a stage writes in the workspace unless its table says otherwise."""
    if kind == "simulate":
        return workspace / "recordings" / f"{'sim' if stage == 'simulate' else stage}.mkv"
    if kind == "extract":
        return workspace / "frames" / Path(config.recording).stem
    if kind == "label":
        return workspace / ("labels-preview" if config.preview else "labels")
    if kind == "train":
        return workspace / "runs" / (config.preset if stage == "train" else stage)
    if kind == "predict":
        return workspace / ("predict" if stage == "predict" else stage)
    return workspace / "eval" / (stage if stage != "eval-grasp" else f"{config.task}")


def paths_of(value) -> list[Path]:
    """The input paths in a field's value (None, a path, or a list of paths); the words
    eval-grasp's segmenter may be instead ("shipped", "oracle") are not paths."""
    if value is None:
        return []
    if isinstance(value, (list, tuple)):
        return [Path(v) for v in value]
    from paintlabel.eval_grasp.config import ORACLE, SHIPPED

    if isinstance(value, str) and value in (ORACLE, SHIPPED):
        return []
    return [Path(value)]


def settings_of(config) -> dict:
    """The settings that decide a stage's outputs, as plain JSON-ready data."""
    from paintlabel.config import to_table

    table = to_table(config)
    for key in VOLATILE:
        table.pop(key, None)
    return json.loads(json.dumps(table, sort_keys=True, default=str))


def for_rerun(kind: Kind, config, resume: bool):
    """The config a (re)run uses: replacing what an earlier, killed run left — or, for a
    stage that can, continuing it."""
    fields = {field.name for field in dataclasses.fields(config)}
    changes: dict[str, Any] = {}
    if "progress" in fields:
        changes["progress"] = True
    if resume and kind.resumable:
        changes.update(resume=True, overwrite=False)
    elif "overwrite" in fields:
        changes["overwrite"] = True
        if "resume" in fields:
            changes["resume"] = False
    return dataclasses.replace(config, **changes)


def check_kind(name: str, source) -> Kind:
    if name not in KINDS:
        raise PaintlabelError(f"unknown stage kind {name!r} (known: {', '.join(KINDS)})",
                              source)
    return KINDS[name]
