"""``paintlabel extract REC.mkv``."""

from __future__ import annotations

from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    app.command("extract")(extract_command)


def extract_command(
    recording: Path = typer.Argument(..., help="Azure Kinect recording (.mkv, k4arecorder)."),
    out: Path | None = typer.Option(
        None, "--out", "-o",
        help="Output folder (default: <workspace>/frames/<name>, see README)."),
    name: str | None = typer.Option(None, help="Recording id (default: the file stem)."),
    every: int = typer.Option(1, help="Keep every N-th capture."),
    start: float | None = typer.Option(None, help="Start time, seconds from the recording start."),
    end: float | None = typer.Option(None, help="End time in seconds (exclusive)."),
    ir: bool = typer.Option(False, "--ir", help="Also extract the IR track."),
    workers: int = typer.Option(1, help="Encoding threads (output identical to 1)."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace a non-empty output folder."),
    rrd: Path | None = typer.Option(None, help="Also write a Rerun recording (.rrd) here."),
) -> None:
    """Read an Azure Kinect recording (as the SDK's playback does) into frames/1 Parquet."""
    from paintlabel.extract import ExtractConfig, extract

    config = ExtractConfig(recording=recording, out=out, name=name, every=every,
                           start_s=start, end_s=end, ir=ir, workers=workers,
                           overwrite=overwrite, rrd=rrd)
    summary = extract(config)
    for warning in summary.warnings:
        typer.echo(f"paintlabel: warning: {warning}", err=True)
    typer.echo(summary.line())
