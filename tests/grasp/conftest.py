"""A small simulated, labelled dataset for the grasp tests (real simulate -> extract ->
label, 8 captures)."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="package")
def simulated_dataset(tmp_path_factory):
    from paintlabel.extract import ExtractConfig, extract
    from paintlabel.label import LabelConfig, SplitRule, label
    from paintlabel.simulate import SimulateConfig, simulate

    root = tmp_path_factory.mktemp("grasp-ws")
    recording = root / "recordings" / "sim.mkv"
    simulate(SimulateConfig(out=recording, seconds=1.6, segment_seconds=0.8, seed=4,
                            progress=False))
    extract(ExtractConfig(recording=recording, out=root / "frames" / "sim", progress=False))
    out = root / "labels"
    label(LabelConfig(frames=[root / "frames"], out=out, paint="sim", progress=False,
                      split=SplitRule(block_seconds=0.2, guard_seconds=0.0)))
    return out
