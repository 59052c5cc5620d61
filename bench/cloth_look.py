"""What a dropped cloth looks like, as numbers that can be compared across mesh resolutions
(``bench_cloth_convergence.py``).

- :func:`top_down`: the mesh's triangles rasterised in xy at the cell centres of a fixed 2 mm
  grid; per covered cell the number of separate sheets over it (the z values of the triangles
  covering the centre, sorted, split where two differ by more than ``LAYER_GAP_M``: the
  triangles of one sheet that share an edge give the same z there and never count twice) and
  the top sheet's height. From it: coverage (covered area / flat area), the share of covered
  cells under two or more sheets, the top surface's height percentiles.
- :func:`candidates_where`: where a baseline's candidate pixels (all the pixels it draws its
  random grasp pixel from) lie on the cloth: each pixel back-projected through the Kinect depth
  as the grasp poses are (``paintlabel.grasp.poses.depth_at``), then the nearest cloth surface
  point (``GraspWorld.surface_uv``): within ``BORDER_M`` of the flat cloth's border, inside
  it, or farther than ``OFF_CLOTH_M`` from the mesh (the table, mostly).
- :func:`selfcheck`: the cases with known answers.

Heights are of the mesh (the vertices' centres): a cloth resting on the table lies at its
collision radius, 1 mm, and its rendered surface (what the depth camera sees) 1 mm above that.
"""

from __future__ import annotations

import math
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

CELL_M = 0.002
# two sheets resting on each other lie 2 x the collision radius (2 mm) apart: a gap of more
# than 1 mm between the z values over one cell is a second sheet
LAYER_GAP_M = 0.001
BORDER_M = 0.02  # the judge's edge band
OFF_CLOTH_M = 0.005  # farther from the mesh than this: not on the cloth
SAMPLE = 200  # candidate pixels classified per method and drop (all are counted)
METHODS = ("canny-depth", "segment-edge", "canny-color")


def top_down(vertices: np.ndarray, elements: np.ndarray, cell_m: float = CELL_M,
             gap_m: float = LAYER_GAP_M) -> tuple[np.ndarray, np.ndarray]:
    """(sheets over each covered cell, the top sheet's z there) for the mesh ``vertices``
    (N, 3) with triangles ``elements`` (E, 3)."""
    cells, heights = [], []
    for triangle in vertices[elements]:
        xy = triangle[:, :2] / cell_m - 0.5  # cell (i, j) has its centre at (i + 0.5) * cell
        low, high = np.ceil(xy.min(axis=0)).astype(int), np.floor(xy.max(axis=0)).astype(int)
        if np.any(high < low):
            continue
        i, j = np.meshgrid(np.arange(low[0], high[0] + 1), np.arange(low[1], high[1] + 1))
        p = np.stack([i.ravel(), j.ravel()], axis=1).astype(float)
        a, b, c = xy
        v0, v1, v2 = b - a, c - a, p - a
        det = v0[0] * v1[1] - v0[1] * v1[0]
        if abs(det) < 1e-12:  # edge-on from above: covers no area
            continue
        w1 = (v2[:, 0] * v1[1] - v2[:, 1] * v1[0]) / det
        w2 = (v0[0] * v2[:, 1] - v0[1] * v2[:, 0]) / det
        inside = (w1 >= -1e-9) & (w2 >= -1e-9) & (w1 + w2 <= 1 + 1e-9)
        if not inside.any():
            continue
        w1, w2 = w1[inside], w2[inside]
        z = (1 - w1 - w2) * triangle[0, 2] + w1 * triangle[1, 2] + w2 * triangle[2, 2]
        cells.append(p[inside].astype(np.int64))
        heights.append(z)
    if not cells:
        return np.zeros(0, int), np.zeros(0)
    cell = np.concatenate(cells)
    key = (cell[:, 0] + (1 << 20)) * (1 << 21) + (cell[:, 1] + (1 << 20))
    z = np.concatenate(heights)
    order = np.lexsort((z, key))
    key, z = key[order], z[order]
    first = np.r_[True, key[1:] != key[:-1]]
    new_sheet = first | (np.r_[0.0, np.diff(z)] > gap_m)
    starts = np.flatnonzero(first)
    sheets = np.add.reduceat(new_sheet.astype(int), starts)
    top = np.maximum.reduceat(z, starts)
    return sheets, top


def look(vertices: np.ndarray, elements: np.ndarray, side_m: float) -> dict:
    """Coverage, two-layer share and heights (mm) of one cloth state."""
    sheets, top = top_down(vertices, elements)
    flat_cells = side_m * side_m / CELL_M ** 2
    row = {"coverage": float(len(sheets) / flat_cells),
           "layers2_share": float(np.mean(sheets >= 2)) if len(sheets) else math.nan}
    for p in (50, 90, 99):
        row[f"top_p{p}_mm"] = float(np.percentile(top, p) * 1000) if len(top) else math.nan
        row[f"vertex_p{p}_mm"] = float(np.percentile(vertices[:, 2], p) * 1000)
    return row


def candidate_mask(name: str, observation, seed: int) -> np.ndarray | None:
    """The pixels ``name`` draws its grasp pixel from, with the authors' parameters, or None
    when it found none (no Canny edge, no strong boundary gradient)."""
    import cv2

    from paintlabel.grasp import baselines

    method = {"canny-depth": baselines.canny_depth, "segment-edge": baselines.segment_edge,
              "canny-color": baselines.canny_color}[name]
    grasp = method(observation, task="edges", seed=seed)
    score = grasp.extra.get("score") if grasp.found else None
    if score is None:
        return None
    if name != "segment-edge":
        return np.asarray(score) > 0  # the Canny edge map
    # segment_edge returns its cloth mask; its candidates are where the mask's normalised
    # Scharr gradient exceeds 150 (baselines.segment_edge's rule, its default threshold)
    cloth = np.asarray(score).astype(np.float32)
    gx, gy = cv2.Scharr(cloth, cv2.CV_32F, 1, 0), cv2.Scharr(cloth, cv2.CV_32F, 0, 1)
    strength = 0.5 * np.abs(gx) * (255 / np.abs(gx).max()) + 0.5 * np.abs(gy) * (
        255 / np.abs(gy).max())
    return strength > 150


def candidates_where(world, observation, mask: np.ndarray | None, seed: int) -> dict:
    """How many candidate pixels, and the shares of a sample of them on the border, inside
    the cloth, off it, or without depth (none within 2 px)."""
    from paintlabel.eval_grasp.judge import feature_distance
    from paintlabel.grasp.poses import depth_at

    rows, cols = (np.zeros(0, int),) * 2 if mask is None else np.nonzero(mask)
    counts = {"border": 0, "inside": 0, "off": 0, "no_depth": 0}
    if len(rows):
        pick = np.random.default_rng(seed).permutation(len(rows))[:SAMPLE]
        pose = observation.camera.camera_to_world
        side = world.config.cloth.side_m
        for r, c in zip(rows[pick], cols[pick], strict=True):
            depth = depth_at(observation.depth_m, int(r), int(c))
            if depth is None:
                counts["no_depth"] += 1
                continue
            point = pose[:3, :3] @ observation.camera.back_project(r, c, depth)[0] + pose[:3, 3]
            uv, distance = world.surface_uv(point)
            if distance > OFF_CLOTH_M:
                counts["off"] += 1
            elif feature_distance(uv, side, "edges")[0] <= BORDER_M:
                counts["border"] += 1
            else:
                counts["inside"] += 1
    sampled = sum(counts.values())
    shares = {k: (v / sampled if sampled else math.nan) for k, v in counts.items()}
    return {"pixels": int(len(rows)), "sampled": sampled, **shares}


def selfcheck(vertices_per_side: int = 13) -> list[str]:
    """The metric code on cases with known answers; the failures (empty: all passed)."""
    from paintlabel.eval_grasp.observe import see
    from sim_robot.cloth import ClothConfig
    from sim_robot.config import SceneConfig
    from sim_robot.grasp_world import GraspWorld

    n = vertices_per_side
    cloth = ClothConfig(vertices=n)
    world = GraspWorld(SceneConfig(paint=None, cloth=cloth))
    elements, side, r = world.elements, cloth.side_m, cloth.radius_m
    uv = cloth.vertex_uv()
    failures: list[str] = []

    def expect(what: str, value: float, target: float, tolerance: float) -> None:
        ok = abs(value - target) <= tolerance
        print(f"  {'ok  ' if ok else 'FAIL'} {what}: {value:.4f} (expected {target:.4f} "
              f"± {tolerance:g})")
        if not ok:
            failures.append(what)

    flat = np.c_[uv - side / 2 + [0.0011, -0.0007], np.full(len(uv), r)]
    row = look(flat, elements, side)
    print("flat cloth:")
    expect("coverage", row["coverage"], 1.0, 0.02)
    expect("two-layer share", row["layers2_share"], 0.0, 1e-9)
    expect("top height p50 (mm)", row["top_p50_mm"], r * 1000, 1e-6)
    expect("vertex height p99 (mm)", row["vertex_p99_mm"], r * 1000, 1e-6)
    # folded in half about u = side / 2, the upper half laid 2 x radius above the lower (as
    # two sheets resting on each other): the rising triangles next to the fold line are
    # within LAYER_GAP_M of the lower sheet over their first half, so the exact share of two
    # sheets is 1 - (spacing / 2) / (side / 2)
    u, v = uv[:, 0].copy(), uv[:, 1]
    upper = u > side / 2 + 1e-9
    folded = np.c_[np.where(upper, side - u, u), v, np.where(upper, 3 * r, r)]
    row = look(folded, elements, side)
    print("cloth folded in half:")
    expect("coverage", row["coverage"], 0.5, 0.02)
    expect("two-layer share", row["layers2_share"], 1 - cloth.spacing_m / side, 0.02)
    expect("top height p50 (mm)", row["top_p50_mm"], 3 * r * 1000, 1e-6)
    # a steep single sheet (waves 3 cm high, no overlap in xy): never two sheets
    wavy = np.c_[uv, 0.015 * (1 + np.sin(uv[:, 0] * 40) * np.cos(uv[:, 1] * 30))]
    row = look(wavy, elements, side)
    print("wavy single sheet:")
    expect("coverage", row["coverage"], 1.0, 0.02)
    expect("two-layer share", row["layers2_share"], 0.0, 1e-9)
    # the flat cloth held 3 cm above the table, through the Kinect: a 3 cm step in depth, so
    # both depth baselines' candidates lie at its silhouette (on the border band or beside it
    # on the table), none inside. (Lying on the table its 2 mm step gives neither any: Canny
    # finds no edge, the table plane's 4 mm tolerance takes the cloth in.)
    import mujoco

    world.scene.place_flat(np.zeros(2), 0.3, perturb=False)
    raised = world.scene.positions() + [0.0, 0.0, 0.03]
    world.scene.set_positions(raised)
    world.arm.set_arm_q(world.scene.data, world.arm.park_q)  # out of view, as in a drop
    mujoco.mj_forward(world.scene.model, world.scene.data)
    observation = see(world, [0, 0]).observation()
    print("flat cloth 3 cm above the table, candidate pixels:")
    for name in ("canny-depth", "segment-edge"):
        where = candidates_where(world, observation, candidate_mask(name, observation, 0), 0)
        print(f"  {name}: {where['pixels']} pixels, border {where['border']:.2f}, inside "
              f"{where['inside']:.2f}, off {where['off']:.2f}, no depth {where['no_depth']:.2f}")
        expect(f"{name} inside share", where["inside"], 0.0, 0.02)
        expect(f"{name} border + off share", where["border"] + where["off"]
               + where["no_depth"], 1.0, 0.02)
    world.close()
    return failures
