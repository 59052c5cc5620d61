"""What the label stage shows in Rerun, per recording: the registered color, the depth and
the mask, each in its own view; the labelled depth in 3-D; pixel counts per class in the
classes' own colors; and the split of the capture under the time cursor, guard gaps
explained.

Entities (metres: the world, z up, where the recording carries its depth camera's pose, as
a simulated one does, else the depth camera's own frame; the color is registered to the
depth grid, so all three images share the depth camera)::

    <rec>/camera                               the depth camera (pinhole)
    <rec>/camera/{color, depth, labels}        the images; labels: class ids 0-4
    <rec>/cloud                                labelled depth pixels in 3-D, by class
    <rec>/split                                the capture's split, as text
    counts/<rec>/{corner, outer_edge, inner_edge}
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from paintlabel.calibration.model import Intrinsics
from paintlabel.io.png import decode_png
from paintlabel.label.capture import LabeledCapture, recording_calibration
from paintlabel.label.sources import FrameSource
from paintlabel.overlay import annotation_classes, class_color, class_ids
from paintlabel.rerun.cameras import FRUSTUM_M, depth_points, eye_over, space_of
from paintlabel.rerun.layout import (
    Bounds,
    Layout,
    Vec3,
    View,
    column,
    region_bounds,
    row,
    table_depth_range,
    tabs,
    union_bounds,
)
from paintlabel.rerun.log import CAPTURE_TIMELINE
from schemas.labels import MASK_CLASSES

CLOUD_EVERY = 2  # every second pixel of the labelled depth in 3-D: a quarter of the points


def label_layout(recordings: list[str], bounds: dict[str, Bounds] | None = None,
                 targets: dict[str, Vec3] | None = None, poses: dict | None = None
                 ) -> Layout:
    """The views of every recording (one tab each); ``bounds`` (pixels) and ``targets``
    (metres, camera frame) are where each recording's cloth was seen, when known; ``poses``
    the depth cameras' poses in the world, where known (simulated recordings)."""
    bounds, targets, poses = bounds or {}, targets or {}, poses or {}
    pages = [_recording_views(name, bounds.get(name),
                              eye_over(poses.get(name), targets.get(name), scale=0.6))
             for name in recordings]
    root = pages[0] if len(pages) == 1 else tabs(*pages)
    return Layout(root, CAPTURE_TIMELINE)


def _recording_views(name: str, bounds: Bounds | None, eye):
    camera = f"{name}/camera"
    images = row(
        View("2d", f"{name}: color + labels", camera,
             (f"{camera}/color", f"{camera}/labels"), bounds),
        View("2d", f"{name}: depth", camera, (f"{camera}/depth",), bounds),
        View("2d", f"{name}: labels", camera, (f"{camera}/labels",), bounds))
    below = row(
        View("3d", f"{name}: labelled depth", name,
             (camera, f"{camera}/depth", f"{name}/cloud"),
             eye=eye),
        View("series", f"{name}: pixels per class", f"counts/{name}"),
        View("text", f"{name}: split", f"{name}/split"), shares=(1.2, 1.2, 0.8))
    return column(images, below, shares=(1.4, 1.0))


def split_text(split: str | None, result: LabeledCapture, seconds: float | None,
               guard_seconds: float) -> str:
    """The Markdown shown for a capture: its split, or why it is in none."""
    at = "" if seconds is None else f" at {seconds:.2f} s"
    where = f"capture {result.capture_index}{at}"
    if split is not None:
        return f"## {split}\n\n{where} of `{result.recording}` is in the **{split}** split."
    from paintlabel.label.engine import GUARD

    if result.skipped == GUARD:
        return (f"## guard gap\n\n{where} is in **no split**: it lies within "
                f"{guard_seconds / 2:g} s of a boundary between blocks of two different "
                "splits. Neighbouring frames are near-duplicates, so the frames either side "
                "of a boundary are left out rather than put in two splits (the gaps in the "
                "timeline).")
    return f"## skipped\n\n{where} was not labelled: {result.skipped}."


class LabelRerun:
    """``cameras``: each recording's depth intrinsics (the grid its images are on), the
    device time (µs) its split blocks count from, and its depth camera's pose in the world
    (4 x 4, None: unknown)."""

    def __init__(self, path: Path, cameras: dict[str, tuple[Intrinsics, int, object]],
                 guard_seconds: float = 0.0):
        from paintlabel.rerun.log import RerunLog

        self.log_ = RerunLog(path, application_id="paintlabel-label", recording_id="label")
        self.log_.annotation_context("/", annotation_classes())
        self.names = list(cameras)
        self.guard_seconds = guard_seconds
        self.start_us = {name: start for name, (_, start, _) in cameras.items()}
        self.poses = {name: pose for name, (_, _, pose) in cameras.items()}
        self.matrix, self.placement = {}, {}
        for name, (intrinsics, _, pose) in cameras.items():
            self.matrix[name] = intrinsics.camera_matrix()
            # the world (z up) where the camera's pose is known, else the camera's own frame
            self.placement[name] = space_of(self.log_, name, pose)
            self.log_.camera(f"{name}/camera", self.matrix[name], intrinsics.size,
                             *self.placement[name], frustum_m=FRUSTUM_M)
            for cls in MASK_CLASSES:
                self.log_.series_style(f"counts/{name}/{cls}", cls, class_color(cls))
        self.bounds: dict[str, Bounds] = {}
        self.cloth_points: dict[str, list[np.ndarray]] = {}
        self.depth_range: dict[str, tuple[float, float] | None] = {}
        self.log_.layout(label_layout(self.names, poses=self.poses))

    @classmethod
    def for_sources(cls, path: Path, sources: list[FrameSource], guard_seconds: float
                    ) -> LabelRerun:
        return cls(path, {source.recording: (
            recording_calibration(source.facts).depth.intrinsics, source.start_us,
            source.camera_pose) for source in sources}, guard_seconds)

    def log(self, split: str | None, result: LabeledCapture) -> None:
        name, log = result.recording, self.log_
        seconds = None if result.timestamp_us is None else (
            (result.timestamp_us - self.start_us[name]) / 1e6)
        log.set_capture(result.capture_index, result.timestamp_us)
        log.document(f"{name}/split", split_text(split, result, seconds, self.guard_seconds))
        row = result.row
        if row is None:
            return
        depth = decode_png(row["depth"]["bytes"])
        ids = class_ids(decode_png(row["mask"]["bytes"]))
        if name not in self.depth_range:
            self.depth_range[name] = table_depth_range(depth)
        if ids.any():
            self.bounds[name] = union_bounds(self.bounds.get(name), region_bounds(ids))
        camera = f"{name}/camera"
        log.encoded_image(f"{camera}/color", row["color"]["bytes"], "image/png")
        log.depth_image(f"{camera}/depth", depth, self.depth_range[name])
        log.segmentation(f"{camera}/labels", ids)
        points, pixels = depth_points(depth, self.matrix[name], CLOUD_EVERY)
        labelled = ids.ravel()[pixels]
        keep = labelled > 0
        rotation, position = self.placement[name]
        log.labelled_points(f"{name}/cloud", points[keep] @ rotation.T + position,
                            labelled[keep])
        if keep.any():
            self.cloth_points.setdefault(name, []).append(points[keep].mean(axis=0))
        log.scalars({f"counts/{name}/{cls}": count
                     for cls, count in zip(MASK_CLASSES, result.positives, strict=True)})

    def close(self) -> None:
        # the layout again, now opening on where the cloth was over the whole recording (a
        # viewer shows the latest layout; one streaming live sees the first until the end)
        targets = {name: tuple(float(v) for v in np.median(points, axis=0))
                   for name, points in self.cloth_points.items()}
        self.log_.layout(label_layout(self.names, self.bounds, targets, self.poses))
        self.log_.close()
