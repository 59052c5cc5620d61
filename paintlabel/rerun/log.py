"""The one module that knows Rerun. Stages hand it plain arrays and bytes.

Rerun is imported only when a stage is asked for ``--rrd``: its import costs time that
nobody who does not visualise should pay. Recordings are written to ``.rrd`` files (no
viewer needed); open them with ``rerun FILE.rrd`` or ``paintlabel view``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from paintlabel.errors import PaintlabelError

CAPTURE_TIMELINE = "capture"
DEVICE_TIME_TIMELINE = "device_time"


class RerunLog:
    """A Rerun recording stream saved to ``path``; close it (or use ``with``) to finish."""

    def __init__(self, path: str | Path, application_id: str = "paintlabel",
                 recording_id: str | None = None):
        import rerun as rr

        self._rr = rr
        self.path = Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise PaintlabelError(f"cannot write the Rerun file ({exc.strerror})", path) from None
        # a fixed recording id keeps .rrd output reproducible for a given seed/input
        self.stream = rr.RecordingStream(application_id, recording_id=recording_id,
                                         send_properties=False)
        # no wall-clock timeline: the same input must give the same .rrd
        self.stream.set_log_time_enabled(False)
        try:
            self.stream.save(self.path)
        except Exception as exc:  # rerun raises its own error types for I/O
            raise PaintlabelError(f"cannot write the Rerun file ({exc})", path) from None

    def __enter__(self) -> RerunLog:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self.stream.flush()
        self.stream.disconnect()

    def set_capture(self, capture_index: int, device_time_us: int | None) -> None:
        self.stream.set_time(CAPTURE_TIMELINE, sequence=capture_index)
        if device_time_us is not None:
            self.stream.set_time(DEVICE_TIME_TIMELINE, duration=device_time_us * 1e-6)

    def encoded_image(self, entity: str, data: bytes, media_type: str) -> None:
        """A JPEG or PNG logged as is (the viewer decodes it; no work here)."""
        self.stream.log(entity, self._rr.EncodedImage(contents=data, media_type=media_type))

    def depth_image(self, entity: str, depth_mm: np.ndarray,
                    range_mm: tuple[float, float] | None = None) -> None:
        """Depth in millimetres. Drawn in grays, so that the class colors drawn over it (and
        the viewer's yellow-green default colormap's lookalikes) stay apart; ``range_mm`` is
        the depth span the grays cover (:func:`paintlabel.rerun.layout.table_depth_range`)."""
        self.stream.log(entity, self._rr.DepthImage(
            np.asarray(depth_mm, dtype=np.uint16), meter=1000.0, colormap="Grayscale",
            depth_range=None if range_mm is None else [float(v) for v in range_mm]))

    # -- 3-D scenes ----------------------------------------------------------------------
    def axes(self, entity: str, kind: str) -> None:
        """What ``entity``'s 3-D axes mean, so a 3-D view starts upright: ``"z_up"`` (MuJoCo's
        world) or ``"camera"`` (a camera's own frame, OpenCV axes: x right, y down)."""
        rr = self._rr
        axes = rr.ViewCoordinates.RIGHT_HAND_Z_UP if kind == "z_up" else rr.ViewCoordinates.RDF
        self.stream.log(entity, axes, static=True)

    def camera(self, entity: str, camera_matrix: np.ndarray, size: tuple[int, int],
               rotation: np.ndarray | None = None, position: np.ndarray | None = None,
               frustum_m: float | None = None) -> None:
        """A pinhole camera (OpenCV axes: x right, y down, z forward) posed in its parent
        (metres; no pose: at the parent's origin). Images logged under ``entity`` are then
        in its pixel space, and a depth image under it is drawn in 3-D where it was seen.
        ``frustum_m``: how far out the frustum is drawn (the viewer's default is tiny)."""
        rr = self._rr
        if rotation is not None:
            self.stream.log(entity, rr.Transform3D(translation=position, mat3x3=rotation),
                            static=True)
        self.stream.log(entity, rr.Pinhole(image_from_camera=camera_matrix, width=size[0],
                                           height=size[1], camera_xyz=rr.ViewCoordinates.RDF,
                                           image_plane_distance=frustum_m),
                        static=True)

    def box(self, entity: str, center, half_size, rgb: tuple[int, int, int]) -> None:
        self.stream.log(entity, self._rr.Boxes3D(centers=[center], half_sizes=[half_size],
                                                 colors=[rgb], fill_mode="solid"), static=True)

    def solid(self, entity: str, kind: str, size, rgb: tuple[int, int, int]) -> None:
        """A rigid body's shape in its own frame, logged once: MuJoCo's ``box`` (half sizes),
        ``capsule`` and ``cylinder`` (radius, half length along z), ``sphere`` (radius)."""
        rr, size = self._rr, np.asarray(size, float)
        if kind == "box":
            shape = rr.Boxes3D(half_sizes=[size[:3]], colors=[rgb], fill_mode="solid")
        elif kind == "capsule":
            shape = rr.Capsules3D(lengths=[2 * size[1]], radii=[size[0]],
                                  translations=[[0.0, 0.0, -size[1]]], colors=[rgb])
        elif kind == "cylinder":
            shape = rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], colors=[rgb])
        else:
            shape = rr.Ellipsoids3D(half_sizes=[[size[0]] * 3], colors=[rgb],
                                    fill_mode="solid")
        self.stream.log(entity, shape, static=True)

    def pose(self, entity: str, position, rotation: np.ndarray) -> None:
        """This moment's pose of ``entity`` in its parent (rotation: 3 x 3, columns = axes)."""
        self.stream.log(entity, self._rr.Transform3D(translation=np.asarray(position, float),
                                                     mat3x3=np.asarray(rotation, float)))

    def set_step(self, timeline: str, step: int) -> None:
        """The time cursor on a sequence timeline (``epoch``, ``attempt``)."""
        self.stream.set_time(timeline, sequence=int(step))

    def set_seconds(self, timeline: str, seconds: float) -> None:
        self.stream.set_time(timeline, duration=float(seconds))

    def arrows3d(self, entity: str, origin, vector, rgb, label: str | None = None) -> None:
        self.stream.log(entity, self._rr.Arrows3D(origins=[origin], vectors=[vector],
                                                  colors=[rgb], labels=label and [label]))

    def mesh_surface(self, entity: str, triangles: np.ndarray, texcoords: np.ndarray,
                     texture_rgb: np.ndarray) -> None:
        """The parts of a deforming mesh that never change, logged once (static)."""
        self.stream.log(entity, self._rr.Mesh3D.from_fields(
            triangle_indices=triangles, vertex_texcoords=texcoords,
            albedo_texture_buffer=np.ascontiguousarray(texture_rgb, dtype=np.uint8).tobytes(),
            albedo_texture_format=self._rr.components.ImageFormat(
                width=texture_rgb.shape[1], height=texture_rgb.shape[0],
                color_model="RGB", channel_datatype="U8")), static=True)

    def mesh_colored(self, entity: str, triangles: np.ndarray, rgb: tuple[int, int, int]
                     ) -> None:
        """The unchanging part of a deforming mesh of one color, logged once (static)."""
        self.stream.log(entity, self._rr.Mesh3D.from_fields(triangle_indices=triangles,
                                                            albedo_factor=[*rgb, 255]),
                        static=True)

    def mesh_vertices(self, entity: str, vertices: np.ndarray) -> None:
        """This moment's vertex positions of a mesh whose surface was logged once."""
        self.stream.log(entity, self._rr.Mesh3D.from_fields(vertex_positions=vertices))

    # -- labels --------------------------------------------------------------------------
    def annotation_context(self, entity: str, classes: list[tuple[int, str, tuple]]) -> None:
        """Names and colors (RGB or RGBA) of segmentation class ids, for ``entity`` and below
        (static)."""
        self.stream.log(entity, self._rr.AnnotationContext(
            [self._rr.AnnotationInfo(id=i, label=label, color=rgb) for i, label, rgb in classes]),
            static=True)

    def segmentation(self, entity: str, class_ids: np.ndarray, opacity: float = 0.6) -> None:
        self.stream.log(entity, self._rr.SegmentationImage(np.asarray(class_ids, np.uint8),
                                                           opacity=opacity))

    def labelled_points(self, entity: str, points_m: np.ndarray, class_ids: np.ndarray,
                        radius_m: float = 0.002) -> None:
        """3-D points colored through the annotation context by their class ids."""
        self.stream.log(entity, self._rr.Points3D(np.asarray(points_m, np.float32),
                                                  class_ids=np.asarray(class_ids, np.uint16),
                                                  radii=radius_m))

    def series_style(self, entity: str, name: str, rgb: tuple[int, int, int]) -> None:
        """The name and line color of the time series at ``entity`` (static): a class's
        curve in the class's own color."""
        self.stream.log(entity, self._rr.SeriesLines(colors=[rgb], names=[name]), static=True)

    def scalars(self, entity_values: dict[str, float]) -> None:
        for entity, value in entity_values.items():
            self.stream.log(entity, self._rr.Scalars(float(value)))

    def text(self, entity: str, text: str) -> None:
        self.stream.log(entity, self._rr.TextLog(text))

    def document(self, entity: str, markdown: str, static: bool = False) -> None:
        """A Markdown text shown whole in a text view (the latest one at the time cursor)."""
        self.stream.log(entity, self._rr.TextDocument(markdown, media_type="text/markdown"),
                        static=static)

    def layout(self, layout) -> None:
        """Send a :class:`paintlabel.rerun.layout.Layout` as the recording's blueprint."""
        self.stream.send_blueprint(blueprint_of(layout))

    def image(self, entity: str, rgb: np.ndarray) -> None:
        self.stream.log(entity, self._rr.Image(np.ascontiguousarray(rgb, np.uint8)))

    def arrows2d(self, entity: str, origin, vector, rgb, label: str | None = None) -> None:
        self.stream.log(entity, self._rr.Arrows2D(origins=[origin], vectors=[vector],
                                                  colors=[rgb], labels=label and [label]))


def blueprint_of(layout):
    """The Rerun blueprint of a :class:`paintlabel.rerun.layout.Layout`."""
    import rerun.blueprint as rrb

    from paintlabel.rerun.layout import View

    def build(item):
        if isinstance(item, View):
            return _view(rrb, item)
        children = [build(child) for child in item.items]
        if item.arrange == "tabs":
            return rrb.Tabs(*children, name=item.name)
        if item.arrange == "grid":
            return rrb.Grid(*children, name=item.name)
        shares = None if item.shares is None else list(item.shares)
        if item.arrange == "horizontal":
            return rrb.Horizontal(*children, column_shares=shares, name=item.name)
        return rrb.Vertical(*children, row_shares=shares, name=item.name)

    # the selection and blueprint panels start folded away: the views get the window
    return rrb.Blueprint(build(layout.root), rrb.TimePanel(timeline=layout.timeline),
                         rrb.BlueprintPanel(state="collapsed"),
                         rrb.SelectionPanel(state="collapsed"))


def _view(rrb, view):
    contents = list(view.contents) if view.contents else "$origin/**"
    common = {"origin": view.origin, "contents": contents, "name": view.name}
    if view.kind == "2d":
        bounds = None if view.bounds is None else rrb.VisualBounds2D(
            x_range=list(view.bounds[:2]), y_range=list(view.bounds[2:]))
        return rrb.Spatial2DView(**common, visual_bounds=bounds)
    if view.kind == "3d":
        eye = None
        if view.eye is not None:
            up = view.eye[2] if len(view.eye) > 2 else (0.0, 0.0, 1.0)
            eye = rrb.EyeControls3D(position=list(view.eye[0]), look_target=list(view.eye[1]),
                                    eye_up=list(up))
        return rrb.Spatial3DView(**common, eye_controls=eye)
    if view.kind == "series":
        return rrb.TimeSeriesView(**common)
    if view.kind == "text":
        return rrb.TextDocumentView(**common)
    return rrb.TextLogView(**common)
