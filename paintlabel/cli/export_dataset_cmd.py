"""``paintlabel export-dataset DATASET --layout authors --out DIR``."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import typer

from paintlabel.cli.options import CONFIG_OPTION, layered
from paintlabel.label.authors.config import ExportDatasetConfig

_DEFAULT = ExportDatasetConfig()


def export_dataset_command(
    ctx: typer.Context,
    dataset: Path | None = typer.Argument(None, help="A labels/1 dataset folder "
                                                     "(paintlabel label)."),
    layout: Literal["authors"] = typer.Option(
        _DEFAULT.layout, help="'authors': their released dataset's flat folder, which their "
                              "training code reads."),
    out: Path | None = typer.Option(None, "--out", "-o", help="Folder to write."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace a non-empty output."),
    config_file: Path | None = CONFIG_OPTION,
) -> None:
    """Write a labels/1 dataset in another layout (ids in split order, depth in metres)."""
    from paintlabel.label.authors import export_dataset

    summary = export_dataset(layered(ExportDatasetConfig, ctx, config_file))
    for warning in summary.warnings:
        typer.echo(f"paintlabel: warning: {warning}", err=True)
    typer.echo(summary.line())
