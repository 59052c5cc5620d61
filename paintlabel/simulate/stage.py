"""The simulate stage: the recording's segments simulated and rendered here or in worker
processes, written in order through paintlabel's Matroska writer, ground truth beside it.

Besides k4arecorder's tags the recording carries, as file-level tags, what the later stages
cannot know of a simulated take: ``PAINTLABEL_PAINT_TOML``, the paint-threshold file that
labels it (the text of ``paint_sim.toml``; only when the cloth is painted), and
``PAINTLABEL_DEPTH_CAMERA_POSE``, the depth camera's pose in the world (JSON 4 x 4
camera -> world, row-major, metres; world z up, table top at z = 0)."""

from __future__ import annotations

import json
import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from tqdm import tqdm

from paintlabel import __version__
from paintlabel.errors import PaintlabelError
from paintlabel.k4a.mkv_writer import K4ARecordingWriter, RecordingLayout
from paintlabel.simulate.capture import (
    SegmentJob,
    SegmentResult,
    SimulatedCapture,
    init_worker,
    segment_in_worker,
    simulate_segment,
)
from paintlabel.simulate.config import SimulateConfig
from schemas.frames import CAMERA_POSE_TAG, PAINT_TAG
from schemas.truth import TRUTH_V1

START_US = 200_000  # first device timestamp, like a real recording's start offset
TRUTH_ROW_GROUP = 100


@dataclass
class SimulateSummary:
    out: Path
    truth: Path
    captures: int = 0
    episodes: int = 0
    discarded: int = 0
    kinds: dict[str, int] = field(default_factory=dict)
    reasons: list[str] = field(default_factory=list)
    seconds: float = 0.0
    frames_simulated: int = 0  # frame times simulated; more than captures with --keep on_table

    def line(self) -> str:
        kinds = ", ".join(f"{kind} {count}" for kind, count in sorted(self.kinds.items()))
        rate = self.captures / self.seconds if self.seconds > 0 else 0.0
        kept = ""
        if self.frames_simulated > self.captures:
            kept = (f"; kept {self.captures} of {self.frames_simulated} simulated frames, the "
                    "cloth on the table")
        return (f"simulated {self.captures} captures ({self.episodes} episodes: {kinds}; "
                f"{self.discarded} discarded as unstable{kept}) to {self.out} and "
                f"{self.truth.name} in {self.seconds:.1f} s ({rate:.2f} captures/s)")


def simulate(config: SimulateConfig) -> SimulateSummary:
    config.validate()
    from sim_robot.gl import check_gl

    check_gl()  # MuJoCo missing, a bad MUJOCO_GL, no GL library: one clear line
    from sim_robot.scene import ClothScene

    started = time.perf_counter()
    out, truth_path = Path(config.out), config.truth_path
    partial_mkv = out.with_name(f".{out.name}.partial")
    partial_truth = truth_path.with_name(f".{truth_path.name}.partial")
    scene_config = config.scene_config()
    scene = ClothScene(scene_config)
    rerun = _open_rerun(config, scene)
    summary = SimulateSummary(out=out, truth=truth_path)
    episode_keys: dict[tuple[int, int], int] = {}  # (segment, local episode) -> episode
    # counts captures as they are simulated and rendered (in this process or the workers),
    # not as each finished segment is written: its clock starts at the first capture
    bar = tqdm(total=config.captures, desc="simulate", unit="capture",
               disable=not config.progress, leave=False)
    progress = _Progress(bar, config.captures)
    try:
        with _Segments(config, scene, scene_config, progress) as segments, \
                K4ARecordingWriter(partial_mkv, _layout(config, scene)) as writer:
            truth = _TruthWriter(partial_truth, config, scene)
            period_us = 1_000_000 // config.fps
            for result in segments:
                _add_report(summary, result)
                for frame, capture in zip(result.frames, result.captures, strict=True):
                    key = (result.segment, frame.episode)
                    frame.episode = episode_keys.setdefault(key, len(episode_keys))
                    timestamp_us = START_US + frame.index * period_us
                    writer.write_capture(timestamp_us, color=capture.color_jpeg,
                                         depth=capture.depth_mm, ir=capture.ir)
                    truth.write(frame, capture, timestamp_us)
                    if rerun is not None:
                        rerun.capture(frame, capture, timestamp_us)
                    summary.captures += 1
            truth.close()
        partial_mkv.replace(out)
        partial_truth.replace(truth_path)
    except BaseException:
        partial_mkv.unlink(missing_ok=True)
        partial_truth.unlink(missing_ok=True)
        raise
    finally:
        bar.close()
        if rerun is not None:
            rerun.close()
    summary.seconds = time.perf_counter() - started
    return summary


def _add_report(summary: SimulateSummary, result: SegmentResult) -> None:
    report = result.report
    summary.episodes += report.episodes
    summary.discarded += report.discarded
    summary.frames_simulated += report.frames_simulated
    summary.reasons.extend(report.reasons)
    for kind, count in report.kinds.items():
        summary.kinds[kind] = summary.kinds.get(kind, 0) + count


def _layout(config: SimulateConfig, scene) -> RecordingLayout:
    rig = scene.config.rig
    return RecordingLayout(
        color_format="MJPG", color_resolution="720P", depth_mode="NFOV_UNBINNED",
        ir=config.ir, fps=config.fps, calibration=rig.calibration_json(),
        device_serial=rig.serial, uid_seed=config.seed, extra_tags=_carried_tags(config, scene))


def _carried_tags(config: SimulateConfig, scene) -> dict[str, str]:
    from paintlabel.label.paint_file import builtin_paint_text

    tags = {"PAINTLABEL_SIMULATED": f"paintlabel-{__version__} seed={config.seed} "
                                    f"paint={config.paint}",
            CAMERA_POSE_TAG: json.dumps(depth_camera_pose(scene.config.rig).tolist())}
    if scene.config.paint is not None:
        tags[PAINT_TAG] = builtin_paint_text("sim")
    return tags


def depth_camera_pose(rig) -> np.ndarray:
    """The rig's depth camera, camera -> world (4 x 4, metres, OpenCV camera axes)."""
    rotation, position = rig.depth_pose()
    pose = np.eye(4)
    pose[:3, :3] = rotation
    pose[:3, 3] = position
    return pose


class _Progress:
    """The bar's count of captures simulated: ``add(n)`` from this process, or from the
    workers' queue (``drain``). Its clock starts at the first capture (a worker's start-up
    and the scene's compilation are no simulation, and would make the rate lie)."""

    def __init__(self, bar, total: int):
        self.bar, self.total, self.started = bar, total, False
        self.queue = None

    def add(self, n: int) -> None:
        if not self.started:
            self.started = True
            self.bar.reset(self.total)
        self.bar.update(n)

    def drain(self) -> None:
        import queue

        while self.queue is not None:
            try:
                n = self.queue.get_nowait()
            except (queue.Empty, OSError, ValueError):
                return
            self.add(n)


class _Segments:
    """Context manager giving the recording's segments, simulated and rendered, in order:
    here for one worker, in spawned processes (each with its own GL context) for more."""

    def __init__(self, config: SimulateConfig, scene, scene_config, progress: _Progress):
        self.config, self.scene, self.scene_config = config, scene, scene_config
        self.progress = progress
        self.pool: ProcessPoolExecutor | None = None
        self.renderer = None
        # segments are simulated independently (in parallel with --workers); each starts
        # from a flat cloth, as a person would spread it out again between takes
        length = max(1, round(config.segment_seconds * config.fps))
        self.jobs = [SegmentJob(k, first, min(length, config.captures - first), config.seed,
                                config.fps, config.ir, config.keep)
                     for k, first in enumerate(range(0, config.captures, length))]

    def __enter__(self):
        from sim_robot.gl import gl_error
        from sim_robot.render import SceneRenderer

        try:  # fail here with a clear line, not later inside a worker process
            self.renderer = SceneRenderer(self.scene)
        except Exception as exc:  # MuJoCo raises its own FatalError without a GL platform
            raise gl_error(exc) from None
        if self.config.workers == 1:
            return (simulate_segment(self.scene, self.renderer, job, self.progress.add)
                    for job in self.jobs)
        context = multiprocessing.get_context("spawn")
        self.progress.queue = context.Queue()
        self.pool = ProcessPoolExecutor(min(self.config.workers, len(self.jobs)),
                                        mp_context=context, initializer=init_worker,
                                        initargs=(self.scene_config, self.progress.queue))
        return self._from_pool()

    def _from_pool(self):
        """The segments in order; while waiting for the next, the captures the workers
        report go to the bar."""
        from concurrent.futures import wait

        futures = [self.pool.submit(segment_in_worker, job) for job in self.jobs]
        try:
            for future in futures:
                while not wait([future], timeout=0.2).done:
                    self.progress.drain()
                self.progress.drain()
                yield future.result()
        except BrokenProcessPool:
            raise PaintlabelError("a simulation worker process died (out of memory?); "
                                  "try fewer --workers") from None

    def __exit__(self, *exc):
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)
        if self.progress.queue is not None:
            self.progress.drain()
            self.progress.queue.close()
            self.progress.queue = None
        if self.renderer is not None:
            self.renderer.close()


class _TruthWriter:
    def __init__(self, path: Path, config: SimulateConfig, scene):
        cloth = scene.config.cloth
        paint = scene.config.paint
        self.name = Path(config.out).stem
        self.uv = scene.vertex_uv.astype(np.float32).ravel().tolist()
        metadata = {
            "recording": self.name, "fps": config.fps, "seed": config.seed,
            "paint": config.paint, "cloth_side_m": cloth.side_m,
            "vertices_per_side": cloth.vertices, "vertex_order": "x-major grid (ix * n + iy)",
            "paint_geometry_m": None if paint is None else {
                "corner": paint.corner_m, "outer_band": paint.outer_band_m,
                "inner_band": paint.inner_band_m},
            "calibration": scene.config.rig.calibration_json(),
            "world_frame": "z up, table top at z = 0, metres",
            "paintlabel_version": __version__,
        }
        self.schema = TRUTH_V1.schema(metadata)
        self.writer = pq.ParquetWriter(path, self.schema, compression="zstd",
                                       use_dictionary=["recording", "episode_kind"])
        self.rows: list[dict] = []

    def write(self, frame, capture: SimulatedCapture, timestamp_us: int) -> None:
        stem = f"{self.name}/{frame.index:06d}"
        self.rows.append({
            "recording": self.name, "capture_index": frame.index, "timestamp_us": timestamp_us,
            "episode": frame.episode, "episode_kind": frame.kind, "held": frame.held,
            "mask": {"bytes": capture.mask_png, "path": f"{stem}_mask.png"},
            "visible": {"bytes": capture.visible_png, "path": f"{stem}_visible.png"},
            "vertex_xyz": frame.vertices.ravel().tolist(), "vertex_uv": self.uv,
        })
        if len(self.rows) >= TRUTH_ROW_GROUP:
            self._flush()

    def _flush(self) -> None:
        if self.rows:
            self.writer.write_table(pa.Table.from_pylist(self.rows, schema=self.schema))
            self.rows = []

    def close(self) -> None:
        self._flush()
        self.writer.close()


def _open_rerun(config: SimulateConfig, scene):
    if config.rrd is None:
        return None
    from paintlabel.simulate.rerun_scene import SimulationRerun

    return SimulationRerun(config.rrd, scene, config.seed)


# the stage protocol (paintlabel/stages.py): every stage is run(config) -> summary
run = simulate
