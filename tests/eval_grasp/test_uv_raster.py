"""The cloth mesh drawn into the depth camera (paintlabel.eval_grasp.uv_raster): UV per pixel
on hand-built grids, and which pixels are fold pixels."""

from __future__ import annotations

import numpy as np
import pytest

from paintlabel.eval_grasp.uv_raster import (
    FoldRule,
    border_distance,
    fold_pixels,
    grid_triangles,
    pinhole,
    rasterise,
    second_difference,
)

N, SIDE = 31, 0.3  # 1 cm spacing
HEIGHT_M = 0.7
SHAPE = (256, 256)
K = np.array([[450.0, 0, 127.5], [0, 450.0, 127.5], [0, 0, 1]])  # ~1.55 mm a pixel at 0.7 m


def camera_pose() -> np.ndarray:
    """Straight down from 0.7 m over the origin (OpenCV axes: x right, y down, z forward)."""
    pose = np.eye(4)
    pose[:3, :3] = np.diag([1.0, -1.0, -1.0])
    pose[:3, 3] = [0.0, 0.0, HEIGHT_M]
    return pose


def grid_uv() -> np.ndarray:
    ix, iy = np.divmod(np.arange(N * N), N)
    return np.stack([ix, iy], 1) * (SIDE / (N - 1))


def flat_cloth(z: float = 0.001) -> np.ndarray:
    """Lying flat, centred under the camera (vertex centres 1 mm up: the flex's radius)."""
    return np.column_stack([grid_uv() - SIDE / 2, np.full(N * N, z)])


def pixel_to_table_point(rows, cols, z):
    """Where the pixel centres' rays meet the plane at height z."""
    distance = HEIGHT_M - z
    return (cols - K[0, 2]) / K[0, 0] * distance, -(rows - K[1, 2]) / K[1, 1] * distance


def test_the_grid_is_triangulated_as_mujoco_builds_the_flex():
    mujoco = pytest.importorskip("mujoco")
    from sim_robot.cloth import ClothConfig

    cloth = ClothConfig(vertices=5)
    xml = cloth.flexcomp_xml("none", 0.1).replace('material="none" ', "")
    model = mujoco.MjModel.from_xml_string(f"<mujoco><worldbody>{xml}</worldbody></mujoco>")
    elements = model.flex_elem[:3 * model.flex_elemnum[0]].reshape(-1, 3)
    assert np.array_equal(grid_triangles(5), elements)


def test_a_flat_cloth_from_above_shows_the_uv_of_its_vertices():
    raster = rasterise(flat_cloth(), grid_uv(), camera_pose(), pinhole(K), SHAPE)
    rows, cols = np.nonzero(raster.covered)
    x, y = pixel_to_table_point(rows, cols, 0.001)
    assert np.abs(raster.uv[rows, cols] - np.column_stack([x, y]) - SIDE / 2).max() < 1e-9
    assert np.allclose(raster.depth_m[raster.covered], HEIGHT_M - 0.001)
    assert np.allclose(raster.height_m[raster.covered], 0.002)  # the top of a 2 mm layer
    assert (raster.height_m[~raster.covered] == 0).all()  # the table
    # exactly the pixel centres inside the cloth's square
    inside = (np.abs(x) <= SIDE / 2) & (np.abs(y) <= SIDE / 2)
    assert inside.all()
    all_rows, all_cols = np.mgrid[0:SHAPE[0], 0:SHAPE[1]]
    ax, ay = pixel_to_table_point(all_rows, all_cols, 0.001)
    strictly = (np.abs(ax) < SIDE / 2 - 1e-6) & (np.abs(ay) < SIDE / 2 - 1e-6)
    assert not (strictly & ~raster.covered).any()
    # on the silhouette's edge the border is less than a pixel's footprint away
    distance = border_distance(raster.uv, SIDE)
    edge = raster.covered & ~np.roll(raster.covered, 1, axis=1)
    assert edge.any() and np.nanmax(distance[edge]) < 0.0016
    assert np.nanmax(distance) == pytest.approx(SIDE / 2, abs=0.002)
    assert not fold_pixels(raster, raster.covered, SIDE).any()


def test_a_turned_and_tilted_camera_sees_each_pixel_where_its_ray_meets_the_cloth():
    def about(axis: int, degrees: float) -> np.ndarray:
        c, s = np.cos(np.deg2rad(degrees)), np.sin(np.deg2rad(degrees))
        i, j = [k for k in range(3) if k != axis]
        rotation = np.eye(3)
        rotation[i, i], rotation[i, j], rotation[j, i], rotation[j, j] = c, -s, s, c
        return rotation

    pose = camera_pose()
    pose[:3, :3] = about(2, 30) @ pose[:3, :3] @ about(0, 8)  # not symmetric
    pose[:3, 3] = [0.02, -0.01, HEIGHT_M]
    raster = rasterise(flat_cloth(), grid_uv(), pose, pinhole(K), SHAPE)
    rows, cols = np.nonzero(raster.covered)
    assert len(rows) > 10000
    rays = np.column_stack([(cols - K[0, 2]) / K[0, 0], (rows - K[1, 2]) / K[1, 1],
                            np.ones(len(rows))])
    directions = rays @ pose[:3, :3].T
    depth = (0.001 - pose[2, 3]) / directions[:, 2]  # the ray's z = 1 length to the cloth
    world = pose[:3, 3] + directions * depth[:, None]
    assert np.abs(raster.uv[rows, cols] - world[:, :2] - SIDE / 2).max() < 1e-9
    assert np.abs(raster.depth_m[rows, cols] - depth).max() < 1e-9


def test_a_tilted_flat_cloth_has_no_fold_pixels():
    """40 degrees: its height ranges by ~5 mm over a 5 x 5 window, but it is a plane."""
    cloth = flat_cloth()
    angle = np.deg2rad(40)
    cloth[:, 2] = 0.05 + cloth[:, 0] * np.tan(angle)
    raster = rasterise(cloth, grid_uv(), camera_pose(), pinhole(K), SHAPE)
    interior = raster.covered & (border_distance(raster.uv, SIDE) > 0.03)
    assert interior.sum() > 5000
    # perspective-correct: UV and depth are where each pixel's ray meets the plane
    rows, cols = np.nonzero(raster.covered)
    dx, dy = (cols - K[0, 2]) / K[0, 0], -(rows - K[1, 2]) / K[1, 1]
    t = (HEIGHT_M - 0.05) / (1 + np.tan(angle) * dx)
    assert np.abs(raster.uv[rows, cols] - np.column_stack([t * dx, t * dy]) - SIDE / 2
                  ).max() < 1e-9
    assert np.abs(raster.depth_m[rows, cols] - t).max() < 1e-9
    assert not fold_pixels(raster, raster.covered, SIDE).any()
    # the range test alone would have called it folded nearly everywhere
    range_only = FoldRule(bend_m=-1.0)
    assert fold_pixels(raster, raster.covered, SIDE, range_only)[interior].mean() > 0.9


def folded_cloth(fold_u: float = 0.2) -> np.ndarray:
    """Folded over along u = ``fold_u``: the part beyond it lies back on top (its vertex
    centres 2 mm higher: two flex radii), the fold line's vertices half way up."""
    cloth = flat_cloth()
    uv = grid_uv()
    over = uv[:, 0] > fold_u + 1e-9
    cloth[over, 0] = 2 * fold_u - uv[over, 0] - SIDE / 2
    cloth[over, 2] = 0.003
    cloth[np.isclose(uv[:, 0], fold_u), 2] = 0.002
    return cloth


def column_of(x_world: float) -> float:
    return x_world / (HEIGHT_M - 0.003) * K[0, 0] + K[0, 2]


def test_a_cloth_folded_over_shows_the_top_layer_and_fold_pixels_along_the_fold_line():
    raster = rasterise(folded_cloth(), grid_uv(), camera_pose(), pinhole(K), SHAPE)
    # the top layer hides the bottom one: at x = 0.15 the pixel shows u = 0.25
    row, col = 128, int(round(column_of(0.15 - SIDE / 2)))
    assert raster.uv[row, col, 0] == pytest.approx(0.25, abs=0.003)
    assert raster.height_m[row, col] == pytest.approx(0.004, abs=1e-6)
    fold = fold_pixels(raster, raster.covered, SIDE)
    rows, cols = np.nonzero(fold)
    assert fold.sum() > 100
    # all on the fold line's side of the cloth, within 3 px of it, on its flat-cloth line
    fold_column = column_of(0.2 - SIDE / 2)
    assert np.abs(cols - fold_column).max() <= 3
    assert np.abs(raster.uv[rows, cols, 0] - 0.2).max() < 0.005
    # along all of it but the 2 cm band at each end
    span = (rows.max() - rows.min()) * (HEIGHT_M / K[1, 1])
    assert span == pytest.approx(SIDE - 0.04, abs=0.01)
    # the flap's free edge (u = 0.3, at x = 0.1) is the cloth's border, not a fold
    flap_edge = column_of(0.1 - SIDE / 2)
    assert not (np.abs(cols - flap_edge) < 10).any()


def test_fold_pixels_need_the_cloth_in_the_visible_silhouette():
    raster = rasterise(folded_cloth(), grid_uv(), camera_pose(), pinhole(K), SHAPE)
    assert fold_pixels(raster, raster.covered, SIDE).any()
    assert not fold_pixels(raster, np.zeros(SHAPE, np.uint8), SIDE).any()


def test_second_difference_is_zero_on_a_plane_and_the_step_at_a_step():
    rows, cols = np.mgrid[0:20, 0:20]
    plane = 0.01 * cols + 0.003 * rows
    assert np.abs(second_difference(plane, 2)[2:-2, 2:-2]).max() < 1e-12
    step = np.where(cols < 10, 0.004, 0.0)
    measured = second_difference(step, 2)
    assert measured[5, 8:12].tolist() == pytest.approx([0.004] * 4)
    assert measured[5, 3] == 0 and measured[5, 15] == 0


def test_triangles_behind_the_camera_are_left_out():
    cloth = flat_cloth(z=0.8)  # above the camera
    raster = rasterise(cloth, grid_uv(), camera_pose(), pinhole(K), SHAPE)
    assert not raster.covered.any()


def test_a_vertex_list_that_is_not_a_square_grid_is_refused():
    with pytest.raises(ValueError, match="not an n x n grid"):
        rasterise(np.zeros((10, 3)), np.zeros((10, 2)), camera_pose(), pinhole(K), SHAPE)
