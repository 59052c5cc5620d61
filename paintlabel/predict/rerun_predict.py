"""What predict shows in Rerun, per capture on the ``capture`` timeline: the depth with the
predicted regions (at the model's thresholds) and the chosen grasp, and each class's
probability map on its own.

Entities::

    camera/depth, camera/regions, camera/grasps/ours     (paintlabel.grasp.rerun_grasp)
    probability/<class>                                  8-bit probabilities, full frame
    capture                                              the capture's name and its grasp
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from paintlabel.grasp.rerun_grasp import GraspImages, grasp_text
from paintlabel.overlay import annotation_classes
from paintlabel.rerun.layout import Bounds, Layout, View, column, row
from paintlabel.rerun.log import CAPTURE_TIMELINE
from schemas.labels import MASK_CLASSES


def predict_layout(bounds: Bounds | None = None, base: str = "camera/depth") -> Layout:
    """``base``: the image under the regions (the depth; ``paintlabel view`` of a predict
    folder, which keeps no depth, uses the saved overlay)."""
    maps = column(*(View("2d", f"p({cls})", "probability", (f"probability/{cls}",), bounds)
                    for cls in MASK_CLASSES))
    camera = View("2d", "depth, predicted regions and grasp", "camera",
                  (base, "camera/regions", "camera/grasps/**"), bounds)
    left = column(camera, View("text", "capture", "capture"), shares=(4.0, 1.0))
    return Layout(row(left, maps, shares=(2.0, 1.0)), CAPTURE_TIMELINE)


def log_probabilities(log, maps) -> None:
    """Each class's 8-bit probability map at ``probability/<class>``, as a gray image."""
    for cls, image in zip(MASK_CLASSES, maps, strict=True):
        log.image(f"probability/{cls}", np.repeat(image[:, :, None], 3, axis=2))


class PredictRerun:
    def __init__(self, path: Path):
        from paintlabel.rerun.log import RerunLog

        self.log = RerunLog(path, application_id="paintlabel-predict", recording_id="predict")
        self.log.annotation_context("/", annotation_classes())
        self.log.layout(predict_layout())
        self.images = GraspImages(self.log, "camera")

    def capture(self, number: int, name: str, observation, probability: np.ndarray,
                grasp) -> None:
        self.log.set_capture(number, None)
        self.images.observation(observation)
        self.images.grasp(grasp)
        log_probabilities(self.log, probability)
        self.log.document("capture", f"## {name}\n\n{grasp_text(grasp)}")

    def close(self) -> None:
        self.log.layout(predict_layout(self.images.bounds))  # opens on where the cloth was
        self.log.close()
