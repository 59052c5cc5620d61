"""The sliding grasp's poses against geometry worked out by hand."""

import math

import numpy as np
import pytest

from paintlabel.grasp import Camera, Grasp, SlideSettings, grasp_poses

FX, CX, CY = 500.0, 320.0, 288.0
HEIGHT = 0.7


def looking_down():
    """A camera 0.7 m above the table's origin, looking straight down: camera x = world x,
    camera y = world -y, camera z = world -z."""
    pose = np.eye(4)
    pose[:3, :3] = np.array([[1, 0, 0], [0, -1, 0], [0, 0, -1]], float)
    pose[:3, 3] = [0, 0, HEIGHT]
    return Camera(K=np.array([[FX, 0, CX], [0, FX, CY], [0, 0, 1]]), camera_to_world=pose)


def flat_depth():
    return np.full((576, 640), HEIGHT)


def test_a_grasp_at_the_image_centre_pointing_along_image_x():
    grasp = Grasp.at("ours", row=288, col=320, dx=1.0, dy=0.0)
    poses = grasp_poses(grasp, flat_depth(), looking_down(), SlideSettings(finger_gap_m=0.04))
    assert np.allclose(poses.point, [0, 0, 0], atol=1e-12)
    assert np.allclose(poses.direction, [1, 0, 0])
    # top-down: x along the slide, z down, y = z x x; 10 cm above the point
    assert np.allclose(poses.pregrasp[:3, :3], [[1, 0, 0], [0, -1, 0], [0, 0, -1]])
    assert np.allclose(poses.pregrasp[:3, 3], [0, 0, 0.10])
    # tilted 45 degrees about the gripper's y: the approach leans forward and down
    s = math.sqrt(0.5)
    assert np.allclose(poses.tilted[:3, 2], [s, 0, -s]) and np.allclose(
        poses.tilted[:3, 0], [s, 0, s])
    # the lower fingertip (half the 4 cm gap behind the TCP along x) is on the grasp point
    tcp = poses.tilted[:3, 3]
    assert np.allclose(tcp, [0.02 * s, 0, 0.02 * s])
    assert np.allclose(tcp - 0.02 * poses.tilted[:3, 0], [0, 0, 0], atol=1e-12)
    # slide from 2 cm before the point to 4 cm past it, at the same height
    assert np.allclose(poses.pre_slide[:3, 3], tcp + [-0.02, 0, 0])
    assert np.allclose(poses.post_slide[:3, 3], tcp + [0.04, 0, 0])
    for pose in (poses.pregrasp, poses.tilted, poses.pre_slide, poses.post_slide):
        rotation = pose[:3, :3]
        assert np.allclose(rotation.T @ rotation, np.eye(3)) and np.isclose(
            np.linalg.det(rotation), 1.0)


@pytest.mark.parametrize("alpha_deg, world", [(90, (0, -1)), (180, (-1, 0)), (-90, (0, 1)),
                                              (45, (math.sqrt(0.5), -math.sqrt(0.5)))])
def test_the_image_angle_becomes_a_rotation_about_world_z(alpha_deg, world):
    alpha = math.radians(alpha_deg)
    grasp = Grasp.at("ours", row=100, col=420, dx=math.cos(alpha), dy=math.sin(alpha))
    poses = grasp_poses(grasp, flat_depth(), looking_down())
    # the pixel 100 px right of / 188 px above the centre, 0.7 m away
    assert np.allclose(poses.point, [100 / FX * HEIGHT, 188 / FX * HEIGHT, 0], atol=1e-12)
    assert np.allclose(poses.direction[:2], world, atol=1e-9)
    theta = math.atan2(world[1], world[0])
    assert np.allclose(poses.pregrasp[:3, 0], [math.cos(theta), math.sin(theta), 0], atol=1e-9)


def test_a_hole_under_the_pixel_uses_the_depth_around_it_or_gives_up():
    depth = flat_depth()
    depth[286:291, 318:323] = np.nan
    depth[288, 320] = np.nan
    grasp = Grasp.at("ours", row=288, col=320, dx=0.0, dy=1.0)
    assert isinstance(grasp_poses(grasp, depth, looking_down()), str)  # 5 x 5 all holes
    depth[286, 318] = HEIGHT
    assert np.allclose(grasp_poses(grasp, depth, looking_down()).point, [0, 0, 0])
    assert "no camera pose" in grasp_poses(grasp, depth, Camera(K=np.eye(3)))
