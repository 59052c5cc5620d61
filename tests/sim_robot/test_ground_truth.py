"""Ground truth agrees with what the painted texture shows in the registered color image."""

import cv2
import numpy as np
import pytest

from paintlabel.calibration import parse_calibration, register_color_to_depth
from sim_robot.episodes import SimulationReport, simulate_frames
from sim_robot.paint import CORNER, INNER, OUTER, Paint, paint_classes
from sim_robot.render import SceneRenderer
from sim_robot.scene import ClothScene, SceneConfig

# the authors' HSV ranges (docs/algorithm.md), OpenCV H in 0..180
HSV = {
    0: [((0, 175, 70), (7, 255, 255)), ((170, 150, 70), (180, 255, 255))],  # red corners
    1: [((20, 100, 70), (31, 255, 255))],  # yellow outer edge
    2: [((31, 50, 70), (100, 255, 255))],  # green inner edge
}


def hsv_masks(rgb):
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    masks = []
    for channel in range(3):
        mask = np.zeros(rgb.shape[:2], bool)
        for low, high in HSV[channel]:
            mask |= cv2.inRange(hsv, np.array(low), np.array(high)) > 0
        masks.append(mask)
    return np.stack(masks, axis=2)


def iou(a, b):
    return (a & b).sum() / max((a | b).sum(), 1)


def test_paint_classes_have_the_papers_geometry():
    classes = paint_classes(0.305, Paint(), 610)  # 0.5 mm texels
    assert classes[0, 0] == CORNER and classes[59, 59] == CORNER and classes[60, 60] == 0
    assert classes[0, 305] == OUTER and classes[29, 305] == OUTER and classes[30, 305] == INNER
    assert classes[59, 305] == INNER and classes[60, 305] == 0
    assert (paint_classes(0.305, None, 64) == 0).all()


@pytest.fixture(scope="module")
def rendered_states():
    scene = ClothScene(SceneConfig())
    renderer = SceneRenderer(scene)
    scene.place_flat(np.array([0.02, -0.03]), 0.4)
    flat = renderer.render(scene.data.qpos.copy())
    frames = list(simulate_frames(scene, 30, 5, seed=3, report=SimulationReport()))
    crumpled = renderer.render(frames[-1].qpos, frames[-1].light_gain)
    renderer.close()
    calibration = parse_calibration(scene.config.rig.calibration_json(), "NFOV_UNBINNED",
                                    "720P")
    return calibration, {"flat": flat, "crumpled": crumpled}


@pytest.mark.parametrize("state, threshold", [("flat", 0.88), ("crumpled", 0.75)])
def test_truth_matches_the_paint_seen_in_registered_color(rendered_states, state, threshold):
    calibration, frames = rendered_states
    frame = frames[state]
    depth = np.rint(frame.depth_m * 1000).astype(np.uint16)
    registered, valid = register_color_to_depth(frame.color_rgb, depth, calibration)
    seen = hsv_masks(registered) & valid[:, :, None]
    truth = frame.mask > 0
    for channel in range(3):
        assert truth[:, :, channel].sum() > 50, f"{state}: class {channel} not visible"
        score = iou(seen[:, :, channel], truth[:, :, channel])
        print(f"{state} class {channel}: IoU {score:.3f}")
        assert score >= threshold, (state, channel, score)
    # nothing is painted off the cloth
    assert not (truth & (frame.visible[:, :, None] == 0)).any()


def test_a_flat_cloth_is_as_thin_in_depth_as_a_real_one(rendered_states):
    _, frames = rendered_states
    frame = frames["flat"]
    cloth = frame.visible > 0
    step_mm = (np.median(frame.depth_m[~cloth]) - np.median(frame.depth_m[cloth])) * 1000
    assert 0.5 <= step_mm <= 3.0, step_mm  # 2 x the 1 mm flex radius
