"""Seeded edge masks of the shapes grasp selection must stay fast and exact on (shared by
tests/grasp/test_direction.py and bench/bench_grasp.py).

Every generator returns ``(outer, inner)``, two bool (H, W) masks: a cloth-like blob's outer
band (the pixels within ``band`` px of its border, inside it) and the inner band next to it
(the following ``inner_band`` px), as the labels and a sharp network prediction give them.
"""

from __future__ import annotations

import cv2
import numpy as np

FRAME = (576, 640)  # (H, W) of the Kinect depth frame the masks come at


def star_blob(shape=FRAME, center=None, radius=(120, 230), seed=0, lobes=12) -> np.ndarray:
    """A filled star-shaped blob: its border at angle θ lies at a smooth random radius in
    ``radius`` (a few random harmonics, like a crumpled cloth's outline)."""
    rng = np.random.default_rng(seed)
    height, width = shape
    cy, cx = (height / 2, width / 2) if center is None else center
    theta = np.linspace(0, 2 * np.pi, 720, endpoint=False)
    wobble = np.zeros_like(theta)
    for harmonic in range(1, lobes + 1):
        phase = rng.uniform(0, 2 * np.pi)
        wobble += rng.normal() / np.sqrt(harmonic) * np.cos(harmonic * theta + phase)
    wobble = (wobble - wobble.min()) / max(float(np.ptp(wobble)), 1e-9)
    r = radius[0] + (radius[1] - radius[0]) * wobble
    polygon = np.stack([cx + r * np.cos(theta), cy + r * np.sin(theta)], axis=1)
    mask = np.zeros(shape, np.uint8)
    cv2.fillPoly(mask, [np.round(polygon * 16).astype(np.int32)], 1, cv2.LINE_8, shift=4)
    return mask.astype(bool)


def bands(mask: np.ndarray, band: int, inner_band: int | None = None):
    """(outer, inner) bands of a filled mask: distance to the border (exact Euclidean, the
    border pixels at 1) in [1, band] and in (band, band + inner_band]."""
    inner_band = band if inner_band is None else inner_band
    padded = np.pad(mask.astype(np.uint8), 1)  # the frame's edge is a border too
    distance = cv2.distanceTransform(padded, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)[1:-1, 1:-1]
    outer = mask & (distance <= band)
    inner = mask & (distance > band) & (distance <= band + inner_band)
    return outer, inner


def thin_band(band=4, inner_band=None, seed=0, shape=FRAME, radius=(120, 230)):
    """The long thin band: a star blob of radius 120-230 px with a ``band``-px outer edge
    (4 px: about 6 000 outer pixels along about 1 500 px of border; 1 or 2 px: the edges of a
    sharp prediction)."""
    return bands(star_blob(shape, radius=radius, seed=seed), band, inner_band)


def small_pieces(count=40, seed=0, shape=FRAME, radius=(6, 16), band=3):
    """Many small blobs (a cluttered or torn prediction), each with its own bands; the
    pieces may touch or overlap. The default, 40 blobs of radius 6-16 px with 3 px bands,
    has about 6 000 outer pixels, as the thin band."""
    rng = np.random.default_rng(seed)
    height, width = shape
    mask = np.zeros(shape, bool)
    for i in range(count):
        r_max = rng.uniform(radius[0], radius[1])
        center = (rng.uniform(r_max, height - r_max), rng.uniform(r_max, width - r_max))
        mask |= star_blob(shape, center, (0.6 * r_max, r_max), seed=seed * 1000 + i, lobes=4)
    return bands(mask, band)


# name -> masks: the shapes the bench times and the tests compare with the reference
SHAPES = {
    "thin band 4 px": lambda seed=0: thin_band(4, seed=seed),
    "edge 2 px": lambda seed=0: thin_band(2, seed=seed),
    "edge 1 px": lambda seed=0: thin_band(1, seed=seed),
    "small pieces": lambda seed=0: small_pieces(seed=seed),
    # dense, like the simulated ground truth: a smaller cloth with 8 px bands
    "thick band 8 px": lambda seed=0: thin_band(8, seed=seed, radius=(60, 110)),
}
# bigger than the others (about 9 000 outer pixels): timed, to show how the cost grows
LARGE_SHAPES = {
    "many pieces (45, r 8-24)": lambda seed=0: small_pieces(45, seed, radius=(8, 24)),
}
