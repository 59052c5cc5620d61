"""``paintlabel train``, ``paintlabel predict`` and ``paintlabel export``."""

from __future__ import annotations

from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    app.command("train")(train_command)
    app.command("predict")(predict_command)
    app.command("export")(export_command)


def _need_torch() -> None:
    try:
        import torch  # noqa: F401
    except ImportError:
        from paintlabel.errors import PaintlabelError

        raise PaintlabelError("this command needs PyTorch: pip install torch "
                              "(or pip install 'paintlabel[train]')") from None


def _crop(text: str | None):
    if text is None:
        return None
    from paintlabel.errors import PaintlabelError

    if text.lower() == "none":
        return "none"
    try:
        values = tuple(int(v) for v in text.split(","))
    except ValueError:
        raise PaintlabelError(f"--crop must be TOP,LEFT,HEIGHT,WIDTH or none (got {text!r})"
                              ) from None
    if len(values) != 4:
        raise PaintlabelError(f"--crop must be TOP,LEFT,HEIGHT,WIDTH or none (got {text!r})")
    return values


def train_command(
    dataset: Path = typer.Argument(Path("datasets/sim/labels"),
                                   help="A labels/1 dataset (paintlabel label)."),
    out: Path | None = typer.Option(None, "--out", "-o",
                                    help="Run folder (default: <workspace>/runs/<preset>)."),
    preset: str = typer.Option("authors", help="'authors' (16..256, same padding) or "
                                               "'paper' (64..1024, unpadded)."),
    config_file: Path | None = typer.Option(None, "--config", help="JSON or TOML settings."),
    epochs: int | None = typer.Option(None, help="Epochs (preset: 250)."),
    batch_size: int | None = typer.Option(None, help="Batch size (preset: 8)."),
    lr: float | None = typer.Option(None, help="Adam learning rate (authors 1e-3, paper 1e-5)."),
    lr_step: int | None = typer.Option(None, help="StepLR period in epochs (30)."),
    lr_gamma: float | None = typer.Option(None, help="StepLR factor (0.5)."),
    width: int | None = typer.Option(None, help="Channels of the first level."),
    depth: int | None = typer.Option(None, help="Down/up steps (4)."),
    crop: str | None = typer.Option(None, help="Workspace crop TOP,LEFT,HEIGHT,WIDTH in depth "
                                               "pixels, or none."),
    stride: int | None = typer.Option(None, help="Subsampling after the crop (2)."),
    no_augment: bool = typer.Option(False, "--no-augment", help="No flips or rotations."),
    seed: int = typer.Option(0, help="Seed: same seed, same run."),
    device: str = typer.Option("cpu", help="cpu or cuda (mixed precision on CUDA)."),
    loader_workers: int = typer.Option(2, help="DataLoader worker processes."),
    max_batches: int | None = typer.Option(None, help="At most this many batches per epoch."),
    resume: bool = typer.Option(False, "--resume", help="Continue the run in --out."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Start the run in --out anew."),
) -> None:
    """Train the cloth-region U-Net on depth alone (torchrun runs it distributed)."""
    _need_torch()
    from dataclasses import replace

    from paintlabel.train.config import NetworkConfig, Preprocess, load_config_file, preset_config
    from paintlabel.train.loop import train

    config = preset_config(preset, epochs=epochs, batch_size=batch_size, learning_rate=lr,
                           lr_step_epochs=lr_step, lr_gamma=lr_gamma)
    if config_file is not None:
        config = load_config_file(config_file, config)
    network = config.network
    network = NetworkConfig(width or network.base_channels, depth or network.depth,
                            network.padding)
    pre = config.preprocess
    crop_value = _crop(crop)
    pre = Preprocess(pre.crop if crop_value is None else (None if crop_value == "none"
                                                           else crop_value),
                     stride or pre.stride)
    run = out if out is not None else _default_run(dataset, preset)
    config = replace(config, dataset=dataset, out=run, network=network, preprocess=pre,
                     augment=config.augment and not no_augment, seed=seed, device=device,
                     loader_workers=loader_workers, resume=resume, overwrite=overwrite,
                     max_batches=max_batches)
    summary = train(config)
    import os

    if int(os.environ.get("RANK", "0")) == 0:
        typer.echo(summary.line())


def _default_run(dataset: Path, preset: str) -> Path:
    """``<workspace>/runs/<preset>`` beside the dataset (``<workspace>/labels``)."""
    return Path(dataset).parent / "runs" / preset


def predict_command(
    run: Path = typer.Argument(..., help="A run folder (paintlabel train)."),
    source: Path = typer.Argument(..., help="frames/1 folder, labels/1 dataset, .mkv "
                                            "recording or a 16-bit depth PNG."),
    out: Path = typer.Option(..., "--out", "-o", help="Folder for maps, grasps, overlays."),
    device: str = typer.Option("cpu", help="cpu or cuda."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace a non-empty output."),
    rrd: Path | None = typer.Option(None, help="Also write a Rerun recording (.rrd) here."),
) -> None:
    """Run a trained segmenter on depth and select a grasp per capture."""
    _need_torch()
    from paintlabel.train.predict import predict

    typer.echo(predict(run, source, out, overwrite, rrd, device).line())


def export_command(
    run: Path = typer.Argument(..., help="A run folder (paintlabel train)."),
) -> None:
    """Write RUN/model.onnx from the run's best weights."""
    _need_torch()
    from paintlabel.train.export import export_onnx

    typer.echo(f"wrote {export_onnx(run)}")
