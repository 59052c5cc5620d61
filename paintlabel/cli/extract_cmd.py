"""``paintlabel extract REC.mkv``."""

from __future__ import annotations

from pathlib import Path

import typer

from paintlabel.cli.options import CONFIG_OPTION, layered
from paintlabel.extract.config import ExtractConfig

_DEFAULT = ExtractConfig()


def extract_command(
    ctx: typer.Context,
    recording: Path | None = typer.Argument(
        None, help="Azure Kinect recording (.mkv, k4arecorder); or 'recording' in --config."),
    out: Path | None = typer.Option(
        None, "--out", "-o",
        help="Output folder (default: <workspace>/frames/<name>, where <workspace> is the "
             "folder above the recording's 'recordings' folder, else datasets/<stem>)."),
    name: str | None = typer.Option(None, help="Recording id (default: the file stem); also "
                                               "the frames folder's name."),
    every: int = typer.Option(_DEFAULT.every, help="Keep every N-th capture."),
    start_s: float | None = typer.Option(None, "--start",
                                         help="Start time, seconds from the recording start."),
    end_s: float | None = typer.Option(None, "--end", help="End time in seconds (exclusive)."),
    ir: bool = typer.Option(False, "--ir", help="Also extract the IR track."),
    workers: int = typer.Option(_DEFAULT.workers, help="Encoding threads (output identical "
                                                       "to 1)."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace a non-empty output folder."),
    rrd: Path | None = typer.Option(None, help="Also write a Rerun recording (.rrd) here."),
    config_file: Path | None = CONFIG_OPTION,
) -> None:
    """Read an Azure Kinect recording (as the SDK's playback does) into frames Parquet."""
    from paintlabel.extract import extract

    summary = extract(layered(ExtractConfig, ctx, config_file))
    for warning in summary.warnings:
        typer.echo(f"paintlabel: warning: {warning}", err=True)
    typer.echo(summary.line())
