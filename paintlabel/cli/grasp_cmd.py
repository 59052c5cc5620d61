"""``paintlabel grasp DATASET_DIR --index N --out x.png``."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import typer

from paintlabel.cli.options import CONFIG_OPTION, layered
from paintlabel.grasp.config import GraspConfig

_DEFAULT = GraspConfig()


def grasp_command(
    ctx: typer.Context,
    dataset: Path | None = typer.Argument(None, help="A labels/1 dataset (paintlabel label)."),
    index: int = typer.Option(_DEFAULT.index, help="Capture number within the split "
                                                   "(0-based)."),
    split: Literal["train", "validation", "test"] = typer.Option(
        _DEFAULT.split, help="train, validation or test."),
    method: str = typer.Option(_DEFAULT.method,
                               help="ours, canny-depth, segment-edge, canny-color, "
                                    "harris-depth, harris-color, no-direction-prediction, "
                                    "no-directional-uncertainty (the Harris ones do corners "
                                    "only)."),
    task: Literal["edges", "corners"] = typer.Option(_DEFAULT.task, help="edges or corners."),
    seed: int = typer.Option(_DEFAULT.seed, help="Seed of the methods that pick at random."),
    out: Path = typer.Option(_DEFAULT.out, "--out", "-o",
                             help="Figure to write (PNG): overlay + score map."),
    rrd: Path | None = typer.Option(None, help="Also write a Rerun recording (.rrd) here."),
    overwrite: bool = typer.Option(_DEFAULT.overwrite, "--overwrite",
                                   help="Replace an existing figure."),
    config_file: Path | None = CONFIG_OPTION,
) -> None:
    """Run a grasp method on one labelled capture (ground-truth masks stand in for the
    network) and draw the paper's Fig. 1-style overlay beside the uncertainty map; prints the
    grasp as JSON (with world-frame poses when the dataset knows the camera's pose) on stdout,
    and where the figure went on stderr."""
    from paintlabel.grasp.stage import run

    summary = run(layered(GraspConfig, ctx, config_file))
    for warning in summary.warnings:
        typer.echo(f"paintlabel: warning: {warning}", err=True)
    typer.echo(summary.line())
    typer.echo(summary.written(), err=True)
