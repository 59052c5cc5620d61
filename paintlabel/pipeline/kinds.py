"""The stages a pipeline can chain: the registry's (:mod:`paintlabel.stages`) pipeline stages.

A stage kind knows what the runner needs: its settings (the stage's own config class, read
with the one config loader, so a pipeline table *is* that stage's ``--config`` file), where
its inputs and outputs lie (the workspace layout of docs/workspace.md — each config's
``out_in`` — unless the table says otherwise; ``"stage:NAME"`` names another stage's output),
and how to run it so that a rerun after a crash replaces what a killed run left
(``overwrite``; ``resume`` where the stage can).
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

from paintlabel.config import result_settings
from paintlabel.errors import PaintlabelError
from paintlabel.stages import STAGES
from paintlabel.stages import Stage as Kind

REFERENCE = "stage:"
KINDS: dict[str, Kind] = {stage.name: stage for stage in STAGES if stage.pipeline}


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
    return result_settings(config)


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
