"""``paintlabel eval-grasp``."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import typer

from paintlabel.cli.options import CONFIG_OPTION, layered
from paintlabel.eval_grasp.config import EvalGraspConfig

_DEFAULT = EvalGraspConfig()


def eval_grasp_command(
    ctx: typer.Context,
    segmenter: str = typer.Option(
        _DEFAULT.segmenter, help="Maps for ours and the ablations: 'shipped' (the model in the "
                                 "package), 'oracle' (the simulator's ground truth) or a "
                                 "paintlabel train run / model folder."),
    task: Literal["edges", "corners"] = typer.Option(_DEFAULT.task, help="edges or corners."),
    methods: str = typer.Option(
        _DEFAULT.methods, help="'all' (every method that does the task) or a comma list: ours, "
                               "canny-depth, segment-edge, canny-color, harris-depth, "
                               "harris-color, no-direction-prediction, "
                               "no-directional-uncertainty."),
    trials: int = typer.Option(_DEFAULT.trials, help="Trials (the paper: 3)."),
    attempts: int = typer.Option(_DEFAULT.attempts,
                                 help="Attempts per trial and method (the paper: 10)."),
    seed: int = typer.Option(_DEFAULT.seed, help="Seed: the same seed drops the same cloths."),
    workers: int = typer.Option(_DEFAULT.workers,
                                help="Processes running attempts (results identical to 1)."),
    engine: Literal["processes", "ray"] = typer.Option(
        _DEFAULT.engine, help="'processes', or 'ray' (attempts as Ray tasks)."),
    out: Path | None = typer.Option(None, "--out", "-o",
                                    help="Output folder [default: datasets/sim/eval/"
                                         "<segmenter>-<task>]."),
    rrd: bool = typer.Option(False, "--rrd", help="Log each attempt to Rerun: OUT/rrd/."),
    resume: bool = typer.Option(False, "--resume",
                                help="Continue an interrupted run from its finished attempts."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace an existing output."),
    pinch: Literal["friction", "attached"] = typer.Option(
        _DEFAULT.pinch, help="What holds the cloth in the lift: 'attached' (the cloth between "
                             "the closed pads follows them; every published figure) or "
                             "'friction' (the pads alone, physical; 3x slower)."),
    replan: bool = typer.Option(_DEFAULT.replan, "--replan/--no-replan",
                                help="Re-plan an unreachable grasp once with the next-best."),
    cloth_size_m: float = typer.Option(_DEFAULT.cloth_size_m, "--cloth-size",
                                       help="Side of the square cloth in metres."),
    cloth_color: str = typer.Option(_DEFAULT.cloth_color, help="Cloth color (#RRGGBB)."),
    cloth_young: float = typer.Option(_DEFAULT.cloth_young,
                                      help="Cloth stiffness: Young's modulus in Pa."),
    vertices: int = typer.Option(_DEFAULT.vertices, help="Cloth vertices per side."),
    rig: Literal["authors", "recordings"] = typer.Option(
        _DEFAULT.rig, help="The camera: 'authors' (the table 0.606 m from the color camera; "
                           "the baselines on the authors' input, depth registered into the "
                           "720p color camera and cropped) or 'recordings' (paintlabel "
                           "simulate's rig, 0.7 m; every method on the depth camera's pixels)."),
    sleep: bool = typer.Option(_DEFAULT.sleep, "--sleep/--no-sleep",
                               help="Let MuJoCo stop simulating the dropped cloth while it is "
                                    "at rest, until the arm touches it (faster, same physics)."),
    config_file: Path | None = CONFIG_OPTION,
) -> None:
    """Run the paper's grasp experiments on a simulated Sawyer: drop the unpainted cloth, let
    each method choose a grasp, execute the sliding pinch, lift 30 cm and judge."""
    from paintlabel.eval_grasp import eval_grasp

    summary = eval_grasp(layered(EvalGraspConfig, ctx, config_file))
    typer.echo(summary.line())
