"""The paper's baselines and ablations, with the authors' parameters (docs/algorithm.md).

Every method takes an :class:`~paintlabel.grasp.inputs.Observation` and returns a
:class:`~paintlabel.grasp.record.Grasp`; randomness (the baselines pick a random edge pixel)
comes only from ``seed``. Directions point from the edge into the cloth: for depth, down the
depth gradient (toward the nearer surface: the cloth lies on the table, nearer the camera);
for color, up the brightness gradient (a light cloth on a dark table); for the cloth mask,
up its gradient.
"""

from __future__ import annotations

import cv2
import numpy as np

from paintlabel.grasp.inputs import Observation
from paintlabel.grasp.neighbours import nearest_pixels
from paintlabel.grasp.ours import prepare_masks
from paintlabel.grasp.record import Grasp


def filled_depth(observation: Observation) -> np.ndarray | str:
    """Depth in metres with holes inpainted (Navier-Stokes, radius 3, as the authors did),
    or the reason there is none."""
    depth = observation.depth_m
    if depth is None:
        return "needs a depth image"
    holes = ~np.isfinite(depth)
    if holes.all():
        return "no valid depth"
    image = np.where(holes, 0, depth).astype(np.float32)
    if holes.any():
        image = cv2.inpaint(image, holes.astype(np.uint8), 3, cv2.INPAINT_NS)
    return image


def gray(observation: Observation) -> np.ndarray | str:
    if observation.color is None:
        return "needs a color image"
    return cv2.cvtColor(np.ascontiguousarray(observation.color, np.uint8), cv2.COLOR_RGB2GRAY)


def _scharr(image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    image = image.astype(np.float32)
    return (cv2.Scharr(image, cv2.CV_32F, 1, 0), cv2.Scharr(image, cv2.CV_32F, 0, 1))


def _random_pixel(mask: np.ndarray, seed: int) -> tuple[int, int] | None:
    rows, cols = np.nonzero(mask)
    if rows.size == 0:
        return None
    pick = int(np.random.default_rng(seed).integers(rows.size))
    return int(rows[pick]), int(cols[pick])


def _along_gradient(method: str, pixel, gx: np.ndarray, gy: np.ndarray, sign: float,
                    **extra) -> Grasp:
    row, col = pixel
    dx, dy = sign * float(gx[row, col]), sign * float(gy[row, col])
    if dx == 0 and dy == 0:
        return Grasp.none(method, "zero gradient at the selected pixel")
    return Grasp.at(method, row, col, dx, dy, **extra)


def canny_depth_edges(observation: Observation, low: float = 0, high: float = 25
                      ) -> tuple[np.ndarray, np.ndarray] | str:
    """Canny-Depth's detector: (edges, uint8 0/255, and the 3 x 3-blurred depth in metres
    it ran on), or the reason there is none. Canny on the blurred, inpainted depth scaled to
    8 bit (metres x 255): the pixels Canny-Depth picks its grasp from, and what
    ``paintlabel.eval_grasp.claim_metrics`` scores."""
    depth = filled_depth(observation)
    if isinstance(depth, str):
        return depth
    blurred = cv2.GaussianBlur(depth, (3, 3), 0)
    return cv2.Canny(np.clip(blurred * 255, 0, 255).astype(np.uint8), low, high), blurred


def canny_depth(observation: Observation, *, task: str = "edges", seed: int = 0,
                low: float = 0, high: float = 25) -> Grasp:
    """Canny on the 3 x 3-blurred depth scaled to 8 bit (metres x 255), a random edge
    pixel, the direction down the Scharr depth gradient."""
    detected = canny_depth_edges(observation, low, high)
    if isinstance(detected, str):
        return Grasp.none("canny-depth", detected)
    edges, blurred = detected
    pixel = _random_pixel(edges > 0, seed)
    if pixel is None:
        return Grasp.none("canny-depth", "no Canny edges in the depth image")
    return _along_gradient("canny-depth", pixel, *_scharr(blurred), -1.0, score=edges)


def canny_color(observation: Observation, *, task: str = "edges", seed: int = 0,
                low: float = 150, high: float = 200) -> Grasp:
    """Canny on the gray image, a random edge pixel, the direction up the Scharr gradient."""
    image = gray(observation)
    if isinstance(image, str):
        return Grasp.none("canny-color", image)
    edges = cv2.Canny(image, low, high)
    pixel = _random_pixel(edges > 0, seed)
    if pixel is None:
        return Grasp.none("canny-color", "no Canny edges in the color image")
    return _along_gradient("canny-color", pixel, *_scharr(image), 1.0, score=edges)


def _harris(method: str, image: np.ndarray, sign: float,
            exclude: tuple[int, int, float] | None = None) -> Grasp:
    """cornerHarris(block 5, ksize 3, k 0.04), 3 x 3 dilation as non-maximum suppression,
    the strongest corner; direction from the 5 x 5-blurred Scharr gradient there.
    ``exclude`` (row, col, radius px): the next-best corner away from an earlier choice."""
    response = cv2.cornerHarris(image.astype(np.float32), 5, 3, 0.04)
    peaks = np.where(cv2.dilate(response, np.ones((3, 3), np.uint8)) == response, response, 0)
    if exclude is not None:
        rows, cols = np.ogrid[:peaks.shape[0], :peaks.shape[1]]
        row, col, radius = exclude
        peaks[(rows - row) ** 2 + (cols - col) ** 2 <= radius ** 2] = 0
    if not np.any(peaks > 0):
        return Grasp.none(method, "no Harris corner")
    row, col = np.unravel_index(int(np.argmax(peaks)), peaks.shape)
    gx, gy = (cv2.GaussianBlur(g, (5, 5), 0) for g in _scharr(image))
    return _along_gradient(method, (int(row), int(col)), gx, gy, sign, score=peaks)


def harris_depth(observation: Observation, *, task: str = "corners", seed: int = 0,
                 exclude: tuple[int, int, float] | None = None) -> Grasp:
    depth = filled_depth(observation)
    if isinstance(depth, str):
        return Grasp.none("harris-depth", depth)
    return _harris("harris-depth", depth, -1.0, exclude)


def harris_color(observation: Observation, *, task: str = "corners", seed: int = 0,
                 exclude: tuple[int, int, float] | None = None) -> Grasp:
    image = gray(observation)
    if isinstance(image, str):
        return Grasp.none("harris-color", image)
    return _harris("harris-color", image, 1.0, exclude)


def table_plane(points: np.ndarray, tolerance_m: float, seed: int,
                iterations: int = 200, sample: int = 4000) -> np.ndarray | None:
    """RANSAC plane (a, b, c, d; unit normal) with the most inliers within ``tolerance_m``,
    refitted to those inliers by least squares. Scored on a random subset for speed."""
    rng = np.random.default_rng(seed)
    if points.shape[0] < 3:
        return None
    subset = points[rng.choice(points.shape[0], min(sample, points.shape[0]), replace=False)]
    best, best_count = None, -1
    for _ in range(iterations):
        a, b, c = subset[rng.choice(subset.shape[0], 3, replace=False)]
        normal = np.cross(b - a, c - a)
        length = np.linalg.norm(normal)
        if length < 1e-12:
            continue
        normal /= length
        count = int(np.count_nonzero(np.abs((subset - a) @ normal) < tolerance_m))
        if count > best_count:
            best, best_count = np.append(normal, -normal @ a), count
    if best is None:
        return None
    inliers = points[np.abs(points @ best[:3] + best[3]) < tolerance_m]
    if inliers.shape[0] >= 3:
        centre = inliers.mean(axis=0)
        normal = np.linalg.svd(inliers - centre, full_matrices=False)[2][-1]
        best = np.append(normal, -normal @ centre)
    return best


def segment_edge(observation: Observation, *, task: str = "edges", seed: int = 0,
                 plane_tolerance_m: float = 0.004, gradient_threshold: float = 150) -> Grasp:
    """Everything off the RANSAC table plane is cloth; 5 x 5 close then open; a random
    boundary pixel whose (normalised) Scharr gradient of the cloth mask exceeds 150; the
    direction up that gradient, into the cloth."""
    method = "segment-edge"
    depth = filled_depth(observation)
    if isinstance(depth, str):
        return Grasp.none(method, depth)
    if observation.camera is None:
        return Grasp.none(method, "needs the camera intrinsics (to fit the table plane)")
    height, width = depth.shape
    rows, cols = np.mgrid[0:height, 0:width]
    points = observation.camera.back_project(rows.ravel(), cols.ravel(), depth.ravel())
    plane = table_plane(points, plane_tolerance_m, seed)
    if plane is None:
        return Grasp.none(method, "no table plane found")
    off_plane = (np.abs(points @ plane[:3] + plane[3]) >= plane_tolerance_m).reshape(
        height, width)
    kernel = np.ones((5, 5), np.uint8)
    cloth = cv2.morphologyEx(off_plane.astype(np.uint8), cv2.MORPH_CLOSE, kernel)
    cloth = cv2.morphologyEx(cloth, cv2.MORPH_OPEN, kernel)
    gx, gy = _scharr(cloth)
    if not (np.abs(gx).max() > 0 and np.abs(gy).max() > 0):
        return Grasp.none(method, "no cloth boundary off the table plane")
    strength = 0.5 * np.abs(gx) * (255 / np.abs(gx).max()) + 0.5 * np.abs(gy) * (
        255 / np.abs(gy).max())
    pixel = _random_pixel(strength > gradient_threshold, seed)
    if pixel is None:
        return Grasp.none(method, "no strong cloth-boundary gradient")
    return _along_gradient(method, pixel, gx, gy, 1.0, score=cloth)


def _ablation_region(observation: Observation, task: str, threshold: float):
    """(the pixels an ablation picks from — outer edge or corners — or why there are none,
    the inner edge)."""
    outer, inner, corner = prepare_masks(observation.outer, observation.inner,
                                         observation.corner, threshold)
    region = corner if task == "corners" else outer
    if region is None or not region.any():
        return f"no {'corner' if task == 'corners' else 'outer-edge'} pixels", inner
    return region, inner


def no_direction_prediction(observation: Observation, *, task: str = "edges", seed: int = 0,
                            threshold: float = 0.5) -> Grasp:
    """Ablation: a random outer-edge (or corner) pixel, the direction toward the centre of
    the outer edges' (or corners') bounding box."""
    method = "no-direction-prediction"
    region, _ = _ablation_region(observation, task, threshold)
    if isinstance(region, str):
        return Grasp.none(method, region)
    row, col = _random_pixel(region, seed)
    x, y, w, h = cv2.boundingRect(region.astype(np.uint8))
    dx, dy = x + 0.5 * w - col, y + 0.5 * h - row
    if dx == 0 and dy == 0:
        return Grasp.none(method, "the pixel is the bounding box's centre")
    return Grasp.at(method, row, col, dx, dy)


def no_directional_uncertainty(observation: Observation, *, task: str = "edges",
                               seed: int = 0, threshold: float = 0.5) -> Grasp:
    """Ablation: a random outer-edge (or corner) pixel, our direction (toward its nearest
    inner-edge pixel) without the uncertainty."""
    method = "no-directional-uncertainty"
    region, inner = _ablation_region(observation, task, threshold)
    if isinstance(region, str):
        return Grasp.none(method, region)
    if inner is None or not inner.any():
        return Grasp.none(method, "no inner-edge pixels")
    row, col = _random_pixel(region, seed)
    inner_row, inner_col = nearest_pixels(np.array([row]), np.array([col]), inner)
    if inner_row[0] < 0:
        return Grasp.none(method, "no inner-edge pixels")
    return Grasp.at(method, row, col, float(inner_col[0] - col), float(inner_row[0] - row))
