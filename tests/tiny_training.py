"""A tiny labels/1 dataset (synthetic recording -> extract -> label) and settings that train
a small network on it in seconds: what the train and predict tests share (their fixtures,
``tiny_dataset`` and ``tiny_run``, are in tests/conftest.py)."""

from __future__ import annotations

from pathlib import Path


def make_tiny_dataset(root: Path) -> Path:
    """A labels/1 dataset of one synthetic 36-capture recording under ``root`` (frames in
    ``root/frames/tiny``, the recording in ``root/recordings/tiny.mkv``)."""
    from paintlabel.extract import ExtractConfig, extract
    from paintlabel.k4a.mkv_writer import RecordingLayout
    from paintlabel.label import LabelConfig, SplitRule, label
    from paintlabel.simulate.synthetic import (
        SyntheticSpec,
        default_calibration_text,
        write_synthetic_recording,
    )

    layout = RecordingLayout(calibration=default_calibration_text(),
                             depth_mode="NFOV_2X2BINNED")
    recording = write_synthetic_recording(root / "recordings" / "tiny.mkv",
                                          SyntheticSpec(captures=36, layout=layout, seed=3))
    extract(ExtractConfig(recording=recording, out=root / "frames" / "tiny", progress=False))
    out = root / "labels"
    label(LabelConfig(frames=[root / "frames"], out=out, paint="sim", progress=False,
                      split=SplitRule(block_seconds=0.1, guard_seconds=0.0)))
    return out


def tiny_config(dataset: Path, out: Path, **changes):
    """2 epochs of a 4-channel, depth-2 U-Net, uncropped at stride 4, batches of 4."""
    from dataclasses import replace

    from paintlabel.train.config import NetworkConfig, Preprocess, preset_config

    config = preset_config("authors", epochs=2, batch_size=4)
    return replace(config, dataset=dataset, out=out, network=NetworkConfig(4, 2, "same"),
                   preprocess=Preprocess(crop=None, stride=4), loader_workers=0,
                   progress=False, rrd_captures=1, **changes)
