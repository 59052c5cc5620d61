"""One simulated state -> one capture's payloads and ground truth. Pure given the state:
the noise comes from a generator seeded by (seed, capture index), so any process renders
any capture to the same bytes."""

from __future__ import annotations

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


# -- worker processes --------------------------------------------------------------------
_WORKER: dict = {}


def init_worker(scene_config) -> None:
    from sim_robot.render import SceneRenderer
    from sim_robot.scene import ClothScene

    _WORKER["renderer"] = SceneRenderer(ClothScene(scene_config))


def render_in_worker(job) -> SimulatedCapture:
    frame, seed, with_ir = job
    return render_capture(_WORKER["renderer"], frame, seed, with_ir)
