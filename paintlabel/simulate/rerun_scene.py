"""The simulated scene in Rerun: table, cameras as pinholes, the cloth mesh with its paint,
and both camera images, on the ``capture`` and ``device_time`` timelines."""

from __future__ import annotations

import numpy as np

from paintlabel.rerun_log import RerunLog


class SimulationRerun:
    def __init__(self, path, scene, seed: int):
        from sim_robot.camera import COLOR_SIZE, DEPTH_SIZE
        from sim_robot.paint import paint_classes, paint_texture

        self.log = RerunLog(path, application_id="paintlabel-simulate",
                            recording_id=f"simulate-{seed}")
        config = scene.config
        rig = config.rig
        self.log.box("world/table", [0, 0, -0.01], [config.workspace_m / 2,
                                                    config.workspace_m / 2, 0.01],
                     config.table_rgb)
        for name, lens, size, pose in (("depth", rig.depth_lens(), DEPTH_SIZE, rig.depth_pose()),
                                       ("color", rig.color_lens(), COLOR_SIZE, rig.color_pose())):
            matrix = np.array([[lens.fx, 0, lens.cx], [0, lens.fy, lens.cy], [0, 0, 1]])
            self.log.camera(f"world/{name}", matrix, size, *pose)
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
        log.depth_image("world/depth/image", capture.depth_mm)

    def close(self) -> None:
        self.log.close()
