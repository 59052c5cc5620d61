"""The registry of stages: the one list the command line, the pipeline kinds and ``view`` are
built from.

Every stage follows one protocol: its package has a ``config.py`` holding its typed config
dataclass (bounds and ``Literal`` words checked by the one loader, :mod:`paintlabel.config`)
and a ``run(config) -> Summary`` function; the summary has a one-line :meth:`Summary.line` and
may carry ``warnings``. A stage that writes outputs someone may want to look at also has a
``viewer.py`` whose ``VIEWERS`` (:class:`paintlabel.rerun.viewer.Viewer`) ``view`` tries.

Everything here is named by import path and imported only when used, so ``paintlabel
--help`` imports no stage (nor torch, MuJoCo or Rerun), and this module sits above every stage
and below ``cli``, ``pipeline`` and ``view``.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol


class Summary(Protocol):
    def line(self) -> str: ...


def _load(target: str) -> Any:
    """``"package.module:name"`` -> that object (imported now)."""
    module, _, name = target.partition(":")
    return getattr(importlib.import_module(module), name)


@dataclass(frozen=True)
class Stage:
    name: str  # the command (``paintlabel NAME``) and the pipeline kind
    package: str  # ``paintlabel.NAME``: ``config.py`` holds ``config_class``; ``run`` in ``runner``
    config_class: str
    runner: str = "stage"  # the package's module that defines ``run(config)``
    inputs: tuple[str, ...] = ()  # config fields holding input paths (a path or a list)
    output: str = "out"  # the config field holding the output path
    pipeline: bool = True  # may be a table of a pipeline file
    resumable: bool = False  # a pipeline re-run continues a killed run (resume=True)
    viewers: bool = False  # the package's ``viewer.py`` has ``VIEWERS`` for ``view``
    # the optional dependencies it needs: ``pip install 'paintlabel[<extra>]'`` gives the
    # modules ``needs`` names
    extra: str | None = None
    needs: tuple[str, ...] = ()
    # the base config a pipeline table is laid over, from the table (train: its preset)
    base: str | None = None

    def config(self) -> type:
        return _load(f"{self.package}.config:{self.config_class}")

    def run(self, config) -> Summary:
        self.check_needs()
        return _load(f"{self.package}.{self.runner}:run")(config)

    def check_needs(self) -> None:
        """Its optional dependencies importable, else one line saying which extra to install
        (before anything runs, not a ModuleNotFoundError in the middle of a pipeline)."""
        from paintlabel.errors import PaintlabelError

        missing = []
        for module in self.needs:
            try:  # imported, not only found: a broken install fails here too, not mid-run
                importlib.import_module(module)
            except ImportError:
                missing.append(module)
        if missing:
            raise PaintlabelError(f"{self.name} needs {', '.join(missing)}: pip install "
                                  f"'paintlabel[{self.extra}]'")

    def command(self) -> Callable:
        """The typer command function (``paintlabel/cli/<name>_cmd.py``)."""
        module = self.name.replace("-", "_")
        return _load(f"paintlabel.cli.{module}_cmd:{module}_command")

    def base_config(self, table: dict):
        return _load(self.base)(table) if self.base else self.config()()

    def default_out(self, workspace: Path, table: str, config) -> Path:
        """Where the stage writes in ``workspace`` when a pipeline table named ``table`` does
        not say (the config's own rule: :meth:`out_in` of each config)."""
        return config.out_in(Path(workspace), None if table == self.name else table)

    def viewer_list(self) -> tuple:
        return _load(f"{self.package}.viewer:VIEWERS") if self.viewers else ()


STAGES: tuple[Stage, ...] = (
    Stage("simulate", "paintlabel.simulate", "SimulateConfig", viewers=False),
    Stage("extract", "paintlabel.extract", "ExtractConfig", inputs=("recording",),
          viewers=True),
    Stage("label", "paintlabel.label", "LabelConfig", inputs=("frames",), viewers=True),
    Stage("train", "paintlabel.train", "TrainConfig", runner="loop", inputs=("dataset",),
          viewers=True, extra="train", needs=("torch",),
          base="paintlabel.train.config:preset_of_table"),
    Stage("predict", "paintlabel.predict", "PredictConfig", inputs=("source", "model"),
          viewers=True),
    Stage("grasp", "paintlabel.grasp", "GraspConfig", inputs=("dataset",), pipeline=False),
    Stage("eval-grasp", "paintlabel.eval_grasp", "EvalGraspConfig", inputs=("segmenter",),
          resumable=True, viewers=True),
)

BY_NAME: dict[str, Stage] = {stage.name: stage for stage in STAGES}


def viewers() -> list:
    """Every stage's viewers, in the order ``view`` tries them: later stages first, since a
    later stage's folder may hold an earlier one's files (an evaluation's Parquet, a run's
    copy of a dataset card) but never the other way round."""
    return [viewer for stage in reversed(STAGES) for viewer in stage.viewer_list()]
