"""Vectorised projection and unprojection with the Azure Kinect lens models.

Both lens models share the rational radial term ``d = (1 + k1 r² + k2 r⁴ + k3 r⁶) /
(1 + k4 r² + k5 r⁴ + k6 r⁶)`` around the centre of distortion (codx, cody). Brown-Conrady
(every retail device; codx = cody = 0) adds OpenCV's tangential terms; Rational6KT (early
devices) drops the factor 2 on the tangential cross terms. Validity follows the SDK exactly:
a normalised point whose squared radius from the centre of distortion exceeds
``metric_radius²`` is invalid, in projection and at every step of the unprojection, because
the lens fit means nothing out there and would fold far-away rays back into the image.
"""

from __future__ import annotations

import numpy as np

from .model import MODEL_RATIONAL_6KT, Intrinsics

# Unprojection follows the SDK's Newton scheme: at most 20 passes, keep the best iterate, stop
# when the error grows, and call a pixel invalid if its squared reprojection error stays above
# 1e-6 px². (In float64 a converged pixel ends near 1e-20 px², far below that bar.)
_MAX_PASSES = 20
_CONVERGED_SQ_PX = 1e-22
_INVALID_SQ_PX = 1e-6


def distort(
    x: np.ndarray, y: np.ndarray, intr: Intrinsics
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pixel coordinates (u, v) of normalised image points (x, y) = (X/Z, Y/Z), and validity.

    Computes in the dtype of ``x`` (float32 for per-frame registration, float64 otherwise).
    """
    dtype = np.result_type(np.asarray(x).dtype, np.float32)
    return distort_inplace(np.array(x, dtype=dtype), np.array(y, dtype=dtype), intr)


def distort_inplace(
    x: np.ndarray, y: np.ndarray, intr: Intrinsics
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`distort` that overwrites ``x`` and ``y`` with u and v (returned as such).

    Registration calls this on 370k points a frame, where every temporary array costs; so the
    polynomial is in Horner form, focal lengths are folded into the tangential coefficients,
    and all work happens in three scratch buffers.
    """
    f = x.dtype.type
    if intr.codx:
        x -= f(intr.codx)
    if intr.cody:
        y -= f(intr.cody)
    x2 = x * x
    y2 = y * y
    rs = x2 + y2
    valid = rs <= f(intr.metric_radius) * f(intr.metric_radius)
    radial = any((intr.k1, intr.k2, intr.k3, intr.k4, intr.k5, intr.k6))
    tangential = bool(intr.p1 or intr.p2)
    cross = x * y if tangential else None
    # Terms whose coefficients are all zero are skipped, not multiplied by zero: the result
    # is the same to the bit and an ideal (e.g. simulated) lens costs a third of the time.
    if radial:
        a = _one_plus_cubic(rs, intr.k1, intr.k2, intr.k3, f)
        b = _one_plus_cubic(rs, intr.k4, intr.k5, intr.k6, f)
        if not b.all():
            b[b == 0] = 1  # the SDK treats a zero denominator as 1 rather than dividing by it
        a /= b  # a is now the radial factor d
        x *= a
        y *= a
    if not tangential:
        x *= f(intr.fx)
        x += f(intr.fx * intr.codx + intr.cx)
        y *= f(intr.fy)
        y += f(intr.fy * intr.cody + intr.cy)
        return x, y, valid
    # Brown-Conrady has 2·p·x·y cross terms; Rational6KT has p·x·y.
    c = 1.0 if intr.model == MODEL_RATIONAL_6KT else 2.0
    tmp = np.empty_like(x)
    # u = fx·(x·d + p2·(r² + 2x²) + c·p1·x·y + codx) + cx, expanded to multiply-adds
    x *= f(intr.fx)
    x += np.multiply(rs, f(intr.fx * intr.p2), out=tmp)
    x += np.multiply(x2, f(2 * intr.fx * intr.p2), out=tmp)
    x += np.multiply(cross, f(c * intr.fx * intr.p1), out=tmp)
    x += f(intr.fx * intr.codx + intr.cx)
    # v = fy·(y·d + p1·(r² + 2y²) + c·p2·x·y + cody) + cy
    y *= f(intr.fy)
    y += np.multiply(rs, f(intr.fy * intr.p1), out=tmp)
    y += np.multiply(y2, f(2 * intr.fy * intr.p1), out=tmp)
    y += np.multiply(cross, f(c * intr.fy * intr.p2), out=tmp)
    y += f(intr.fy * intr.cody + intr.cy)
    return x, y, valid


def _one_plus_cubic(rs: np.ndarray, c1: float, c2: float, c3: float, f) -> np.ndarray:
    """1 + c1·r² + c2·r⁴ + c3·r⁶ in Horner form, in a fresh array of rs's dtype."""
    out = rs * f(c3)
    out += f(c2)
    out *= rs
    out += f(c1)
    out *= rs
    out += f(1)
    return out


def _distort_with_jacobian(
    x: np.ndarray, y: np.ndarray, intr: Intrinsics
) -> tuple[np.ndarray, ...]:
    """Like :func:`distort` (float64) plus the 2x2 Jacobian d(u, v)/d(x, y)."""
    xp = x - intr.codx
    yp = y - intr.cody
    rs = xp * xp + yp * yp
    valid = rs <= intr.metric_radius * intr.metric_radius
    a = 1 + rs * (intr.k1 + rs * (intr.k2 + rs * intr.k3))
    b = 1 + rs * (intr.k4 + rs * (intr.k5 + rs * intr.k6))
    b = np.where(b == 0, 1.0, b)
    d = a / b
    # d' = dd/d(r²) by the quotient rule
    da = intr.k1 + rs * (2 * intr.k2 + rs * 3 * intr.k3)
    db = intr.k4 + rs * (2 * intr.k5 + rs * 3 * intr.k6)
    dd2 = 2 * (da * b - a * db) / (b * b)  # 2·d', since d(r²)/dx = 2x
    c = 1.0 if intr.model == MODEL_RATIONAL_6KT else 2.0  # cross-term factor
    p1, p2 = intr.p1, intr.p2
    u = (xp * d + (rs + 2 * xp * xp) * p2 + c * xp * yp * p1 + intr.codx) * intr.fx + intr.cx
    v = (yp * d + (rs + 2 * yp * yp) * p1 + c * xp * yp * p2 + intr.cody) * intr.fy + intr.cy
    # Derivatives of the expressions above (derived by hand, term by term).
    j00 = intr.fx * (d + xp * xp * dd2 + 6 * xp * p2 + c * yp * p1)
    j01 = intr.fx * (xp * yp * dd2 + 2 * yp * p2 + c * xp * p1)
    j10 = intr.fy * (xp * yp * dd2 + 2 * xp * p1 + c * yp * p2)
    j11 = intr.fy * (d + yp * yp * dd2 + 6 * yp * p1 + c * xp * p2)
    return u, v, valid, j00, j01, j10, j11


def project(points_mm: np.ndarray, intrinsics: Intrinsics) -> tuple[np.ndarray, np.ndarray]:
    """Project (N, 3) camera-frame points (mm) to (N, 2) float64 pixels.

    ``valid`` is False for points at or behind the camera (Z <= 0) and outside the metric
    radius; their pixels are 0. Pixels may lie outside the image: that is the caller's test.
    """
    points = np.asarray(points_mm, dtype=np.float64).reshape(-1, 3)
    z = points[:, 2]
    in_front = z > 0
    safe_z = np.where(in_front, z, 1.0)
    u, v, valid = distort_inplace(points[:, 0] / safe_z, points[:, 1] / safe_z, intrinsics)
    valid &= in_front
    pixels = np.stack([u, v], axis=1)
    pixels[~valid] = 0.0
    return pixels, valid


def _initial_guess(u: np.ndarray, v: np.ndarray, intr: Intrinsics) -> tuple[np.ndarray, np.ndarray]:
    """The SDK's starting point for Newton: invert the radial term, then a rough tangential fix."""
    xd = (u - intr.cx) / intr.fx - intr.codx
    yd = (v - intr.cy) / intr.fy - intr.cody
    rs = xd * xd + yd * yd
    a = 1 + rs * (intr.k1 + rs * (intr.k2 + rs * intr.k3))
    b = 1 + rs * (intr.k4 + rs * (intr.k5 + rs * intr.k6))
    inv = b / np.where(a == 0, 1.0, a)
    x = xd * inv
    y = yd * inv
    two_xy = 2 * x * y
    xx = x * x
    yy = y * y
    # The SDK's y correction reads (xx + 3·xx)·p1, not (yy + 3·yy)·p1. We keep its starting
    # point: it only seeds Newton, but which start is used decides, for pixels near the metric
    # radius, whether an iterate strays outside it, i.e. whether the pixel is valid.
    x_new = x - ((yy + 3 * xx) * intr.p2 + two_xy * intr.p1) + intr.codx
    y_new = y - ((xx + 3 * xx) * intr.p1 + two_xy * intr.p2) + intr.cody
    return x_new, y_new


def undistort(
    pixels: np.ndarray, intrinsics: Intrinsics
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Normalised coordinates (x, y) = (X/Z, Y/Z) of (N, 2) pixels, and validity."""
    uv = np.asarray(pixels, dtype=np.float64).reshape(-1, 2)
    u_target = uv[:, 0]
    v_target = uv[:, 1]
    x, y = _initial_guess(u_target, v_target, intrinsics)
    n = len(u_target)
    valid = np.ones(n, dtype=bool)
    best_x = x.copy()
    best_y = y.copy()
    best_err = np.full(n, np.inf)
    active = np.arange(n)
    for npass in range(_MAX_PASSES):
        if active.size == 0:
            break
        xa, ya = x[active], y[active]
        u, v, inside, j00, j01, j10, j11 = _distort_with_jacobian(xa, ya, intrinsics)
        # An iterate beyond the metric radius invalidates the pixel outright (SDK rule).
        valid[active[~inside]] = False
        ex = u_target[active] - u
        ey = v_target[active] - v
        err = ex * ex + ey * ey
        worse = err >= best_err[active]
        improved = inside & ~worse
        # Where the error grew, fall back to the best iterate so far and stop.
        idx = active[improved]
        best_err[idx] = err[improved]
        best_x[idx] = xa[improved]
        best_y[idx] = ya[improved]
        keep = improved & (err >= _CONVERGED_SQ_PX)
        if npass + 1 == _MAX_PASSES:
            break
        det = j00 * j11 - j01 * j10
        det = np.where(det == 0, np.finfo(np.float64).tiny, det)
        dx = (j11 * ex - j01 * ey) / det
        dy = (-j10 * ex + j00 * ey) / det
        x[active[keep]] = xa[keep] + dx[keep]
        y[active[keep]] = ya[keep] + dy[keep]
        active = active[keep]
    valid &= best_err <= _INVALID_SQ_PX
    return best_x, best_y, valid


def unproject(
    pixels: np.ndarray, depth_mm: np.ndarray | float, intrinsics: Intrinsics
) -> tuple[np.ndarray, np.ndarray]:
    """Back-project (N, 2) pixels at depth Z (mm, (N,) or scalar) to (N, 3) points in mm.

    ``valid`` is False where the depth is 0 or the lens model cannot be inverted (beyond the
    metric radius, or no convergence); those points are (0, 0, 0), as in the SDK.
    """
    uv = np.asarray(pixels, dtype=np.float64).reshape(-1, 2)
    depth = np.broadcast_to(np.asarray(depth_mm, dtype=np.float64), (len(uv),))
    x, y, valid = undistort(uv, intrinsics)
    valid &= depth != 0
    points = np.stack([x * depth, y * depth, depth], axis=1)
    points[~valid] = 0.0
    return points, valid
