"""``paintlabel grasp``: one method on one labelled capture, drawn as the paper's Fig. 1."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from paintlabel.grasp.config import GraspConfig


@dataclass
class GraspSummary:
    body: dict  # the grasp as JSON: where it came from, and the grasp record
    figure: Path
    rrd: Path | None = None
    warnings: list[str] = field(default_factory=list)

    def line(self) -> str:
        return json.dumps(self.body)

    def written(self) -> str:
        """Where the outputs went (the command prints it on stderr: stdout is the JSON)."""
        rrd = f"; Rerun recording: {self.rrd}" if self.rrd is not None else ""
        return f"figure: {self.figure}{rrd}"


def run(config: GraspConfig) -> GraspSummary:
    """Run ``config.method`` on the capture (ground-truth masks stand in for the network),
    write the overlay beside the uncertainty map to ``config.out`` and, if asked, a Rerun
    recording."""
    from paintlabel.grasp import run_method
    from paintlabel.grasp.dataset import read_capture
    from paintlabel.grasp.figure import grasp_figure
    from paintlabel.io.atomic import atomic_write_bytes
    from paintlabel.io.png import encode_png

    config.validate()
    capture = read_capture(config.dataset, config.split, config.index)
    grasp = run_method(config.method, capture.observation, task=config.task, seed=config.seed)
    figure = grasp_figure(capture.observation, grasp)
    atomic_write_bytes(config.out, encode_png(figure))
    if config.rrd is not None:
        from paintlabel.grasp.rerun_grasp import log_grasp

        log_grasp(config.rrd, capture, grasp)
    body = {"recording": capture.recording, "capture_index": capture.capture_index,
            "split": config.split, "index": config.index, **grasp.to_dict()}
    return GraspSummary(body, Path(config.out), config.rrd)
