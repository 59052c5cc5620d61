"""``paintlabel import authors DIR --out DATASET_DIR``: datasets made elsewhere, as labels/1."""

from __future__ import annotations

from pathlib import Path

import typer

from paintlabel.cli.options import CONFIG_OPTION, layered
from paintlabel.label.authors.config import ImportAuthorsConfig

import_app = typer.Typer(
    help="Bring a dataset in another layout into paintlabel's labels/1 format.",
    no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False)


@import_app.command("authors")
def import_authors_command(
    ctx: typer.Context,
    folder: Path | None = typer.Argument(
        None, help="A folder in the authors' layout: rgb_<id>.png, <id>_depth.npy, "
                   "<id>_labels_{red,yellow,green}.png (their released dataset)."),
    out: Path | None = typer.Option(None, "--out", "-o", help="labels/1 dataset folder to "
                                                              "write."),
    name: str | None = typer.Option(None, help="Recording id of every row (default: the "
                                               "folder's name)."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace a non-empty output."),
    config_file: Path | None = CONFIG_OPTION,
) -> None:
    """Import a folder in the authors' layout (their released dataset) as a labels/1 dataset."""
    from paintlabel.label.authors import import_authors

    summary = import_authors(layered(ImportAuthorsConfig, ctx, config_file))
    typer.echo(summary.line())
