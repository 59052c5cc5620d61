"""``paintlabel train`` / ``predict`` / ``export``: the cloth-region segmenter (needs the
``train`` extra: torch). The U-Net sees depth alone and finds corners, outer edges and inner
edges; see :mod:`paintlabel.train.loop` for the run folder it writes."""

from paintlabel.train.config import PRESETS, NetworkConfig, Preprocess, TrainConfig, preset_config

__all__ = ["PRESETS", "NetworkConfig", "Preprocess", "TrainConfig", "preset_config"]
