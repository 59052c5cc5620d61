"""Frames folders for the label tests: real recordings from our writer, run through extract."""

from __future__ import annotations

import pytest

from paintlabel.extract import ExtractConfig, extract


@pytest.fixture
def make_frames(make_recording, tmp_path):
    """``make_frames(name, captures=..., seed=...)`` -> a frames/2 folder (30 fps synthetic
    painted cloth, NFOV_2X2BINNED depth, MJPG 720p color)."""

    def build(name: str = "rec", captures: int = 30, seed: int = 0, **options):
        recording = make_recording(name, captures=captures, seed=seed, **options)
        out = tmp_path / "ws" / "frames" / name
        extract(ExtractConfig(recording=recording, out=out, progress=False))
        return out

    return build
