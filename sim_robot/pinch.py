"""What lies between the gripper's pads: contacts, vertices, and where on the cloth they are.

The pads are the two thin fingertips of the WSG-32-like gripper (``pad_pos`` on the +x jaw,
``pad_neg`` on the -x jaw of the grasp frame). Only contacts on a pad's *inner* face count as
cloth between the pads. :func:`pinched_points` maps each such contact to the point of the flat
cloth it touches (its UV, barycentric within the touched element), so the judge resolves the
pinch more finely than the vertex grid.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from sim_robot.robot import Sawyer
from sim_robot.scene import ClothScene

__all__ = ["PadSettings", "PinchedPoints", "between_pads", "edge_pinch", "pad_contacts",
           "pinched_points"]


def _inner_face_contacts(scene: ClothScene, arm: Sawyer):
    """(contact index, pad side 0/1, cloth slot) of every active cloth contact on a pad's
    inner face."""
    data = scene.data
    pads = arm.pad_geoms
    tcp, rotation = arm.grasp_pose(data)
    # |x| beyond: outside a pad
    inner = arm.gripper_opening(data) / 2 + arm.pad_shape.thickness_m / 2
    for i in range(data.ncon):
        contact = data.contact[i]
        if contact.dist > contact.includemargin or 0 not in contact.flex:
            continue  # an inactive contact (within the margin, not pushing)
        side = 0 if pads[0] in contact.geom else 1 if pads[1] in contact.geom else None
        if side is None or (1 - 2 * side) * (contact.pos - tcp) @ rotation[:, 0] > inner:
            continue
        yield i, side, int(np.flatnonzero(contact.flex == 0)[0])


@dataclass(frozen=True)
class PinchedPoints:
    """Cloth touched by the pads' inner faces: per contact, the pad (0: +x, 1: -x), the
    point's UV on the flat cloth (m) and its position in the grasp frame (m)."""

    pad: np.ndarray  # (K,) int
    uv: np.ndarray  # (K, 2)
    local: np.ndarray  # (K, 3)

    def on(self, pad: int) -> PinchedPoints:
        keep = self.pad == pad
        return PinchedPoints(self.pad[keep], self.uv[keep], self.local[keep])

    @classmethod
    def union(cls, samples: list[PinchedPoints], resolution_m: float = 0.001) -> PinchedPoints:
        """The places of the cloth each pad touched in any of ``samples`` (touches sampled
        over a time window): one point per pad and ``resolution_m`` cell of UV, the first
        seen. So a place counts once however long it was touched, and the judge's median
        over the points does not weigh a lasting contact above a brief one."""
        pad = np.concatenate([sample.pad for sample in samples])
        uv = np.concatenate([sample.uv for sample in samples])
        local = np.concatenate([sample.local for sample in samples])
        cells = np.floor(uv / resolution_m).astype(np.int64)
        _, first = np.unique(np.column_stack([pad, cells]), axis=0, return_index=True)
        keep = np.sort(first)
        return cls(pad[keep], uv[keep], local[keep])


def pinched_points(scene: ClothScene, arm: Sawyer) -> PinchedPoints:
    """Where on the cloth the pads' inner faces touch it now (see :class:`PinchedPoints`)."""
    model, data = scene.model, scene.data
    positions = scene.positions()
    base = model.flex_elemdataadr[0]
    tcp, rotation = arm.grasp_pose(data)
    pads, uvs, local = [], [], []
    for i, side, slot in _inner_face_contacts(scene, arm):
        contact = data.contact[i]
        element = contact.elem[slot]
        if element >= 0:
            vertices = model.flex_elem[base + 3 * element:base + 3 * element + 3]
            weights = _barycentric(positions[vertices], contact.pos)
            uv = weights @ scene.vertex_uv[vertices]
        elif contact.vert[slot] >= 0:
            uv = scene.vertex_uv[contact.vert[slot]]
        else:
            continue
        pads.append(side)
        uvs.append(uv)
        local.append((contact.pos - tcp) @ rotation)
    return PinchedPoints(np.array(pads, np.intp), np.array(uvs, float).reshape(-1, 2),
                         np.array(local, float).reshape(-1, 3))


def _barycentric(triangle: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Weights of ``point``'s projection onto the triangle, clipped inside it."""
    a, b, c = triangle
    edges = np.column_stack([b - a, c - a])
    weights = np.linalg.lstsq(edges, point - a, rcond=None)[0]
    weights = np.clip(np.r_[1.0 - weights.sum(), weights], 0.0, 1.0)
    return weights / weights.sum()


def pad_contacts(scene: ClothScene, arm: Sawyer) -> tuple[tuple[set[int], set[int]],
                                                          tuple[float, float]]:
    """Cloth vertices (of the elements) pressed by the inner face of the +x pad and of the -x
    pad right now, and the normal force (N) the cloth puts on each. Contacts on a pad's outer
    face or its back do not count: cloth there is not between the pads."""
    model, data = scene.model, scene.data
    touching: tuple[set[int], set[int]] = (set(), set())
    force, wrench = [0.0, 0.0], np.zeros(6)
    base = model.flex_elemdataadr[0]
    for i, side, slot in _inner_face_contacts(scene, arm):
        contact = data.contact[i]
        mujoco.mj_contactForce(model, data, i, wrench)
        force[side] += wrench[0]
        if contact.elem[slot] >= 0:
            start = base + 3 * contact.elem[slot]
            touching[side].update(int(v) for v in model.flex_elem[start:start + 3])
        elif contact.vert[slot] >= 0:
            touching[side].add(int(contact.vert[slot]))
    return touching, (force[0], force[1])


def between_pads(scene: ClothScene, arm: Sawyer) -> np.ndarray:
    """Vertices inside the slab between the pads, widened by the cloth's thickness and half a
    grid spacing sideways and along the fingers (the 2.5 cm grid is coarser than the pads)."""
    tcp, rotation = arm.grasp_pose(scene.data)
    local = (scene.positions() - tcp) @ rotation
    opening = arm.gripper_opening(scene.data)
    slack, pad = scene.config.cloth.spacing_m / 2, arm.pad_shape
    thick = 2 * scene.config.cloth.radius_m + 0.001
    inside = ((np.abs(local[:, 0]) <= opening / 2 + thick)
              & (np.abs(local[:, 1]) <= pad.half_width_m + slack)
              & (local[:, 2] >= -pad.length_m - slack) & (local[:, 2] <= slack))
    return np.flatnonzero(inside)


def edge_pinch(scene: ClothScene, vertices: np.ndarray) -> bool:
    """Whether ``vertices`` are a single-layer pinch of the cloth's border: one patch of
    neighbouring grid vertices (two layers of a fold are two patches) that reaches within one
    grid spacing of the border in UV."""
    if len(vertices) == 0:
        return False
    n, side = scene.config.cloth.vertices, scene.config.cloth.side_m
    uv = scene.vertex_uv[vertices]
    border = np.minimum(uv, side - uv).min()
    cells = np.stack(np.divmod(np.asarray(vertices), n), axis=1)
    reached, frontier = {0}, [0]
    while frontier:  # flood fill over the 8-neighbourhood
        here = cells[frontier.pop()]
        for j in np.flatnonzero(np.abs(cells - here).max(axis=1) <= 1):
            if int(j) not in reached:
                reached.add(int(j))
                frontier.append(int(j))
    return len(reached) == len(vertices) and border <= scene.config.cloth.spacing_m + 1e-9




class PadSettings:
    """The model fields a grasp changes (step, grip force, pad contacts, friction cone),
    saved so the scene is the same afterwards."""

    def __init__(self, model: mujoco.MjModel, arm: Sawyer):
        self.model = model
        self.pads = np.array(arm.pad_geoms)
        self.gripper = arm.gripper_actuator
        self.saved = (model.opt.timestep, model.opt.cone, model.opt.impratio,
                      model.actuator_forcerange[self.gripper].copy(),
                      model.geom_priority[self.pads].copy(), model.geom_solref[self.pads].copy(),
                      model.geom_solimp[self.pads].copy())

    def stiffen(self, timestep: float) -> None:
        """The pads' contact parameters win over the cloth's (priority), hard (impedance 0.99
        to 0.999) and as stiff as the step allows (a time constant of 2 steps); elliptic
        friction cones with impratio 10, so friction does not creep under a light grip."""
        model = self.model
        model.geom_priority[self.pads] = 1
        model.geom_solref[self.pads] = (2 * timestep, 1.0)
        model.geom_solimp[self.pads, :3] = (0.99, 0.999, 0.001)
        model.opt.cone, model.opt.impratio = mujoco.mjtCone.mjCONE_ELLIPTIC, 10.0

    def restore(self) -> None:
        model = self.model
        (model.opt.timestep, model.opt.cone, model.opt.impratio,
         model.actuator_forcerange[self.gripper], model.geom_priority[self.pads],
         model.geom_solref[self.pads], model.geom_solimp[self.pads]) = self.saved
