"""Settings of the segmenter: network, preprocessing and training, with the presets.

``authors`` is the network the authors released (channels 16..256, same padding, Adam 1e-3,
StepLR(30, 0.5), 250 epochs); ``paper`` is what the paper's appendix describes (a U-Net of
64..1024 channels with unpadded convolutions, Adam 1e-5). Every setting can be overridden
on the command line or in a JSON/TOML config file.
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path

from paintlabel.errors import PaintlabelError

# The simulated scene's workspace in NFOV_UNBINNED depth pixels: the authors' 510 x 486
# crop, centred on the table under the camera; stride 2 gives their 255 x 243 input.
DEFAULT_CROP = (45, 65, 486, 510)  # top, left, height, width


@dataclass(frozen=True)
class Preprocess:
    crop: tuple[int, int, int, int] | None = DEFAULT_CROP  # None: the whole image
    stride: int = 2

    def validate(self) -> None:
        if self.stride < 1:
            raise PaintlabelError(f"stride must be at least 1 (got {self.stride})")
        if self.crop is not None and (len(self.crop) != 4 or min(self.crop[2:]) < 16
                                      or min(self.crop[:2]) < 0):
            raise PaintlabelError(f"crop must be top, left, height, width with a size of at "
                                  f"least 16 pixels (got {self.crop})")


@dataclass(frozen=True)
class NetworkConfig:
    base_channels: int = 16
    depth: int = 4  # down (and up) steps
    padding: str = "same"  # "same" or "valid" (the paper's unpadded U-Net)

    def validate(self) -> None:
        if self.padding not in ("same", "valid"):
            raise PaintlabelError(f"padding must be 'same' or 'valid' (got {self.padding!r})")
        if not 1 <= self.depth <= 6 or self.base_channels < 1:
            raise PaintlabelError("network depth must be 1..6 and width at least 1")


@dataclass(frozen=True)
class TrainConfig:
    dataset: Path = Path("datasets/sim/labels")
    out: Path | None = None  # default <workspace>/runs/<preset>
    preset: str = "authors"
    network: NetworkConfig = field(default_factory=NetworkConfig)
    preprocess: Preprocess = field(default_factory=Preprocess)
    epochs: int = 250
    batch_size: int = 8
    learning_rate: float = 1e-3
    lr_step_epochs: int = 30
    lr_gamma: float = 0.5
    pos_weight: float = 20.0
    augment: bool = True
    flip_probability: float = 0.5
    rotate_probability: float = 0.5
    rotate_degrees: float = 30.0
    seed: int = 0
    device: str = "cpu"
    loader_workers: int = 2
    resume: bool = False
    overwrite: bool = False
    rrd_captures: int = 3  # validation captures shown in Rerun each epoch
    progress: bool = True
    max_batches: int | None = None  # per epoch; for quick checks

    def validate(self) -> None:
        self.network.validate()
        self.preprocess.validate()
        if self.epochs < 1 or self.batch_size < 1:
            raise PaintlabelError("--epochs and --batch-size must be at least 1")
        if self.learning_rate <= 0:
            raise PaintlabelError(f"--lr must be positive (got {self.learning_rate})")
        if self.device not in ("cpu", "cuda"):
            raise PaintlabelError(f"--device must be cpu or cuda (got {self.device!r})")
        if self.loader_workers < 0:
            raise PaintlabelError("--loader-workers must not be negative")

    def to_dict(self) -> dict:
        body = asdict(self)
        body["dataset"] = str(self.dataset)
        body["out"] = None if self.out is None else str(self.out)
        return body


PRESETS = {
    "authors": dict(network=NetworkConfig(16, 4, "same"), learning_rate=1e-3, epochs=250,
                    lr_step_epochs=30, lr_gamma=0.5, batch_size=8),
    "paper": dict(network=NetworkConfig(64, 4, "valid"), learning_rate=1e-5, epochs=250,
                  lr_step_epochs=30, lr_gamma=0.5, batch_size=8),
}


def preset_config(name: str, **overrides) -> TrainConfig:
    if name not in PRESETS:
        raise PaintlabelError(f"unknown --preset {name!r} (known: {', '.join(PRESETS)})")
    values = {**PRESETS[name], **{k: v for k, v in overrides.items() if v is not None}}
    return TrainConfig(preset=name, **values)


def from_dict(body: dict, base: TrainConfig | None = None, source: str = "config") -> TrainConfig:
    """A config from a dict (a run's config.json or a user's file): unknown keys refused."""
    base = base or TrainConfig()
    known = {f.name for f in fields(TrainConfig)}
    unknown = sorted(set(body) - known)
    if unknown:
        raise PaintlabelError(f"unknown setting {unknown[0]!r} in the training config", source)
    values = dict(body)
    if "network" in values:
        values["network"] = NetworkConfig(**values["network"])
    if "preprocess" in values:
        pre = dict(values["preprocess"])
        if pre.get("crop") is not None:
            pre["crop"] = tuple(pre["crop"])
        values["preprocess"] = Preprocess(**pre)
    for key in ("dataset", "out"):
        if values.get(key) is not None:
            values[key] = Path(values[key])
    try:
        return replace(base, **values)
    except TypeError as exc:
        raise PaintlabelError(f"bad training config ({exc})", source) from None


def load_config_file(path: Path, base: TrainConfig) -> TrainConfig:
    try:
        text = Path(path).read_text()
        body = tomllib.loads(text) if str(path).endswith(".toml") else json.loads(text)
    except (OSError, ValueError) as exc:
        raise PaintlabelError(f"cannot read the training config ({exc})", path) from None
    return from_dict(body, base, str(path))
