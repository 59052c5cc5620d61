"""The world of one grasp attempt: table, cloth, Kinect rig and the Sawyer, dropped and seen.

``GraspWorld`` builds the cloth scene with the arm attached once, then per attempt:
:meth:`drop` lays the cloth flat at a seeded place and drops it with the paper's protocol
(held at an edge midpoint, lowest point 0.1 m above the table, released; the same scripted
hand as ``paintlabel simulate``) while the arm waits at its park pose, out of the camera's
view; :meth:`render` draws it through the rig (the robot hidden from the ground truth);
:meth:`surface_uv` says where on the flat cloth a world point lies. Everything random comes
from the seed, so one seed gives the same dropped cloth for every method.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from sim_robot.config import SceneConfig
from sim_robot.episodes import EpisodePlanner, run_episode
from sim_robot.grasp_settings import FINGER_GAP_M
from sim_robot.render import RenderedFrame, SceneRenderer
from sim_robot.robot import Sawyer, cloth_world_with_sawyer
from sim_robot.scene import ClothScene

__all__ = ["DropResult", "GraspWorld"]

# the solver's warm start too: every method then grasps from bit-identical state, whichever ran
# before it in the same process
FULL_STATE = mujoco.mjtState.mjSTATE_INTEGRATION | mujoco.mjtState.mjSTATE_WARMSTART
MAX_DROP_TRIES = 5  # an unstable drop is re-drawn from the next sub-seed, at most this often
# The paper's robot looks at a cloth that has come to rest. The scripted drop ends 1.7 s after
# the release, when some cloths still slide (0.2 m/s at the fastest vertex on seed [0, 0, 0]
# at 25 x 25), so the drop goes on until the cloth is still: asleep (with sleeping on), or
# every vertex within STILL_M of where it was STILL_WINDOW_S before. The second test is for
# cloths that never sleep: some keep a vertex vibrating in place, a limit cycle of the contact
# solver (seed [0, 0, 3]: 10-15 mm/s peaks, the vertex within 0.3 mm of its place), far below
# what the camera resolves. At most MAX_SETTLE_S more simulated seconds.
STILL_M = 0.5e-3
STILL_WINDOW_S = 0.2
MAX_SETTLE_S = 6.0


@dataclass(frozen=True)
class DropResult:
    state: np.ndarray  # the full simulation state after the drop (GraspWorld.restore)
    tries: int  # drops simulated (more than 1: the earlier ones went unstable)
    problems: tuple[str, ...]  # why the earlier tries were discarded
    settle_s: float = 0.0  # simulated seconds after the scripted drop until it was still
    at_rest: bool = True  # still within MAX_SETTLE_S (see STILL_M)

    @property
    def stable(self) -> bool:
        """The last try settled (every try going unstable leaves one problem per try)."""
        return len(self.problems) < self.tries


class GraspWorld:
    """One compiled world with the arm; reused for every attempt a process runs."""

    def __init__(self, config: SceneConfig):
        self.config = config
        model = cloth_world_with_sawyer(config)
        self.scene = ClothScene(config, model)
        self.arm = Sawyer(model)
        self._renderer: SceneRenderer | None = None
        base, count = model.flex_elemdataadr[0], model.flex_elemnum[0]
        self.elements = model.flex_elem[base:base + 3 * count].reshape(count, 3).copy()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def drop(self, seed: int | list[int]) -> DropResult:
        """Lay the cloth flat at a seeded place and angle and drop it (see the module
        docstring); PaintlabelError-free: after ``MAX_DROP_TRIES`` unstable drops the last
        state is returned with its problems (the attempt is then recorded as unstable)."""
        problems: list[str] = []
        scene = self.scene
        for attempt in range(MAX_DROP_TRIES):
            rng = np.random.default_rng([*np.atleast_1d(seed).tolist(), attempt])
            reach = (self.config.workspace_m - self.config.cloth.side_m) / 2
            scene.place_flat(rng.uniform(-reach, reach, 2) * 0.5,
                             float(rng.uniform(0.0, np.pi / 2)), perturb=False)
            self.arm.set_arm_q(scene.data, self.arm.park_q)
            self.arm.command_gripper(scene.data, FINGER_GAP_M)  # open, as for a slide
            episode = EpisodePlanner(scene, rng).plan("drop")
            _, problem = run_episode(scene, episode, 1 << 30, 0, 0, 1)
            scene.set_light(1.0)
            settle_s, at_rest = 0.0, False
            if problem is None:
                settle_s, at_rest, problem = self._settle()
            if problem is None:
                return DropResult(self.snapshot(), attempt + 1, tuple(problems), settle_s,
                                  at_rest)
            problems.append(problem)
        return DropResult(self.snapshot(), MAX_DROP_TRIES, tuple(problems))

    def _settle(self) -> tuple[float, bool, str | None]:
        """Step until the cloth is still: (simulated seconds, still, instability)."""
        scene = self.scene
        window = max(int(round(STILL_WINDOW_S / scene.model.opt.timestep)), 1)
        limit = int(round(MAX_SETTLE_S / scene.model.opt.timestep))
        before, steps, still = scene.positions(), 0, scene.asleep()
        while steps < limit and not still:
            scene.step()
            steps += 1
            still = scene.asleep()
            if steps % window == 0 and not still:
                if (problem := scene.instability()) is not None:
                    return steps * scene.model.opt.timestep, False, problem
                now = scene.positions()
                still = bool(np.abs(now - before).max() < STILL_M)
                before = now
        return steps * scene.model.opt.timestep, still, scene.instability()

    def snapshot(self) -> np.ndarray:
        model, data = self.scene.model, self.scene.data
        state = np.empty(mujoco.mj_stateSize(model, FULL_STATE))
        mujoco.mj_getState(model, data, state, FULL_STATE)
        return state

    def restore(self, state: np.ndarray) -> None:
        model, data = self.scene.model, self.scene.data
        # reset first: the sleep state is not part of MuJoCo's state vector, so every restore
        # starts from an awake cloth (which falls asleep again after 10 still steps), not from
        # whatever the previous grasp left
        mujoco.mj_resetData(model, data)
        mujoco.mj_setState(model, data, state, FULL_STATE)
        mujoco.mj_forward(model, data)
        self.scene.accept_state()

    def render(self) -> RenderedFrame:
        """Color, metric depth and the ground truth of the current state (no sensor noise)."""
        if self._renderer is None:
            self._renderer = SceneRenderer(self.scene)
        return self._renderer.render(self.scene.data.qpos.copy())

    def surface_uv(self, point: np.ndarray) -> tuple[np.ndarray, float]:
        """The flat-cloth UV (m) of the cloth surface point nearest ``point`` (world, m) and
        its distance (m): the cloth a grasp point lies on."""
        positions = self.scene.positions()
        triangles = positions[self.elements]  # (E, 3, 3)
        closest, weights = _closest_on_triangles(triangles, np.asarray(point, float))
        distance = np.linalg.norm(closest - point, axis=1)
        best = int(np.argmin(distance))
        uv = weights[best] @ self.scene.vertex_uv[self.elements[best]]
        return uv, float(distance[best])


def _closest_on_triangles(triangles: np.ndarray, point: np.ndarray
                          ) -> tuple[np.ndarray, np.ndarray]:
    """Per triangle, the point nearest ``point`` and its barycentric weights (the projection
    onto the plane, or the nearest point of the nearest side when it falls outside)."""
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    candidates = [_on_plane(a, b, c, point)]
    for p, q, i, j in ((a, b, 0, 1), (b, c, 1, 2), (c, a, 2, 0)):
        side = q - p
        t = np.clip(np.einsum("ij,ij->i", point - p, side)
                    / np.maximum(np.einsum("ij,ij->i", side, side), 1e-18), 0.0, 1.0)
        weights = np.zeros((len(a), 3))
        weights[:, i], weights[:, j] = 1.0 - t, t
        candidates.append(weights)
    best_points, best_weights = None, None
    for weights in candidates:
        points = np.einsum("ek,ekd->ed", np.nan_to_num(weights, nan=-1.0).clip(0.0), triangles)
        valid = np.all(np.isfinite(weights) & (weights >= -1e-9), axis=1)
        distance = np.where(valid, np.linalg.norm(points - point, axis=1), np.inf)
        if best_points is None:
            best_points, best_weights, best_distance = points, weights, distance
            continue
        better = distance < best_distance
        best_points[better], best_weights[better] = points[better], weights[better]
        best_distance = np.minimum(distance, best_distance)
    return best_points, np.nan_to_num(best_weights).clip(0.0)


def _on_plane(a: np.ndarray, b: np.ndarray, c: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Barycentric weights of ``point``'s projection onto each triangle's plane; NaN where
    the projection falls outside the triangle (or it is degenerate)."""
    v0, v1, v2 = b - a, c - a, point - a
    d00, d01, d11 = (np.einsum("ij,ij->i", x, y) for x, y in ((v0, v0), (v0, v1), (v1, v1)))
    d20, d21 = np.einsum("ij,ij->i", v2, v0), np.einsum("ij,ij->i", v2, v1)
    denominator = d00 * d11 - d01 * d01
    with np.errstate(divide="ignore", invalid="ignore"):
        v = (d11 * d20 - d01 * d21) / denominator
        w = (d00 * d21 - d01 * d20) / denominator
    weights = np.stack([1.0 - v - w, v, w], axis=1)
    weights[~np.all(weights >= 0.0, axis=1)] = np.nan
    return weights
