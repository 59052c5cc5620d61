"""``paintlabel predict INPUT [--model MODEL]``."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import typer

from paintlabel.cli.options import CONFIG_OPTION, typed_options
from paintlabel.errors import PaintlabelError
from paintlabel.predict.config import PredictConfig


def predict_command(
    ctx: typer.Context,
    source: Path | None = typer.Argument(
        None, metavar="INPUT", show_default=False,
        help="frames folder, labels/1 dataset, .mkv recording or a 16-bit depth PNG."),
    old_input: Path | None = typer.Argument(None, hidden=True, show_default=False,
                                            metavar="OLD_FORM_INPUT"),
    model: Path | None = typer.Option(
        None, "--model", "-m", show_default=False,
        help="A run folder (paintlabel train) or a model folder (model.onnx + onnx.json, "
             "no PyTorch needed); default: the model shipped in paintlabel."),
    out: Path | None = typer.Option(None, "--out", "-o",
                                    help="Folder for maps, grasps, overlays (required)."),
    device: Literal["cpu", "cuda"] = typer.Option("cpu", help="cpu or cuda."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace a non-empty output."),
    rrd: Path | None = typer.Option(None, help="Also write a Rerun recording (.rrd) here."),
    config_file: Path | None = CONFIG_OPTION,
) -> None:
    """Run a trained segmenter on depth and select a grasp per capture.

    The old form 'paintlabel predict RUN INPUT' still works: it is 'predict INPUT --model RUN'.
    """
    from paintlabel.config import load_config, override
    from paintlabel.predict.stage import predict

    typed = typed_options(ctx)
    if "old_input" in typed:  # the old form: predict RUN INPUT
        if "model" in typed:
            raise PaintlabelError("two models given: use 'predict INPUT --model MODEL' (or the "
                                  "old form 'predict RUN INPUT', without --model)")
        typed["model"], typed["source"] = typed.pop("source"), typed.pop("old_input")
    config = PredictConfig() if config_file is None else load_config(PredictConfig, config_file)
    # PyTorch only where the model needs it: a model folder runs in ONNX Runtime
    typer.echo(predict(override(config, typed)).line())
