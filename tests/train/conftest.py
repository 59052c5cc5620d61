"""A tiny labels/1 dataset (synthetic recordings -> extract -> label) and settings that
train a small network on it in seconds."""

from __future__ import annotations

from pathlib import Path

import pytest

pytest.importorskip("torch")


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


@pytest.fixture(scope="package")
def tiny_dataset(tmp_path_factory) -> Path:
    return make_tiny_dataset(tmp_path_factory.mktemp("train-ws"))


def tiny_config(dataset: Path, out: Path, **changes):
    from dataclasses import replace

    from paintlabel.train.config import NetworkConfig, Preprocess, preset_config

    config = preset_config("authors", epochs=2, batch_size=4)
    return replace(config, dataset=dataset, out=out, network=NetworkConfig(4, 2, "same"),
                   preprocess=Preprocess(crop=None, stride=4), loader_workers=0,
                   progress=False, rrd_captures=1, **changes)


@pytest.fixture(scope="package")
def run(tiny_dataset, tmp_path_factory):
    """One tiny run for the whole package: (run folder, TrainSummary). Tests that change
    files in it work on a copy."""
    from paintlabel.train.loop import train

    out = tmp_path_factory.mktemp("runs") / "tiny"
    summary = train(tiny_config(tiny_dataset, out))
    return out, summary
