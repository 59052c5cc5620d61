"""``paintlabel label FRAMES_DIR... --out DATASET_DIR``."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import typer

from paintlabel.cli.options import CONFIG_OPTION, layered
from paintlabel.label.config import LabelConfig

_DEFAULT = LabelConfig()
# the split rule's options are settings of the nested [split] table
_NESTED = {"block_seconds": "split.block_seconds", "guard_seconds": "split.guard_seconds",
           "seed": "split.seed"}


def label_command(
    ctx: typer.Context,
    frames: list[Path] | None = typer.Argument(
        None, help="frames folders from `paintlabel extract`, or a folder of them "
                   "(default: datasets/sim/frames)."),
    out: Path | None = typer.Option(
        None, "--out", "-o", help="Dataset folder to write (default: <workspace>/labels; "
                                  "with --preview <workspace>/labels-preview)."),
    paint: str | None = typer.Option(
        None, help="Paint thresholds: 'authors' (the paper's), 'sim' (tuned for "
                   "`paintlabel simulate`) or a TOML file (default: the paint file a "
                   "simulated recording carries, else 'authors')."),
    block_seconds: float = typer.Option(_DEFAULT.split.block_seconds,
                                        help="Length of the time blocks dealt 4:1:1 to train "
                                             "/ validation / test."),
    guard_seconds: float = typer.Option(_DEFAULT.split.guard_seconds,
                                        help="Gap left out around each border between blocks "
                                             "of different splits."),
    seed: int = typer.Option(_DEFAULT.split.seed,
                             help="Seed of the block deal: same seed, same bytes."),
    workers: int = typer.Option(_DEFAULT.workers,
                                help="Processes labelling captures (output identical)."),
    engine: Literal["local", "ray"] = typer.Option(
        _DEFAULT.engine, help="'local' or 'ray' (a Ray Data pipeline; needs "
                              "pip install 'paintlabel\\[ray]')."),
    preview: int = typer.Option(_DEFAULT.preview,
                                help="Write N overlay PNGs and per-class pixel counts instead "
                                     "of the dataset (to tune thresholds; a rerun replaces "
                                     "the last preview)."),
    name: str | None = typer.Option(None, help="Dataset name on the card (default: folder)."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace a non-empty output."),
    rrd: Path | None = typer.Option(None, help="Also write a Rerun recording (.rrd) here."),
    config_file: Path | None = CONFIG_OPTION,
) -> None:
    """Label painted-cloth frames with HSV thresholds into a train/validation/test dataset."""
    from paintlabel.label import label

    config = layered(LabelConfig, ctx, config_file, nested=_NESTED,
                     convert={"frames": lambda paths: list(paths or [])})
    summary = label(config)
    for warning in summary.warnings:
        typer.echo(f"paintlabel: warning: {warning}", err=True)
    if summary.preview_lines is not None:
        for text in summary.preview_lines:
            typer.echo(text.replace(",", "\t"))
    typer.echo(summary.line())
