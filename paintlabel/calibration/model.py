"""Typed camera models: intrinsics of one camera mode, rigid extrinsics, a whole device.

Conventions are the Azure Kinect SDK's, so numbers can be compared with it directly:
pixel (0, 0) is the *centre* of the top-left pixel, 3-D points are in millimetres, and each
camera's extrinsics map depth-camera coordinates into that camera.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from paintlabel.errors import CalibrationError

#: Lens models, as the ``model`` field of :class:`Intrinsics` spells them.
MODEL_BROWN_CONRADY = "brown_conrady"
MODEL_RATIONAL_6KT = "rational_6kt"
LENS_MODELS = (MODEL_BROWN_CONRADY, MODEL_RATIONAL_6KT)


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole + distortion parameters of one camera in one output mode, in pixels.

    ``k1..k6`` are the rational radial terms (numerator k1-k3, denominator k4-k6), ``p1, p2``
    the tangential terms, ``codx, cody`` the centre of distortion in normalised coordinates
    (always 0 for Brown-Conrady). ``metric_radius`` bounds the normalised radius within which
    the lens model is trusted; points beyond it are reported invalid.
    """

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    k1: float
    k2: float
    k3: float
    k4: float
    k5: float
    k6: float
    codx: float
    cody: float
    p1: float
    p2: float
    metric_radius: float
    model: str = MODEL_BROWN_CONRADY

    def __post_init__(self) -> None:
        # Checked here rather than only in the parser so hand-built intrinsics (tests, the
        # simulator) cannot silently carry a model the projection code would misinterpret.
        if self.model not in LENS_MODELS:
            raise CalibrationError(
                f"unknown lens model {self.model!r} (expected one of {LENS_MODELS})"
            )
        if not (self.fx > 0 and self.fy > 0):
            raise CalibrationError(
                f"focal lengths must be positive, got fx={self.fx}, fy={self.fy}"
            )
        if self.width <= 0 or self.height <= 0:
            raise CalibrationError(f"image size must be positive, got {self.width}x{self.height}")

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) in pixels, OpenCV's order."""
        return (self.width, self.height)

    def camera_matrix(self) -> np.ndarray:
        """The 3x3 OpenCV camera matrix K (float64)."""
        return np.array(
            [[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]], dtype=np.float64
        )

    def distortion(self) -> np.ndarray:
        """OpenCV rational-model coefficients ``[k1, k2, p1, p2, k3, k4, k5, k6]`` (float64).

        Exact for Brown-Conrady only: Rational6KT shifts the centre of distortion and drops the
        factor 2 on the tangential cross terms, which no OpenCV model expresses, so asking for
        it is an error rather than a silently wrong answer.
        """
        if self.model != MODEL_BROWN_CONRADY:
            raise CalibrationError(
                f"the {self.model} lens model has no OpenCV equivalent; use "
                "paintlabel.calibration.project/unproject instead"
            )
        return np.array(
            [self.k1, self.k2, self.p1, self.p2, self.k3, self.k4, self.k5, self.k6],
            dtype=np.float64,
        )


def _frozen_array(values: object, shape: tuple[int, ...], name: str) -> np.ndarray:
    array = np.array(values, dtype=np.float64)
    if array.shape != shape:
        raise CalibrationError(f"{name} must have shape {shape}, got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise CalibrationError(f"{name} must be finite")
    array.setflags(write=False)  # the dataclass is frozen; its arrays should be too
    return array


@dataclass(frozen=True, eq=False)
class Extrinsics:
    """A rigid transform ``p' = R p + t`` with t in millimetres (the SDK's unit)."""

    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    translation_mm: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        object.__setattr__(self, "rotation", _frozen_array(self.rotation, (3, 3), "rotation"))
        object.__setattr__(
            self, "translation_mm", _frozen_array(self.translation_mm, (3,), "translation_mm")
        )

    # numpy arrays make the generated __eq__ ambiguous, so compare and hash by value: this
    # lets CameraCalibration / DeviceCalibration be dictionary keys (registration caches).
    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Extrinsics):
            return NotImplemented
        return bool(
            np.array_equal(self.rotation, other.rotation)
            and np.array_equal(self.translation_mm, other.translation_mm)
        )

    def __hash__(self) -> int:
        return hash((self.rotation.tobytes(), self.translation_mm.tobytes()))

    @classmethod
    def identity(cls) -> Extrinsics:
        return cls(np.eye(3), np.zeros(3))

    def apply(self, points_mm: np.ndarray) -> np.ndarray:
        """Transform (N, 3) (or (3,)) points; returns float64 of the same shape."""
        points = np.asarray(points_mm, dtype=np.float64)
        if points.shape[-1] != 3:
            raise ValueError(f"points must have a last axis of 3, got shape {points.shape}")
        return points @ self.rotation.T + self.translation_mm

    def inverse(self) -> Extrinsics:
        rotation_t = self.rotation.T
        return Extrinsics(rotation_t, -rotation_t @ self.translation_mm)

    def compose(self, first: Extrinsics) -> Extrinsics:
        """The transform that applies ``first`` and then ``self``."""
        return Extrinsics(
            self.rotation @ first.rotation,
            self.rotation @ first.translation_mm + self.translation_mm,
        )


@dataclass(frozen=True)
class CameraCalibration:
    """One camera: mode-specific intrinsics and the transform from depth-camera coordinates."""

    intrinsics: Intrinsics
    extrinsics_from_depth: Extrinsics = field(default_factory=Extrinsics.identity)


@dataclass(frozen=True)
class DeviceCalibration:
    """A device's calibration for one depth mode and one colour resolution.

    ``raw`` is the calibration.json text exactly as given, so it can be stored again (the
    frames contract keeps it in the Parquet metadata) and re-parsed for another mode.
    """

    depth_mode: str
    color_resolution: str | None
    depth: CameraCalibration
    color: CameraCalibration | None
    raw: str
    serial: str | None = None

    @property
    def depth_to_color(self) -> Extrinsics:
        """Depth-camera coordinates (mm) to colour-camera coordinates (mm)."""
        if self.color is None:
            raise CalibrationError("this calibration has no colour camera (colour resolution off)")
        # Both cameras' Rt are relative to the depth camera's own frame; the SDK still composes
        # them (target after inverse-of-source), which matters if D0's Rt is not the identity.
        return self.color.extrinsics_from_depth.compose(self.depth.extrinsics_from_depth.inverse())

    @property
    def color_to_depth(self) -> Extrinsics:
        return self.depth_to_color.inverse()
