"""The grasp record (docs/contracts.md) and its poses."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class GraspPoses:
    """World-frame 4 x 4 poses of the gripper's tool centre point (the midpoint between the
    fingertips) for a sliding pinch grasp; see :mod:`paintlabel.grasp.poses`."""

    point: np.ndarray  # (3,) the grasp point on the cloth, world metres
    direction: np.ndarray  # (3,) unit, horizontal: the slide direction in the world
    pregrasp: np.ndarray  # top-down, above the point, rotated about world z by the angle
    tilted: np.ndarray  # tilted 45 degrees, lower fingertip at the grasp point
    pre_slide: np.ndarray  # tilted, 2 cm before the point along the slide direction
    post_slide: np.ndarray  # tilted, 4 cm past it

    def to_dict(self) -> dict:
        return {name: np.asarray(getattr(self, name)).round(6).tolist() for name in (
            "point", "direction", "pregrasp", "tilted", "pre_slide", "post_slide")}


@dataclass(frozen=True)
class Grasp:
    """A selected grasp in the image, or "no grasp" with the reason (``found`` False).

    ``u, v`` is the pixel (column, row); ``alpha`` the grasp direction's angle in radians
    from the image's +x axis toward +y; ``direction`` = (cos alpha, sin alpha), pointing from
    the edge into the cloth; ``uncertainty`` our method's score (lower is surer; NaN for
    methods that have none).
    """

    method: str
    u: int | None = None
    v: int | None = None
    alpha: float = math.nan
    uncertainty: float = math.nan
    reason: str | None = None  # why there is no grasp
    poses: GraspPoses | None = None
    extra: dict = field(default_factory=dict, compare=False)  # method-specific details

    @property
    def found(self) -> bool:
        return self.reason is None

    @property
    def direction(self) -> tuple[float, float]:
        return (math.cos(self.alpha), math.sin(self.alpha))

    @classmethod
    def none(cls, method: str, reason: str) -> Grasp:
        return cls(method=method, reason=reason)

    @classmethod
    def at(cls, method: str, row: int, col: int, dx: float, dy: float,
           uncertainty: float = math.nan, **extra) -> Grasp:
        return cls(method=method, u=int(col), v=int(row), alpha=math.atan2(dy, dx),
                   uncertainty=float(uncertainty), extra=extra)

    def to_dict(self) -> dict:
        body = {"method": self.method, "found": self.found, "reason": self.reason}
        if self.found:
            body.update(u=self.u, v=self.v, alpha=self.alpha, direction=list(self.direction),
                        uncertainty=None if math.isnan(self.uncertainty) else self.uncertainty)
        if self.poses is not None:
            body["poses"] = self.poses.to_dict()
        return body
