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

    def depth_image(self, entity: str, depth_mm: np.ndarray) -> None:
        self.stream.log(entity, self._rr.DepthImage(np.asarray(depth_mm, dtype=np.uint16),
                                                    meter=1000.0))

    # -- 3-D scenes ----------------------------------------------------------------------
    def camera(self, entity: str, camera_matrix: np.ndarray, size: tuple[int, int],
               rotation: np.ndarray, position: np.ndarray) -> None:
        """A pinhole camera (OpenCV axes: x right, y down, z forward) posed in its parent."""
        rr = self._rr
        self.stream.log(entity, rr.Transform3D(translation=position, mat3x3=rotation),
                        static=True)
        self.stream.log(entity, rr.Pinhole(image_from_camera=camera_matrix, width=size[0],
                                           height=size[1], camera_xyz=rr.ViewCoordinates.RDF),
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
        """Names and colors of segmentation class ids, for ``entity`` and below (static)."""
        self.stream.log(entity, self._rr.AnnotationContext(
            [self._rr.AnnotationInfo(id=i, label=label, color=rgb) for i, label, rgb in classes]),
            static=True)

    def segmentation(self, entity: str, class_ids: np.ndarray, opacity: float = 0.6) -> None:
        self.stream.log(entity, self._rr.SegmentationImage(np.asarray(class_ids, np.uint8),
                                                           opacity=opacity))

    def scalars(self, entity_values: dict[str, float]) -> None:
        for entity, value in entity_values.items():
            self.stream.log(entity, self._rr.Scalars(float(value)))

    def text(self, entity: str, text: str) -> None:
        self.stream.log(entity, self._rr.TextLog(text))

    def overlay_views(self, views: dict[str, list[str]]) -> None:
        """A blueprint of 2-D views, each the named entities drawn on top of each other (so
        one segmentation image can be shown over two different images without logging it
        twice); plus a time-series view for everything else."""
        rrb = __import__("rerun.blueprint", fromlist=["Blueprint"])
        panels = [rrb.Spatial2DView(name=name, origin="/", contents=contents)
                  for name, contents in views.items()]
        self.stream.send_blueprint(rrb.Blueprint(rrb.Vertical(
            rrb.Horizontal(*panels), rrb.TimeSeriesView(name="pixels per class",
                                                        origin="/counts"))))

    def image(self, entity: str, rgb: np.ndarray) -> None:
        self.stream.log(entity, self._rr.Image(np.ascontiguousarray(rgb, np.uint8)))

    def arrows2d(self, entity: str, origin, vector, rgb, label: str | None = None) -> None:
        self.stream.log(entity, self._rr.Arrows2D(origins=[origin], vectors=[vector],
                                                  colors=[rgb], labels=label and [label]))
