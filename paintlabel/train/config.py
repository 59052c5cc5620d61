"""Settings of the segmenter: network, preprocessing and training, with the presets.

``cpu`` (the default, TrainConfig's own defaults) is the authors' network with the recipe
that learned fastest on a 2-core CPU in docs/experiments.md: height-above-table input,
one-cycle learning rate per batch, BCE plus a Dice term, bfloat16 autocast.
``authors`` is the network the authors released (channels 16..256, same padding, Adam 1e-3,
StepLR(30, 0.5), 250 epochs); ``paper`` is what the paper's appendix describes (a U-Net of
64..1024 channels with unpadded convolutions, Adam 1e-5). Every setting can be overridden
on the command line or in a JSON/TOML config file (paintlabel.config: preset < file < flags).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from paintlabel import workspace
from paintlabel.config import check_bounds, from_table, setting, to_table
from paintlabel.errors import PaintlabelError
from paintlabel.workspace import DEFAULT_LABELS

# The simulated scene's workspace in NFOV_UNBINNED depth pixels: the authors' 510 x 486
# crop, centred on the table under the camera; stride 2 gives their 255 x 243 input.
DEFAULT_CROP = (45, 65, 486, 510)  # top, left, height, width


@dataclass(frozen=True)
class Preprocess:
    crop: tuple[int, int, int, int] | None = DEFAULT_CROP  # None: the whole image
    stride: int = setting(2, ge=1)
    # "minmax": each image min-max scaled to [0, 1] (the authors'); "height": height above
    # the table in units of HEIGHT_SCALE_MM, the table taken as the crop's median depth (the
    # cloth covers well under half the workspace) - a 2 mm step is the same input in every
    # image, however high the cloth's highest fold
    normalize: Literal["minmax", "height"] = "height"

    def validate(self) -> None:
        check_bounds(self)
        if self.crop is not None and (len(self.crop) != 4 or min(self.crop[2:]) < 16
                                      or min(self.crop[:2]) < 0):
            raise PaintlabelError(f"crop must be top, left, height, width with a size of at "
                                  f"least 16 pixels (got {self.crop})")


@dataclass(frozen=True)
class NetworkConfig:
    base_channels: int = setting(16, ge=1, flag="--width")
    depth: int = setting(4, ge=1, le=6)  # down (and up) steps
    padding: Literal["same", "valid"] = "same"  # "valid": the paper's unpadded U-Net
    # "transposed": the authors' 2 x 2 transposed convolutions; "nearest": a 1 x 1 convolution
    # and nearest x 2 (faster in int8 on a CPU; paintlabel.train.unet)
    upsampling: Literal["transposed", "nearest"] = "transposed"

    def validate(self) -> None:
        check_bounds(self)  # the Literal fields too (padding, upsampling)


@dataclass(frozen=True)
class TrainConfig:
    dataset: Path = DEFAULT_LABELS
    out: Path | None = None  # default <workspace>/runs/<preset> (paintlabel.workspace)
    preset: Literal["cpu", "authors", "paper"] = "cpu"
    network: NetworkConfig = field(default_factory=NetworkConfig)
    preprocess: Preprocess = field(default_factory=Preprocess)
    batch_size: int = setting(8, ge=1)
    epochs: int = setting(24, ge=1)
    learning_rate: float = setting(3e-3, gt=0, flag="--lr")
    lr_step_epochs: int = setting(30, ge=1, flag="--lr-step")
    lr_gamma: float = setting(0.5, gt=0, flag="--lr-gamma")
    # "step": StepLR per epoch (the authors'); "onecycle" / "cosine": per batch, over the run
    lr_schedule: Literal["step", "onecycle", "cosine"] = "onecycle"
    optimizer: Literal["adam", "adamw"] = "adam"
    weight_decay: float = setting(0.0, ge=0)
    pos_weight: float = setting(20.0, gt=0)
    dice_weight: float = setting(1.0, ge=0)  # + this times the soft Dice loss per class
    precision: Literal["auto", "fp32", "bf16"] = "bf16"  # auto: fp16 autocast on CUDA only
    compile: bool = False  # torch.compile the network for training
    augment: bool = True
    flip_probability: float = setting(0.5, ge=0, le=1)
    rotate_probability: float = setting(0.5, ge=0, le=1)
    rotate_degrees: float = setting(30.0, ge=0, le=180)
    seed: int = 0
    device: Literal["cpu", "cuda"] = "cpu"
    loader_workers: int = setting(2, ge=0)
    # a run folder (its model.pt) whose weights start this run instead of random ones: a warm
    # start, e.g. on a larger dataset; the network must be the same. The optimiser and the
    # schedule start anew (a checkpoint's are for another dataset's steps). --resume
    # ignores it: the checkpoint holds the weights
    init_from: Path | None = None
    resume: bool = False
    # with resume: no more epochs — the run ends where its checkpoint stands (its best weights
    # scored, the operating point chosen, metrics.json and the ONNX written), for a long run
    # stopped early (Ctrl-C, a time limit) that should be used as it is
    finish: bool = False
    overwrite: bool = False
    rrd_captures: int = setting(3, ge=0)  # validation captures shown in Rerun each epoch
    progress: bool = True
    max_batches: int | None = setting(None, ge=1)  # per epoch; for quick checks

    def out_in(self, workspace_dir: Path, table: str | None = None) -> Path:
        """The run folder in a pipeline's workspace: ``runs/<preset>`` (a table named other
        than ``train``: ``runs/<table>``)."""
        return workspace.run_in(workspace_dir, table or self.preset)

    def validate(self) -> None:
        if self.finish and not self.resume:
            raise PaintlabelError("--finish ends a run from its checkpoint: give --resume too")
        if self.resume and self.overwrite:  # before anything about the run to resume
            raise PaintlabelError("--resume and --overwrite exclude each other: --resume "
                                  "continues the run in --out, --overwrite starts it anew")
        self.network.validate()
        self.preprocess.validate()
        check_bounds(self)
        choices = {"lr_schedule": ("step", "onecycle", "cosine"),
                   "optimizer": ("adam", "adamw"), "precision": ("auto", "fp32", "bf16")}
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise PaintlabelError(f"{name} must be one of {', '.join(allowed)} (got "
                                      f"{getattr(self, name)!r})")

    def to_dict(self) -> dict:
        return to_table(self)


PRESETS = {
    # the default (TrainConfig's own defaults): the recipe the measured experiments of
    # docs/experiments.md chose for a 2-core CPU
    "cpu": dict(),
    # the authors' release and the paper's appendix, as they were: min-max input, Adam with
    # StepLR(30, 0.5) per epoch, the BCE alone, float32 on the CPU
    "authors": dict(network=NetworkConfig(16, 4, "same"), preprocess=Preprocess(
        normalize="minmax"), learning_rate=1e-3, epochs=250, lr_schedule="step",
        lr_step_epochs=30, lr_gamma=0.5, batch_size=8, dice_weight=0.0, precision="auto"),
    "paper": dict(network=NetworkConfig(64, 4, "valid"), preprocess=Preprocess(
        normalize="minmax"), learning_rate=1e-5, epochs=250, lr_schedule="step",
        lr_step_epochs=30, lr_gamma=0.5, batch_size=8, dice_weight=0.0, precision="auto"),
}


def preset_config(name: str, **overrides) -> TrainConfig:
    if name not in PRESETS:
        raise PaintlabelError(f"unknown --preset {name!r} (known: {', '.join(PRESETS)})")
    values = {**PRESETS[name], **{k: v for k, v in overrides.items() if v is not None}}
    return TrainConfig(preset=name, **values)


# settings added after run folders were first written, each with the value that does what a
# folder written before it did (a saved config holds every setting there was)
SAVED_BEFORE = {"lr_schedule": "step", "optimizer": "adam", "weight_decay": 0.0,
                "dice_weight": 0.0, "precision": "auto", "compile": False}
PREPROCESS_SAVED_BEFORE = {"normalize": "minmax"}



def preset_of_table(table: dict) -> TrainConfig:
    """The preset a settings table (a pipeline's ``[train]``) is laid over: its ``preset``
    key, else the default preset."""
    return preset_config(str(table.get("preset", TrainConfig.preset)))


def saved_preprocess(table: dict) -> dict:
    """A saved preprocess table (a run's, a model folder's), completed as it was meant."""
    return {**PREPROCESS_SAVED_BEFORE, **table} if isinstance(table, dict) else table


def from_dict(body: dict, base: TrainConfig | None = None, source: str = "config") -> TrainConfig:
    """The config a run saved (its config.json, model.pt, checkpoint): the one config loader,
    so unknown keys, wrong types and out-of-range values are refused naming the key; a
    setting the run predates gets the value it trained with (SAVED_BEFORE)."""
    body = {**SAVED_BEFORE, **body}
    if "preprocess" in body:
        body["preprocess"] = saved_preprocess(body["preprocess"])
    return from_table(TrainConfig, body, source, base)


CALIBRATION_CAPTURES = 32  # export --int8: enough captures for stable MinMax ranges


@dataclass
class ExportConfig:
    # a paintlabel train run folder; required. With int8, any model folder will do (the
    # shipped models have no run folder)
    run: Path | None = None
    int8: bool = False  # also write an int8 model folder (paintlabel.predict.quantize)
    calibration: Path | None = None  # int8: the labels/1 dataset whose train split calibrates
    # int8: at most this many calibration captures, evenly spaced over the train split
    calibration_captures: int = setting(CALIBRATION_CAPTURES, ge=1)
    out: Path | None = None  # int8: the int8 model folder (default RUN/int8)
    overwrite: bool = False  # int8: replace a non-empty out

    def int8_out(self) -> Path:
        return self.out if self.out is not None else Path(self.run) / "int8"

    def validate(self) -> None:
        if self.run is None:
            raise PaintlabelError("no run given (the RUN argument, or 'run' in the --config "
                                  "file)")
        if self.int8 and self.calibration is None:
            raise PaintlabelError("--int8 needs --calibration LABELS (a labels/1 dataset "
                                  "whose train captures set the int8 ranges)")
        if not self.int8:
            given = [flag for flag, unset in (
                ("--calibration", self.calibration is None), ("--out", self.out is None),
                ("--calibration-captures", self.calibration_captures == CALIBRATION_CAPTURES),
                ("--overwrite", not self.overwrite)) if not unset]
            if given:
                raise PaintlabelError(f"{given[0]} is an --int8 option (without it, export "
                                      "writes RUN/model.onnx and RUN/onnx.json)")
        check_bounds(self)
