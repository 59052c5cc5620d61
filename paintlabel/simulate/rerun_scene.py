"""The simulated scene in Rerun: table, cameras as pinholes, the cloth mesh with its paint,
and both camera images, on the ``capture`` and ``device_time`` timelines.

Entities (z up, metres)::

    world/table, world/cloth                  the scene
    world/depth, world/color                  the Kinect's two cameras (pinholes)
    world/depth/image, world/color/image      what each saw, in its own pixel space

The layout: the 3-D scene (with the depth image back-projected where it was seen) beside the
color and the depth image, each opened on the table.
"""

from __future__ import annotations

import numpy as np

from paintlabel.rerun.cameras import FRUSTUM_M
from paintlabel.rerun.layout import Layout, View, column, projected_bounds, row
from paintlabel.rerun.log import CAPTURE_TIMELINE, RerunLog


def simulation_layout(scene_config) -> Layout:
    from sim_robot.camera import COLOR_SIZE, DEPTH_SIZE

    rig = scene_config.rig
    cx, cy = rig.center_xy
    # the views open on the table, where the cloth lies, not the whole room
    half = scene_config.workspace_m / 2
    table = np.array([[cx + sx * half, cy + sy * half, 0.0]
                      for sx in (-1, 1) for sy in (-1, 1)])
    views = {}
    for name, lens, size, pose in (("color", rig.color_lens(), COLOR_SIZE, rig.color_pose()),
                                   ("depth", rig.depth_lens(), DEPTH_SIZE, rig.depth_pose())):
        views[name] = View("2d", f"{name} camera", f"world/{name}",
                           bounds=projected_bounds(_project(table, lens, *pose), size))
    # from the front, a little to the side and above: the table, cloth and both frustums
    eye = ((cx + 0.3, cy - 0.75, 0.65), (cx, cy, 0.1))
    scene = View("3d", "scene", "world", eye=eye)
    return Layout(row(scene, column(views["color"], views["depth"]), shares=(1.2, 1.0)),
                  CAPTURE_TIMELINE)


def _project(points_m: np.ndarray, lens, rotation: np.ndarray, position: np.ndarray
             ) -> np.ndarray:
    camera = (points_m - position) @ rotation  # world -> camera: R^T (p - t), row-wise
    return np.stack([lens.fx * camera[:, 0] / camera[:, 2] + lens.cx,
                     lens.fy * camera[:, 1] / camera[:, 2] + lens.cy], axis=1)


class SimulationRerun:
    def __init__(self, path, scene, seed: int):
        from sim_robot.camera import COLOR_SIZE, DEPTH_SIZE
        from sim_robot.paint import paint_classes, paint_texture

        self.log = RerunLog(path, application_id="paintlabel-simulate",
                            recording_id=f"simulate-{seed}")
        config = scene.config
        rig = config.rig
        self.log.layout(simulation_layout(config))
        self.log.axes("world", "z_up")
        self.log.box("world/table", [0, 0, -0.01], [config.workspace_m / 2,
                                                    config.workspace_m / 2, 0.01],
                     config.table_rgb)
        for name, lens, size, pose in (("depth", rig.depth_lens(), DEPTH_SIZE, rig.depth_pose()),
                                       ("color", rig.color_lens(), COLOR_SIZE, rig.color_pose())):
            matrix = np.array([[lens.fx, 0, lens.cx], [0, lens.fy, lens.cy], [0, 0, 1]])
            self.log.camera(f"world/{name}", matrix, size, *pose, frustum_m=FRUSTUM_M)
        # the table is straight below the depth camera: its depth is the camera's height
        table_mm = rig.height_m * 1000.0
        self.depth_range = (table_mm - 60.0, table_mm + 8.0)
        model = scene.model
        self.triangles = model.flex_elem[: model.flex_elemnum[0] * 3].reshape(-1, 3)
        n = config.cloth.vertices
        ix, iy = np.divmod(np.arange(n * n), n)
        # MuJoCo's grid texcoords are (ix, iy) / (n - 1); Rerun samples textures row = v
        self.texcoords = np.stack([iy, ix], axis=1) / (n - 1)
        classes = paint_classes(config.cloth.side_m, config.paint, 256)
        self.log.mesh_surface("world/cloth", self.triangles, self.texcoords,
                              paint_texture(classes, config.paint, config.cloth_rgb))

    def capture(self, frame, capture, timestamp_us: int) -> None:
        log = self.log
        log.set_capture(frame.index, timestamp_us)
        log.mesh_vertices("world/cloth", frame.vertices)
        log.encoded_image("world/color/image", capture.color_jpeg, "image/jpeg")
        log.depth_image("world/depth/image", capture.depth_mm, self.depth_range)

    def close(self) -> None:
        self.log.close()
