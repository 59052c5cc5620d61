"""``paintlabel simulate``."""

from __future__ import annotations

from pathlib import Path

import typer

from paintlabel.simulate.config import DEFAULT_OUT


def register(app: typer.Typer) -> None:
    app.command("simulate")(simulate_command)


def simulate_command(
    out: Path = typer.Option(DEFAULT_OUT, "--out", "-o",
                             help="Recording to write (.mkv); ground truth goes beside it "
                                  "as .truth.parquet."),
    seconds: float = typer.Option(60.0, help="Length of the recording in seconds."),
    fps: int = typer.Option(5, help="Frame rate: 5, 15 or 30 (Azure Kinect rates)."),
    seed: int = typer.Option(0, help="Seed: same seed and settings, same bytes."),
    paint: str = typer.Option("paper", help="'paper' (red corners, yellow outer and green "
                                            "inner edges) or 'none' (plain cloth)."),
    cloth_size: float = typer.Option(0.305, help="Side of the square cloth in metres."),
    cloth_color: str = typer.Option("#ECECE8", help="Base color of the cloth (#RRGGBB)."),
    vertices: int = typer.Option(13, help="Cloth vertices per side (flex grid)."),
    ir: bool = typer.Option(False, "--ir", help="Also write an IR track."),
    workers: int = typer.Option(1, help="Processes simulating segments (output identical to 1)."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace existing outputs."),
    rrd: Path | None = typer.Option(None, help="Also write a Rerun recording (.rrd) here."),
) -> None:
    """Simulate a painted cloth being dropped, folded and crumpled under an Azure Kinect."""
    from paintlabel.simulate import SimulateConfig, simulate

    summary = simulate(SimulateConfig(
        out=out, seconds=seconds, fps=fps, seed=seed, paint=paint, cloth_size_m=cloth_size,
        cloth_color=cloth_color, vertices=vertices, ir=ir, workers=workers,
        overwrite=overwrite, rrd=rrd))
    for reason in summary.reasons:
        typer.echo(f"paintlabel: warning: discarded an unstable episode ({reason})", err=True)
    typer.echo(summary.line())
