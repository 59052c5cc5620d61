"""The layout helpers every stage's views are built from, and their translation into a Rerun
blueprint."""

from __future__ import annotations

import numpy as np
import pytest

from paintlabel.rerun.layout import (
    Layout,
    View,
    column,
    projected_bounds,
    region_bounds,
    row,
    table_depth_range,
    tabs,
    union_bounds,
)


def test_the_depth_range_is_a_thin_slab_at_the_table():
    depth = np.full((100, 100), 700, np.uint16)
    depth[40:60, 40:60] = 650  # a 5 cm fold of cloth
    depth[0, :10] = 0  # holes do not count
    near, far = table_depth_range(depth)
    assert far == 708 and near == 640  # the fold inside, the table at the far end
    assert table_depth_range(np.zeros((4, 4), np.uint16)) is None


def test_region_bounds_grow_around_the_labels_and_stay_inside_the_image():
    ids = np.zeros((576, 640), np.uint8)
    ids[200:300, 300:400] = 2
    x0, x1, y0, y1 = region_bounds(ids, margin=0.5, min_px=0)
    assert (x0, x1, y0, y1) == (250, 450, 150, 350)
    ids[:] = 0
    ids[0:10, 630:640] = 1  # a corner of the image: the box is clipped, at least min_px
    x0, x1, y0, y1 = region_bounds(ids, margin=0.0, min_px=160)
    assert x1 == 640 and y0 == 0 and x1 - x0 >= 85 and y1 - y0 >= 85
    assert region_bounds(np.zeros((4, 4), np.uint8)) is None


def test_union_and_projected_bounds():
    assert union_bounds(None, (1, 2, 3, 4)) == (1, 2, 3, 4)
    assert union_bounds((0, 5, 0, 5), (3, 9, -1, 2)) == (0, 9, -1, 5)
    points = np.array([[-50.0, 10.0], [100.0, 300.0]])
    x0, x1, y0, y1 = projected_bounds(points, (200, 200), margin=0.0)
    assert (x0, x1, y0, y1) == (0.0, 100.0, 10.0, 200.0)


def test_views_are_walked_in_order_and_kinds_are_checked():
    a, b, c = (View("2d", name, name) for name in "abc")
    layout = Layout(row(a, column(b, tabs(c))), "capture")
    assert [view.name for view in layout.views()] == ["a", "b", "c"]
    assert a.entities() == ("a",)
    with pytest.raises(ValueError, match="unknown view kind"):
        View("4d", "x", "x")


def test_every_stage_layout_becomes_a_rerun_blueprint():
    pytest.importorskip("rerun")
    from paintlabel.eval_grasp.rerun_eval import eval_layout
    from paintlabel.eval_grasp.rerun_summary import summary_layout
    from paintlabel.extract.rerun_frames import frames_layout
    from paintlabel.grasp.rerun_grasp import grasp_layout
    from paintlabel.label.rerun_labels import label_layout
    from paintlabel.predict.rerun_predict import predict_layout
    from paintlabel.rerun.log import blueprint_of
    from paintlabel.simulate.config import SimulateConfig
    from paintlabel.simulate.rerun_scene import simulation_layout
    from paintlabel.train.rerun_train import train_layout

    layouts = {
        "simulate": simulation_layout(SimulateConfig().scene_config()),
        "extract": frames_layout(),
        "label": label_layout(["a", "b"], {"a": (0, 10, 0, 10)}),
        "train": train_layout([0, 5]),
        "predict": predict_layout((1, 2, 3, 4)),
        "grasp": grasp_layout(None),
        "eval-grasp": eval_layout(["ours", "canny-depth"]),
        "eval summary": summary_layout(),
    }
    for stage, layout in layouts.items():
        blueprint = blueprint_of(layout)
        assert blueprint.root_container is not None, stage
        kinds = {view.kind for view in layout.views()}
        assert "2d" in kinds or "series" in kinds, stage
    # the images that are compared are in views of their own, never one 2-D space
    label_views = {view.name: view for view in layouts["label"].views()}
    assert label_views["a: depth"].contents == ("a/camera/depth",)
    assert label_views["a: color + labels"].contents[-1] == "a/camera/labels"
    assert label_views["a: depth"].bounds == (0, 10, 0, 10)
    assert layouts["label"].timeline == "capture" and layouts["train"].timeline == "epoch"
