"""``paintlabel view`` of a training run: the run logs its own recording (``train.rrd``) as it
trains, so the viewer shows that file as it is."""

from __future__ import annotations

from pathlib import Path

from paintlabel.errors import PaintlabelError
from paintlabel.rerun.viewer import Viewer


def is_run(path: Path) -> bool:
    return path.is_dir() and ((path / "metrics.json").is_file()
                              or (path / "train.rrd").is_file())


def run_recording(run: Path) -> Path:
    recorded = run / "train.rrd"
    if not recorded.is_file():
        raise PaintlabelError("the run has no train.rrd (trained by an older paintlabel, or "
                              "still starting)", run)
    return recorded


VIEWERS = (Viewer("run", is_run, recording_of=run_recording),)
