"""``paintlabel simulate``."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import typer

from paintlabel.cli.options import CONFIG_OPTION, layered
from paintlabel.simulate.config import SimulateConfig

_DEFAULT = SimulateConfig()


def simulate_command(
    ctx: typer.Context,
    out: Path = typer.Option(_DEFAULT.out, "--out", "-o",
                             help="Recording to write (.mkv); ground truth goes beside it "
                                  "as .truth.parquet."),
    seconds: float = typer.Option(_DEFAULT.seconds, help="Length of the recording in seconds."),
    fps: int = typer.Option(_DEFAULT.fps, help="Frame rate: 5, 15 or 30 (Azure Kinect rates)."),
    seed: int = typer.Option(_DEFAULT.seed, help="Seed: same seed and settings, same bytes."),
    paint: Literal["paper", "none"] = typer.Option(
        _DEFAULT.paint, help="'paper' (red corners, yellow outer and green inner edges) or "
                             "'none' (plain cloth)."),
    cloth_size_m: float = typer.Option(_DEFAULT.cloth_size_m, "--cloth-size",
                                       help="Side of the square cloth in metres."),
    cloth_color: str = typer.Option(_DEFAULT.cloth_color,
                                    help="Base color of the cloth (#RRGGBB)."),
    vertices: int = typer.Option(_DEFAULT.vertices, help="Cloth vertices per side (flex grid)."),
    ir: bool = typer.Option(_DEFAULT.ir, "--ir", help="Also write an IR track."),
    keep: Literal["all", "on_table"] = typer.Option(
        _DEFAULT.keep, help="Which frames become captures: 'all', or 'on_table' (only the "
                            "cloth let go and lying on the table, what a robot sees)."),
    workers: int = typer.Option(_DEFAULT.workers,
                                help="Processes simulating segments (output identical to 1)."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace existing outputs."),
    rrd: Path | None = typer.Option(None, help="Also write a Rerun recording (.rrd) here."),
    config_file: Path | None = CONFIG_OPTION,
) -> None:
    """Simulate a painted cloth being dropped, folded and crumpled under an Azure Kinect."""
    from paintlabel.simulate import simulate

    summary = simulate(layered(SimulateConfig, ctx, config_file))
    for reason in summary.reasons:
        typer.echo(f"paintlabel: warning: discarded an unstable episode ({reason})", err=True)
    typer.echo(summary.line())
