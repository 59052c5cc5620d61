"""Rendering a cloth state through the Kinect rig: color, metric depth, ground truth.

Three passes per capture: the color camera (1280 x 720, lit, painted), the depth camera's
z-buffer (640 x 576, metres along the optical axis, as the sensor measures), and a ground-
truth pass through the depth camera with the label texture, emission only, no lights and the
table (and a robot) hidden, decoded into the paint-class mask and the cloth's visibility.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from sim_robot.camera import COLOR_SIZE, DEPTH_SIZE
from sim_robot.paint import decode_label_render
from sim_robot.scene import ROBOT_GROUP, TABLE_GROUP, ClothScene


@dataclass
class RenderedFrame:
    color_rgb: np.ndarray  # (720, 1280, 3) uint8
    depth_m: np.ndarray  # (576, 640) float32, 0 where nothing was hit
    mask: np.ndarray  # (576, 640, 3) uint8 0/255: corner, outer edge, inner edge
    visible: np.ndarray  # (576, 640) uint8 0/255: cloth pixels


class SceneRenderer:
    """Renderers for one ClothScene's model (each holds an offscreen GL context)."""

    def __init__(self, scene: ClothScene):
        self.scene = scene
        model = scene.model
        # its own MjData: rendering a stored state must not disturb the running simulation
        self.data = mujoco.MjData(model)
        self._color = mujoco.Renderer(model, COLOR_SIZE[1], COLOR_SIZE[0])
        self._depth = mujoco.Renderer(model, DEPTH_SIZE[1], DEPTH_SIZE[0])
        self._depth.enable_depth_rendering()
        self._label = mujoco.Renderer(model, DEPTH_SIZE[1], DEPTH_SIZE[0])
        self._label_option = mujoco.MjvOption()
        self._label_option.geomgroup[TABLE_GROUP] = 0
        self._label_option.geomgroup[ROBOT_GROUP] = 0

    def close(self) -> None:
        for renderer in (self._color, self._depth, self._label):
            renderer.close()

    def render(self, qpos: np.ndarray, light_gain: float = 1.0) -> RenderedFrame:
        scene, model, data = self.scene, self.scene.model, self.data
        data.qpos[:] = qpos
        # just what drawing needs: body and camera poses, flex vertices (no collisions)
        mujoco.mj_kinematics(model, data)
        mujoco.mj_camlight(model, data)
        mujoco.mj_flex(model, data)
        scene.set_light(light_gain)
        self._color.update_scene(data, "color")
        color = self._color.render()
        self._depth.update_scene(data, "depth")
        depth = self._depth.render().astype(np.float32)
        depth[depth >= model.stat.extent * model.vis.map.zfar * 0.999] = 0.0
        mask, visible = self._render_labels(scene)
        return RenderedFrame(color, depth, mask, visible)

    def _render_labels(self, scene: ClothScene):
        model = scene.model
        saved = (model.flex_matid.copy(), model.light_active.copy(),
                 model.vis.headlight.active)
        try:
            model.flex_matid[:] = scene.material_ids["label"]
            model.light_active[:] = 0
            model.vis.headlight.active = 0
            self._label.update_scene(self.data, "depth", scene_option=self._label_option)
            rgb = self._label.render()
        finally:
            model.flex_matid[:], model.light_active[:] = saved[0], saved[1]
            model.vis.headlight.active = saved[2]
        return decode_label_render(rgb)
