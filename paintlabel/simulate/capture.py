"""One simulated state -> one capture's payloads and ground truth. Pure given the state:
the noise comes from a generator seeded by (seed, capture index), so any process renders
any capture to the same bytes."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from paintlabel.io.png import encode_png


@dataclass
class SimulatedCapture:
    index: int
    color_jpeg: bytes
    depth_mm: np.ndarray  # uint16
    ir: np.ndarray | None
    mask_png: bytes
    visible_png: bytes
    visible_fraction: float


def render_capture(renderer, frame, seed: int, with_ir: bool) -> SimulatedCapture:
    from sim_robot.sensor import kinect_color_jpeg, kinect_depth, kinect_ir

    rendered = renderer.render(frame.qpos, frame.light_gain)
    rng = np.random.default_rng([seed, frame.index])
    color = kinect_color_jpeg(rendered.color_rgb, rng)
    depth = kinect_depth(rendered.depth_m, rng)
    ir = kinect_ir(rendered.depth_m, rendered.visible, rng) if with_ir else None
    return SimulatedCapture(frame.index, color, depth, ir, encode_png(rendered.mask),
                            encode_png(rendered.visible),
                            float(np.count_nonzero(rendered.visible)) / rendered.visible.size)


# -- segments ------------------------------------------------------------------------
@dataclass(frozen=True)
class SegmentJob:
    """A stretch of the recording simulated on its own: from a fresh flat cloth, with its
    own seed (seed, segment). Segments are fixed by the recording, not by the number of
    workers, so any worker count gives the same bytes."""

    segment: int
    first_index: int
    frames: int
    seed: int
    fps: int
    with_ir: bool
    keep: str = "all"  # "on_table": only frames with the cloth let go, lying on the table


@dataclass
class SegmentResult:
    segment: int
    frames: list  # SimFrame, qpos dropped once rendered
    captures: list[SimulatedCapture]
    report: object  # SimulationReport


def simulate_segment(scene, renderer, job: SegmentJob,
                     progress: Callable[[int], None] | None = None) -> SegmentResult:
    """The segment's frames, each rendered as it is simulated; ``progress(1)`` after each
    capture (the stage's progress bar counts captures as they are made, not as a whole
    segment's are written)."""
    from sim_robot.episodes import SimulationReport, on_table, simulate_frames

    report = SimulationReport()
    frames, captures = [], []
    keep = on_table if job.keep == "on_table" else None
    for frame in simulate_frames(scene, job.frames, job.fps, [job.seed, job.segment], report,
                                 keep):
        frame.index += job.first_index
        captures.append(render_capture(renderer, frame, job.seed, job.with_ir))
        frame.qpos = None  # rendered: the main process needs only the vertices
        frames.append(frame)
        if progress is not None:
            progress(1)
    return SegmentResult(job.segment, frames, captures, report)


# -- worker processes --------------------------------------------------------------------
_WORKER: dict = {}


def init_worker(scene_config, progress=None) -> None:
    """``progress``: a multiprocessing queue that gets a 1 for every capture rendered."""
    from sim_robot.render import SceneRenderer
    from sim_robot.scene import ClothScene

    scene = ClothScene(scene_config)
    _WORKER["scene"], _WORKER["renderer"] = scene, SceneRenderer(scene)
    _WORKER["progress"] = progress


def segment_in_worker(job: SegmentJob) -> SegmentResult:
    queue = _WORKER.get("progress")
    return simulate_segment(_WORKER["scene"], _WORKER["renderer"], job,
                            None if queue is None else queue.put)
