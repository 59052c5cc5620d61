"""``paintlabel label FRAMES_DIR... --out DATASET_DIR``."""

from __future__ import annotations

from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    app.command("label")(label_command)


def label_command(
    frames: list[Path] | None = typer.Argument(
        None, help="frames/1 folders from `paintlabel extract`, or a folder of them "
                   "(default: datasets/sim/frames)."),
    out: Path | None = typer.Option(
        None, "--out", "-o", help="Dataset folder to write (default: <workspace>/labels)."),
    paint: str = typer.Option(
        "authors", help="Paint thresholds: 'authors' (the paper's), 'sim' (tuned for "
                        "`paintlabel simulate`) or a TOML file."),
    block_seconds: float = typer.Option(5.0, help="Length of the time blocks dealt 4:1:1 to "
                                                  "train / validation / test."),
    guard_seconds: float = typer.Option(0.5, help="Gap left out around each border between "
                                                  "blocks of different splits."),
    seed: int = typer.Option(0, help="Seed of the block deal: same seed, same bytes."),
    workers: int = typer.Option(1, help="Processes labelling captures (output identical)."),
    engine: str = typer.Option("local", help="'local' or 'ray' (a Ray Data pipeline; "
                                             "pip install 'paintlabel[ray]')."),
    preview: int = typer.Option(0, help="Write N overlay PNGs and per-class pixel counts "
                                        "instead of the dataset (to tune thresholds)."),
    name: str | None = typer.Option(None, help="Dataset name on the card (default: folder)."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace a non-empty output."),
    rrd: Path | None = typer.Option(None, help="Also write a Rerun recording (.rrd) here."),
) -> None:
    """Label painted-cloth frames with HSV thresholds into a train/validation/test dataset."""
    from paintlabel.label import LabelConfig, SplitRule, label

    config = LabelConfig(frames=list(frames or []), out=out, paint=paint,
                         split=SplitRule(block_seconds, guard_seconds, seed), workers=workers,
                         engine=engine, preview=preview, overwrite=overwrite, rrd=rrd,
                         name=name)
    summary = label(config)
    for warning in summary.warnings:
        typer.echo(f"paintlabel: warning: {warning}", err=True)
    if summary.preview_lines is not None:
        for text in summary.preview_lines:
            typer.echo(text.replace(",", "\t"))
    typer.echo(summary.line())
