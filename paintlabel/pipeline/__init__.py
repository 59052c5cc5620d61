"""Staged pipelines: ``paintlabel run pipelines/NAME.toml`` (docs/pipelines.md).

A pipeline file names a workspace and one table per stage, each table that stage's own config
(:mod:`paintlabel.pipeline.spec`); the runner (:mod:`paintlabel.pipeline.runner`) runs a stage
only when what it depends on changed and records what it ran on in a lock file.
"""

from paintlabel.pipeline.runner import RunSummary, run_pipeline
from paintlabel.pipeline.spec import Pipeline, Stage, load_pipeline

__all__ = ["Pipeline", "RunSummary", "Stage", "load_pipeline", "run_pipeline"]
