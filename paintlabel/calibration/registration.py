"""Per-frame registration between the depth and colour images of one device.

``register_color_to_depth`` runs once per frame in the labelling stage, so the expensive part
(inverting the depth lens model for every pixel) is done once per calibration and cached; a
frame then costs a few multiply-adds per pixel, the forward colour lens model and one
``cv2.remap``.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np

from paintlabel.errors import CalibrationError

from .lens import distort_inplace, undistort
from .model import DeviceCalibration, Extrinsics, Intrinsics


@lru_cache(maxsize=16)
def pixel_rays(intrinsics: Intrinsics) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Undistorted normalised coordinates (X/Z, Y/Z) of every pixel centre, and validity.

    Returns read-only (H, W) float64 arrays ``x, y`` (0 where invalid) and a bool ``valid``.
    This is the SDK's "xy table"; it is cached per intrinsics because computing it is an
    iterative solve over every pixel (~0.1 s), while it never changes within a recording.
    """
    h, w = intrinsics.height, intrinsics.width
    grid_v, grid_u = np.mgrid[0:h, 0:w].astype(np.float64)
    x, y, valid = undistort(np.stack([grid_u.ravel(), grid_v.ravel()], axis=1), intrinsics)
    x = np.where(valid, x, 0.0).reshape(h, w)
    y = np.where(valid, y, 0.0).reshape(h, w)
    valid = valid.reshape(h, w)
    for array in (x, y, valid):
        array.setflags(write=False)
    return x, y, valid


def _check_depth(depth: np.ndarray, intr: Intrinsics) -> np.ndarray:
    depth = np.asarray(depth)
    if depth.shape != (intr.height, intr.width):
        raise CalibrationError(
            f"depth image is {depth.shape[1::-1] if depth.ndim >= 2 else depth.shape}, "
            f"the calibration's depth mode is {intr.width}x{intr.height}"
        )
    if depth.dtype != np.uint16:
        raise CalibrationError(f"depth image must be uint16 millimetres, got {depth.dtype}")
    return depth


def depth_to_point_cloud(
    depth: np.ndarray, intrinsics: Intrinsics
) -> tuple[np.ndarray, np.ndarray]:
    """(H, W, 3) float32 points (mm) of a uint16 depth image, and validity (depth > 0, ray ok)."""
    depth = _check_depth(depth, intrinsics)
    x, y, ray_valid = pixel_rays(intrinsics)
    z = depth.astype(np.float32)
    valid = ray_valid & (depth > 0)
    points = np.stack([x * z, y * z, z], axis=-1).astype(np.float32)
    points[~valid] = 0.0
    return points, valid


@dataclass(frozen=True)
class _DepthToColorTable:
    """Per depth pixel, the colour-frame direction R·(x, y, 1): a point at depth z lies at
    z·ray + t in colour coordinates, so a frame needs 3 multiply-adds per pixel."""

    ray_x: np.ndarray  # float32, flat
    ray_y: np.ndarray
    ray_z: np.ndarray
    valid: np.ndarray  # bool, flat: the depth lens model is invertible at this pixel
    t: np.ndarray  # float32 (3,), mm


_TABLES: OrderedDict[tuple[Intrinsics, Extrinsics], _DepthToColorTable] = OrderedDict()
_TABLES_MAX = 8
# Labelling may register frames from several threads; the LRU bookkeeping must not interleave.
_TABLES_LOCK = threading.Lock()


def _table(depth_intr: Intrinsics, depth_to_color: Extrinsics) -> _DepthToColorTable:
    key = (depth_intr, depth_to_color)
    with _TABLES_LOCK:
        table = _TABLES.get(key)
        if table is not None:
            _TABLES.move_to_end(key)
            return table
    x, y, valid = pixel_rays(depth_intr)
    rays = np.stack([x.ravel(), y.ravel(), np.ones(x.size)], axis=1) @ depth_to_color.rotation.T
    rays[~valid.ravel()] = 0.0
    table = _DepthToColorTable(
        ray_x=np.ascontiguousarray(rays[:, 0], dtype=np.float32),
        ray_y=np.ascontiguousarray(rays[:, 1], dtype=np.float32),
        ray_z=np.ascontiguousarray(rays[:, 2], dtype=np.float32),
        valid=valid.ravel().copy(),
        t=depth_to_color.translation_mm.astype(np.float32),
    )
    with _TABLES_LOCK:
        _TABLES[key] = table
        if len(_TABLES) > _TABLES_MAX:
            _TABLES.popitem(last=False)
    return table


def _require_color(calibration: DeviceCalibration) -> Intrinsics:
    if calibration.color is None:
        raise CalibrationError(
            "registration needs a colour camera, but the colour resolution is off"
        )
    return calibration.color.intrinsics


def depth_pixels_in_color(
    depth: np.ndarray, calibration: DeviceCalibration
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Where each depth pixel lands in the colour image: flat float32 (u, v, z_color), validity.

    Invalid entries (no depth, lens model not invertible or not projectable) hold arbitrary
    values. Validity does not include "inside the colour image". float32 throughout: it
    halves the memory traffic of this per-frame path and still resolves ~1e-4 px at 720p.
    """
    color_intr = _require_color(calibration)
    depth = _check_depth(depth, calibration.depth.intrinsics)
    table = _table(calibration.depth.intrinsics, calibration.depth_to_color)
    flat = depth.reshape(-1)
    z = flat.astype(np.float32)
    tx, ty, tz = (np.float32(v) for v in table.t)
    zc = table.ray_z * z
    zc += tz
    valid = flat > 0
    valid &= table.valid
    valid &= zc > 0
    # zc = tz where z = 0 and can be anything where the ray is invalid: such pixels are
    # already invalid, so let their division produce whatever (inf) without warnings.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        inv_z = np.reciprocal(zc)
        x = table.ray_x * z
        x += tx
        x *= inv_z
        y = table.ray_y * z
        y += ty
        y *= inv_z
        u, v, lens_valid = distort_inplace(x, y, color_intr)
    valid &= lens_valid
    return u, v, zc, valid


def occluded_in_color(u: np.ndarray, valid: np.ndarray, shape: tuple[int, int],
                      color_centre_x_mm: float, tolerance_px: float = 0.5) -> np.ndarray:
    """Depth pixels whose point the colour camera cannot see because something nearer is in
    the way — the colour there belongs to the occluder, so it must not label this pixel.

    The colour camera sits beside the depth camera along x (32 mm on the device), so its
    epipolar lines run along the depth image's rows. Seen from a camera on the right, the
    points of a row appear in the same left-to-right order unless one hides another: a pixel
    whose colour column is not left of every column projected by the pixels to its right is
    hidden by one of them (mirrored for a camera on the left). One cumulative minimum per
    row (~1.5 ms a frame) instead of a z-buffer over the colour image.
    """
    height, width = shape
    right = color_centre_x_mm > 0
    # Work on columns: the scan from one side is a chain of element-wise minima (maxima) of
    # whole columns, which numpy vectorises over the rows; its own accumulate along a row is
    # a scalar loop (3x slower). Columns are walked in scan order: a right-hand camera scans
    # from the right, so the transposed array holds the rightmost column first.
    order = slice(None, None, -1) if right else slice(None)
    empty = np.inf if right else -np.inf
    columns = np.full((width, height), empty, np.float32)
    np.copyto(columns, u.reshape(shape)[:, order].T, where=valid.reshape(shape)[:, order].T)
    seen = np.empty_like(columns)  # per column: the extreme column of every pixel before it
    seen[0] = empty
    combine = np.minimum if right else np.maximum
    for j in range(1, width):
        combine(seen[j - 1], columns[j - 1], out=seen[j])
    with np.errstate(invalid="ignore"):
        if right:
            hidden = columns > seen - np.float32(tolerance_px)
        else:
            hidden = columns < seen + np.float32(tolerance_px)
    hidden = hidden.T[:, order]
    return hidden.reshape(-1) & valid


def register_color_to_depth(
    color: np.ndarray, depth: np.ndarray, calibration: DeviceCalibration,
    occlusion: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """The colour image resampled onto the depth image's pixel grid.

    For each depth pixel with depth > 0: unproject with the depth intrinsics, move into the
    colour camera, project, and sample the colour image bilinearly. Returns
    ``(color_in_depth (Hd, Wd, C) uint8, valid (Hd, Wd) bool)``; invalid pixels (no depth,
    outside the lens model, not strictly inside the colour image so that all four bilinear
    neighbours exist, as in the SDK, or — with ``occlusion`` — hidden from the colour camera
    by a nearer surface, see :func:`occluded_in_color`) are 0.
    """
    color_intr = _require_color(calibration)
    color = np.asarray(color)
    if color.shape[:2] != (color_intr.height, color_intr.width) or color.ndim not in (2, 3):
        raise CalibrationError(
            f"colour image has shape {color.shape}, the calibration's colour resolution is "
            f"{color_intr.width}x{color_intr.height}"
        )
    if color.dtype != np.uint8:
        raise CalibrationError(f"colour image must be uint8, got {color.dtype}")
    hd, wd = calibration.depth.intrinsics.height, calibration.depth.intrinsics.width
    u, v, _, valid = depth_pixels_in_color(depth, calibration)
    with np.errstate(invalid="ignore"):  # u, v may be inf/NaN at invalid pixels
        valid &= u >= 0
        valid &= u < color_intr.width - 1
        valid &= v >= 0
        valid &= v < color_intr.height - 1
    if occlusion:
        centre_x = float(calibration.color_to_depth.translation_mm[0])
        valid &= ~occluded_in_color(u, valid, (hd, wd), centre_x)
    # Send invalid pixels far outside the image: remap's constant border then writes 0 there,
    # so no separate masking pass over the output is needed.
    invalid = ~valid
    far = np.float32(-16.0)
    np.copyto(u, far, where=invalid)
    np.copyto(v, far, where=invalid)
    three = color.ndim == 3 and color.shape[2] == 3
    # OpenCV's remap has a vectorised path for 4 channels but not for 3: padding to BGRA and
    # back costs 0.4 ms and saves 1 ms at 720p.
    source = cv2.cvtColor(color, cv2.COLOR_BGR2BGRA) if three else np.ascontiguousarray(color)
    out = cv2.remap(
        source,
        u.reshape(hd, wd),
        v.reshape(hd, wd),
        interpolation=cv2.INTER_LINEAR,
        borderMode=cv2.BORDER_CONSTANT,
        borderValue=0,
    )
    if three:
        out = cv2.cvtColor(out, cv2.COLOR_BGRA2BGR)
    return out, valid.reshape(hd, wd)
