"""What each stage's Rerun recording shows, as plain data: views, how they are arranged, and
the timeline the time panel opens on.

A stage describes its layout here and :mod:`paintlabel.rerun.log` turns the description into
a Rerun blueprint, so no stage module imports Rerun and tests can check a layout (every view
names entities the recording really has) without a viewer.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

Bounds = tuple[float, float, float, float]  # x_min, x_max, y_min, y_max in pixels
Vec3 = tuple[float, float, float]

KINDS = ("2d", "3d", "series", "text", "log")


@dataclass(frozen=True)
class View:
    kind: str  # one of KINDS: 2-D image space, 3-D space, time series, text document, text log
    name: str
    origin: str
    # entities drawn, top last (a mask over an image); empty: everything under ``origin``
    contents: tuple[str, ...] = ()
    bounds: Bounds | None = None  # 2d: the part of the image the view opens on
    # 3d: the eye's position, the point it looks at, and optionally its up (default: z)
    eye: tuple[Vec3, ...] | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"unknown view kind {self.kind!r}")

    def entities(self) -> tuple[str, ...]:
        return self.contents or (self.origin,)


@dataclass(frozen=True)
class Panel:
    arrange: str  # "horizontal", "vertical", "grid" or "tabs"
    items: tuple[View | Panel, ...]
    shares: tuple[float, ...] | None = None  # relative sizes (not for tabs or grids)
    name: str | None = None


@dataclass(frozen=True)
class Layout:
    root: Panel
    timeline: str  # the timeline the viewer opens on
    notes: dict[str, str] = field(default_factory=dict)

    def views(self) -> list[View]:
        return list(_walk(self.root))


def _walk(item: View | Panel) -> Iterator[View]:
    if isinstance(item, View):
        yield item
        return
    for child in item.items:
        yield from _walk(child)


def row(*items: View | Panel, shares: tuple[float, ...] | None = None) -> Panel:
    return Panel("horizontal", tuple(items), shares)


def column(*items: View | Panel, shares: tuple[float, ...] | None = None) -> Panel:
    return Panel("vertical", tuple(items), shares)


def grid(*items: View | Panel) -> Panel:
    return Panel("grid", tuple(items))


def tabs(*items: View | Panel) -> Panel:
    return Panel("tabs", tuple(items))


def table_depth_range(depth_mm: np.ndarray, above_mm: float = 60.0, below_mm: float = 8.0
                      ) -> tuple[float, float] | None:
    """The depth range (mm) a depth image is drawn over: from ``above_mm`` in front of the
    table to just behind it.

    The table is the far plane most pixels see (the 90th percentile of valid depth: the cloth
    and anything else are in front of it). Drawing only this thin slab spreads the whole
    colormap over the cloth's few centimetres, so a fold a few millimetres high shows;
    the default range of the viewer (all depths, near zero to the far wall) leaves the
    cloth one flat shade.
    """
    valid = depth_mm[depth_mm > 0]
    if valid.size == 0:
        return None
    table = float(np.percentile(valid, 90))
    return table - above_mm, table + below_mm


def region_bounds(class_ids: np.ndarray, margin: float = 0.35, min_px: int = 160
                  ) -> Bounds | None:
    """The box around the labelled pixels, grown by ``margin`` of its size on each side and
    to at least ``min_px``, so a view opens on the cloth rather than the whole room."""
    ys, xs = np.nonzero(class_ids)
    if xs.size == 0:
        return None
    height, width = class_ids.shape
    return (*_grow(xs.min(), xs.max() + 1, width, margin, min_px),
            *_grow(ys.min(), ys.max() + 1, height, margin, min_px))


def union_bounds(first: Bounds | None, second: Bounds | None) -> Bounds | None:
    """The smallest box holding both (either may be None)."""
    if first is None or second is None:
        return first or second
    return (min(first[0], second[0]), max(first[1], second[1]),
            min(first[2], second[2]), max(first[3], second[3]))


def projected_bounds(points_px: np.ndarray, size: tuple[int, int], margin: float = 0.05
                     ) -> Bounds:
    """The box around image points (N x 2, pixels), grown a little, inside the image."""
    width, height = size
    x0, y0 = points_px.min(axis=0)
    x1, y1 = points_px.max(axis=0)
    return (*_grow(max(x0, 0), min(x1, width), width, margin, 0),
            *_grow(max(y0, 0), min(y1, height), height, margin, 0))


def _grow(low: float, high: float, limit: int, margin: float, min_px: int
          ) -> tuple[float, float]:
    pad = max((high - low) * margin, (min_px - (high - low)) / 2, 0.0)
    low, high = max(float(low) - pad, 0.0), min(float(high) + pad, float(limit))
    return low, high
