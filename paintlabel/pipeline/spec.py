"""A pipeline file: the workspace and one table per stage, read into typed stage configs.

::

    workspace = "datasets/demo"        # where every stage writes (docs/workspace.md)

    [simulate]                         # a stage: its kind is its name ...
    seconds = 20

    [label]
    split.seed = 7                     # ... and its table is that stage's config

    [eval-oracle]
    kind = "eval-grasp"                # ... or ``kind`` names it (several of one kind)
    segmenter = "oracle"

Inputs left out are wired by the workspace layout: extract reads the (only) simulate stage's
recording, label every extract stage's frames, train the label stage's dataset, predict and
eval-grasp the train stage's run; ``"stage:NAME"`` names another stage's output explicitly.
Stages run in dependency order (a stage depends on the stages that write its inputs).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from paintlabel.config import from_table, read_config_file
from paintlabel.errors import PaintlabelError
from paintlabel.pipeline.kinds import REFERENCE, Kind, check_kind, paths_of

TOP_LEVEL = ("workspace", "description")
UNSET = "\0unset"  # an override that removes a key from a stage's table (back to its default)
# an input left out is the output of the only stage of this kind (or of all, for lists)
IMPLICIT = {("extract", "recording"): "simulate", ("label", "frames"): "extract",
            ("train", "dataset"): "label", ("predict", "model"): "train",
            ("eval-grasp", "segmenter"): "train"}


@dataclass
class Stage:
    name: str
    kind: Kind
    config: Any
    inputs: list[tuple[str, Path]]  # (field, path) of every input path
    output: Path
    upstream: list[str] = field(default_factory=list)
    torchrun: int = 1  # train: processes under torchrun (the table's ``torchrun = N``)


@dataclass
class Pipeline:
    path: Path
    workspace: Path
    description: str
    stages: list[Stage]  # in the order they run

    def stage(self, name: str) -> Stage:
        for stage in self.stages:
            if stage.name == name:
                return stage
        raise PaintlabelError(f"no stage {name!r} (stages: "
                              f"{', '.join(s.name for s in self.stages)})", self.path)


def load_pipeline(path: str | Path, overrides: dict[str, dict] | None = None) -> Pipeline:
    """Read and check a pipeline file: every key known, every input written by a stage or on
    disk, no cycle. ``overrides``: per stage, keys laid over its table (tests, the CLI)."""
    path = Path(path)
    table = read_config_file(path)
    workspace = Path(table.get("workspace", Path("datasets") / path.stem))
    description = str(table.get("description", ""))
    tables: dict[str, dict] = {}
    for key, value in table.items():
        if key in TOP_LEVEL:
            continue
        if not isinstance(value, dict):
            raise PaintlabelError(f"key {key!r}: a stage must be a table ([{key}]); top-level "
                                  f"keys are {', '.join(TOP_LEVEL)}", path)
        tables[key] = _merged(value, (overrides or {}).get(key, {}))
    if not tables:
        raise PaintlabelError("names no stage", path)
    for name in (overrides or {}):
        if name not in tables:
            raise PaintlabelError(f"no stage {name!r} to set keys of", path)
    kinds = {name: check_kind(str(t.get("kind", name)), path) for name, t in tables.items()}
    resolver = _Resolver(path, workspace, tables, kinds)
    stages = [resolver.stage(name) for name in tables]
    return Pipeline(path, workspace, description, _ordered(stages, path))


def _merged(table: dict, overrides: dict) -> dict:
    merged = dict(table)
    for key, value in overrides.items():
        if value == UNSET:
            merged.pop(key, None)
        elif isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = _merged(merged[key], value)
        else:
            merged[key] = value
    return merged


class _Resolver:
    """Builds each stage's config, resolving references and defaults (recursively: a
    stage's output may depend on its input, e.g. extract's frames folder on its recording)."""

    def __init__(self, path: Path, workspace: Path, tables: dict, kinds: dict):
        self.path, self.workspace, self.tables, self.kinds = path, workspace, tables, kinds
        self.done: dict[str, Stage] = {}
        self.visiting: list[str] = []

    def stage(self, name: str) -> Stage:
        if name in self.done:
            return self.done[name]
        if name in self.visiting:
            cycle = " -> ".join([*self.visiting[self.visiting.index(name):], name])
            raise PaintlabelError(f"stages form a cycle: {cycle}", self.path)
        self.visiting.append(name)
        kind = self.kinds[name]
        table = {k: v for k, v in self.tables[name].items() if k != "kind"}
        torchrun = table.pop("torchrun", 1) if kind.name == "train" else 1
        if not isinstance(torchrun, int) or isinstance(torchrun, bool) or torchrun < 1:
            raise PaintlabelError(f"key '{name}.torchrun': must be a whole number of "
                                  f"processes, at least 1 (got {torchrun!r})", self.path)
        upstream: list[str] = []
        for key in kind.inputs:
            if key in table:
                table[key] = self._references(name, key, table[key], upstream)
            elif (kind.name, key) in IMPLICIT:
                implicit = self._implicit(kind.name, key, upstream)
                if implicit is not None:
                    table[key] = implicit
        cls = kind.config()
        base = kind.base_config(table)
        config = from_table(cls, table, self.path, base, prefix=f"{name}.")
        if kind.output not in table:
            config = dataclasses.replace(config, **{kind.output: kind.default_out(
                self.workspace, name, config)})
        inputs = [(key, p) for key in kind.inputs for p in paths_of(getattr(config, key))]
        stage = Stage(name, kind, config, inputs, Path(getattr(config, kind.output)), upstream,
                      torchrun)
        self.visiting.pop()
        self.done[name] = stage
        return stage

    def _references(self, name: str, key: str, value, upstream: list[str]):
        def one(item):
            if isinstance(item, str) and item.startswith(REFERENCE):
                target = item[len(REFERENCE):]
                if target not in self.tables:
                    raise PaintlabelError(f"key '{name}.{key}': no stage {target!r}", self.path)
                upstream.append(target)
                return str(self.stage(target).output)
            return item

        return [one(v) for v in value] if isinstance(value, list) else one(value)

    def _implicit(self, kind: str, key: str, upstream: list[str]):
        sources = [n for n, k in self.kinds.items() if k.name == IMPLICIT[(kind, key)]]
        if not sources:
            return None
        if key == "frames":
            upstream.extend(sources)
            return [str(self.stage(n).output) for n in sources]
        if len(sources) > 1:
            raise PaintlabelError(f"{kind} reads '{key}' from one of "
                                  f"{', '.join(sources)}: name it (\"stage:NAME\")", self.path)
        upstream.append(sources[0])
        return str(self.stage(sources[0]).output)


def _ordered(stages: list[Stage], source: Path) -> list[Stage]:
    """Dependency order (file order among independent stages); every input is some stage's
    output or already on disk."""
    by_output = {stage.output: stage.name for stage in stages}
    for stage in stages:
        for key, path in stage.inputs:
            writer = next((name for out, name in by_output.items()
                           if path == out or out in path.parents or path in out.parents), None)
            if writer is not None and writer != stage.name:
                if writer not in stage.upstream:
                    stage.upstream.append(writer)
            elif not path.exists():
                raise PaintlabelError(f"key '{stage.name}.{key}': {path} does not exist and no "
                                      "stage writes it", source)
    order, placed = [], set()
    remaining = list(stages)
    while remaining:
        ready = [s for s in remaining if all(u in placed for u in s.upstream)]
        if not ready:
            names = " -> ".join(s.name for s in remaining)
            raise PaintlabelError(f"stages form a cycle: {names}", source)
        order.append(ready[0])
        placed.add(ready[0].name)
        remaining.remove(ready[0])
    return order
