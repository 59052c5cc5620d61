"""``paintlabel view PATH``: a workspace output in the Rerun viewer."""

from __future__ import annotations

from pathlib import Path

import typer

from paintlabel.cli.options import CONFIG_OPTION, layered
from paintlabel.view.stage import ViewConfig

_DEFAULT = ViewConfig()


def view_command(
    ctx: typer.Context,
    path: Path | None = typer.Argument(
        None, help="A .rrd, a .mkv recording, or a workspace folder: frames, labels dataset, "
                   "training run, predict or eval output."),
    save: Path | None = typer.Option(None, "--save", help="Write the recording (FILE.rrd) "
                                     "instead of opening a viewer."),
    serve: bool = typer.Option(False, "--serve", help="Serve it to the web viewer (until "
                                                      "Ctrl-C)."),
    screenshot: Path | None = typer.Option(
        None, "--screenshot", help="Write a PNG of the viewer, rendered headless (needs "
                                   "Vulkan: Mesa's software driver is enough)."),
    split: str | None = typer.Option(None, help="Labels: show this split only (train, "
                                                "validation, test)."),
    every: int = typer.Option(_DEFAULT.every, help="Show every Nth capture."),
    max_captures: int | None = typer.Option(None, "--max", help="Show at most N captures."),
    port: int = typer.Option(_DEFAULT.port, help="--serve: the web viewer's port."),
    wait: float = typer.Option(_DEFAULT.wait, help="--screenshot: seconds the viewer gets "
                                                   "to load before the picture."),
    at: str | None = typer.Option(None, "--at", help="--screenshot: the time cursor, a step "
                                                    "(120) or seconds (3.5s); default: the end."),
    config_file: Path | None = CONFIG_OPTION,
) -> None:
    """Open a recording, dataset, run or evaluation in the Rerun viewer with its stage's
    layout; without a display, write a .rrd (--save FILE, or --serve for the web viewer)."""
    from paintlabel.view.stage import view

    config = layered(ViewConfig, ctx, config_file, nested={"max_captures": "max"})
    typer.echo(view(config).line())
