"""``paintlabel grasp DATASET_DIR --index N --out x.png``."""

from __future__ import annotations

import json
from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    app.command("grasp")(grasp_command)


def grasp_command(
    dataset: Path = typer.Argument(..., help="A labels/1 dataset (paintlabel label)."),
    index: int = typer.Option(0, help="Capture number within the split (0-based)."),
    split: str = typer.Option("test", help="train, validation or test."),
    method: str = typer.Option("ours", help="ours, canny-depth, segment-edge, canny-color, "
                                            "harris-depth, harris-color, "
                                            "no-direction-prediction, "
                                            "no-directional-uncertainty."),
    task: str = typer.Option("edges", help="edges or corners."),
    seed: int = typer.Option(0, help="Seed of the methods that pick at random."),
    out: Path = typer.Option(Path("grasp.png"), "--out", "-o",
                             help="Figure to write (PNG): overlay + score map."),
    rrd: Path | None = typer.Option(None, help="Also write a Rerun recording (.rrd) here."),
) -> None:
    """Run a grasp method on one labelled capture (ground-truth masks stand in for the
    network) and draw the paper's Fig. 1-style overlay beside the uncertainty map."""
    from paintlabel.errors import PaintlabelError
    from paintlabel.grasp import METHODS, run_method
    from paintlabel.grasp.dataset import read_capture
    from paintlabel.grasp.figure import grasp_figure
    from paintlabel.io.atomic import atomic_write_bytes
    from paintlabel.io.png import encode_png

    if method not in METHODS:
        raise PaintlabelError(f"unknown --method {method!r} (known: {', '.join(METHODS)})")
    if task not in ("edges", "corners"):
        raise PaintlabelError(f"--task must be edges or corners (got {task!r})")
    if index < 0:
        raise PaintlabelError(f"--index must not be negative (got {index})")
    capture = read_capture(dataset, split, index)
    grasp = run_method(method, capture.observation, task=task, seed=seed)
    figure = grasp_figure(capture.observation, grasp)
    atomic_write_bytes(out, encode_png(figure))
    if rrd is not None:
        from paintlabel.grasp.rerun_grasp import log_grasp

        log_grasp(rrd, capture, grasp, figure)
    body = {"recording": capture.recording, "capture_index": capture.capture_index,
            "split": split, "index": index, **grasp.to_dict()}
    typer.echo(json.dumps(body))
