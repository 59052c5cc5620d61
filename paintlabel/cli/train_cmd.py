"""``paintlabel train`` and ``paintlabel export``."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Literal

import typer

from paintlabel.cli.options import CONFIG_OPTION, layered, typed_options
from paintlabel.errors import PaintlabelError
from paintlabel.train.config import ExportConfig, TrainConfig

_DEFAULT = TrainConfig()
# options that set a setting of a nested table, or under another name
_NESTED = {"width": "network.base_channels", "depth": "network.depth",
           "upsampling": "network.upsampling", "crop": "preprocess.crop",
           "stride": "preprocess.stride", "lr": "learning_rate",
           "lr_step": "lr_step_epochs", "no_augment": "augment",
           "normalize": "preprocess.normalize"}


def _need_torch(command: str) -> None:
    """PyTorch importable, else the registry's one line naming the extra (``train needs
    torch: pip install 'paintlabel[train]'``), before anything imports it."""
    from dataclasses import replace

    from paintlabel.stages import BY_NAME

    replace(BY_NAME["train"], name=command).check_needs()


def _crop(text: str) -> tuple[int, int, int, int] | None:
    if text.lower() == "none":
        return None
    try:
        values = tuple(int(v) for v in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 4:
        raise PaintlabelError(f"--crop must be TOP,LEFT,HEIGHT,WIDTH or none (got {text!r})")
    return values  # type: ignore[return-value]


def train_command(
    ctx: typer.Context,
    dataset: Path = typer.Argument(_DEFAULT.dataset,
                                   help="A labels/1 dataset (paintlabel label)."),
    out: Path | None = typer.Option(None, "--out", "-o",
                                    help="Run folder (default: <workspace>/runs/<preset>)."),
    preset: Literal["cpu", "authors", "paper"] = typer.Option(
        _DEFAULT.preset, help="'cpu' (the authors' network with the recipe measured to learn "
                              "fastest on a CPU: height input, one-cycle LR, BCE + Dice, "
                              "bf16), 'authors' (16..256, same padding, StepLR) or 'paper' "
                              "(64..1024, unpadded, input mirror-padded for a full-size "
                              "output: ~25x the compute): the defaults that --config and "
                              "options refine."),
    epochs: int = typer.Option(_DEFAULT.epochs, help="Epochs."),
    batch_size: int = typer.Option(_DEFAULT.batch_size, help="Batch size."),
    lr: float = typer.Option(_DEFAULT.learning_rate,
                             help="Learning rate: the peak of onecycle/cosine (authors 1e-3, "
                                  "paper 1e-5)."),
    lr_schedule: Literal["step", "onecycle", "cosine"] = typer.Option(
        _DEFAULT.lr_schedule, help="step (StepLR per epoch), onecycle or cosine (per batch, "
                                   "over the whole run)."),
    lr_step: int = typer.Option(_DEFAULT.lr_step_epochs, help="StepLR period in epochs."),
    lr_gamma: float = typer.Option(_DEFAULT.lr_gamma, help="StepLR factor."),
    optimizer: Literal["adam", "adamw"] = typer.Option(_DEFAULT.optimizer, help="Optimiser."),
    weight_decay: float = typer.Option(_DEFAULT.weight_decay, help="Weight decay."),
    pos_weight: float = typer.Option(_DEFAULT.pos_weight,
                                     help="BCE weight of the positive pixels (paper 20)."),
    dice_weight: float = typer.Option(_DEFAULT.dice_weight,
                                      help="Weight of a soft Dice term added to the BCE."),
    precision: Literal["auto", "fp32", "bf16"] = typer.Option(
        _DEFAULT.precision, help="auto (fp16 autocast on CUDA, fp32 on CPU), fp32 or bf16 "
                                 "autocast."),
    compile: bool = typer.Option(False, "--compile",
                                 help="torch.compile the network (no faster on a 2-core CPU)."),
    normalize: Literal["minmax", "height"] = typer.Option(
        _DEFAULT.preprocess.normalize, help="Input: minmax per image (authors) or height "
                                            "above the table."),
    width: int = typer.Option(_DEFAULT.network.base_channels,
                              help="Channels of the first level (authors 16, paper 64)."),
    depth: int = typer.Option(_DEFAULT.network.depth, help="Down/up steps."),
    upsampling: Literal["transposed", "nearest"] = typer.Option(
        _DEFAULT.network.upsampling, help="Up-steps: transposed (the authors' 2 x 2 "
                                          "transposed convolutions) or nearest (1 x 1 "
                                          "convolution, nearest x 2: faster in int8)."),
    crop: str = typer.Option(",".join(map(str, _DEFAULT.preprocess.crop)),
                             help="Workspace crop TOP,LEFT,HEIGHT,WIDTH in depth pixels, or "
                                  "none."),
    stride: int = typer.Option(_DEFAULT.preprocess.stride, help="Subsampling after the crop."),
    no_augment: bool = typer.Option(False, "--no-augment", help="No flips or rotations."),
    seed: int = typer.Option(_DEFAULT.seed, help="Seed: same seed, same run."),
    device: Literal["cpu", "cuda"] = typer.Option(
        _DEFAULT.device, help="cpu or cuda (mixed precision on CUDA)."),
    loader_workers: int = typer.Option(_DEFAULT.loader_workers,
                                       help="DataLoader worker processes."),
    max_batches: int | None = typer.Option(None, help="At most this many batches per epoch."),
    init_from: Path | None = typer.Option(
        None, "--init-from", help="Start from the best weights of this run folder (same "
                                  "network) instead of random ones: a warm start, e.g. on "
                                  "more data; optimiser and schedule start anew."),
    resume: bool = typer.Option(False, "--resume",
                                help="Continue the run in --out from its checkpoint."),
    finish: bool = typer.Option(False, "--finish",
                                help="With --resume: no more epochs; score the best weights "
                                     "so far and write metrics.json and the ONNX (a run "
                                     "stopped early)."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Start the run in --out anew."),
    config_file: Path | None = CONFIG_OPTION,
) -> None:
    """Train the cloth-region U-Net on depth alone (torchrun runs it distributed)."""
    _need_torch("train")
    from paintlabel.config import from_table, override, read_config_file
    from paintlabel.train.config import PRESETS, preset_config
    from paintlabel.train.loop import train

    table = read_config_file(config_file) if config_file is not None else {}
    typed = typed_options(ctx, _NESTED, convert={"crop": _crop,
                                                 "no_augment": lambda value: not value})
    # the preset (typed, else the file's, else the default) gives the defaults, the file
    # refines them, the typed options win
    name = typed.get("preset", table.get("preset", _DEFAULT.preset))
    if name not in PRESETS:
        raise PaintlabelError(f"key 'preset': must be one of {', '.join(PRESETS)} (got "
                              f"{name!r})", config_file)
    config = override(from_table(TrainConfig, table, config_file, preset_config(name)), typed)
    summary = train(config)
    if int(os.environ.get("RANK", "0")) == 0:
        typer.echo(summary.line())


def export_command(
    ctx: typer.Context,
    run: Path | None = typer.Argument(
        None, help="A run folder (paintlabel train); with --int8 any model folder (model.onnx "
                   "+ onnx.json, e.g. paintlabel/models/sim-cloth-cpu)."),
    int8: bool = typer.Option(False, "--int8",
                              help="Also write an int8 model folder (ONNX Runtime static "
                                   "quantisation): ~2x faster on the CPU."),
    calibration: Path | None = typer.Option(
        None, help="--int8: a labels/1 dataset; its train captures set the int8 ranges."),
    calibration_captures: int = typer.Option(
        ExportConfig().calibration_captures,
        help="--int8: at most this many calibration captures, evenly spaced."),
    out: Path | None = typer.Option(None, "--out", "-o",
                                    help="--int8: the int8 model folder (default RUN/int8)."),
    overwrite: bool = typer.Option(False, "--overwrite",
                                   help="--int8: replace a non-empty --out."),
    config_file: Path | None = CONFIG_OPTION,
) -> None:
    """Write RUN/model.onnx (and onnx.json) from the run's best weights; --int8 also an int8
    model folder."""
    config = layered(ExportConfig, ctx, config_file)
    config.validate()
    # a model folder without model.pt (a shipped model) is quantised as it is: no torch
    if not config.int8 or (Path(config.run) / "model.pt").is_file():
        _need_torch("export")
        from paintlabel.train.export import export_onnx

        typer.echo(f"wrote {export_onnx(config.run)}")
    if config.int8:
        from paintlabel.predict.quantize import quantize_model_folder

        written = quantize_model_folder(config.run, config.int8_out(), config.calibration,
                                        config.calibration_captures,
                                        overwrite=config.overwrite)
        typer.echo(f"wrote {written} (int8)")
