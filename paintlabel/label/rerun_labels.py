"""What the label stage shows in Rerun: per recording, the registered color and the depth with
the mask as a segmentation image over both, the split, and pixel counts per class."""

from __future__ import annotations

from pathlib import Path

from paintlabel.io.png import decode_png
from paintlabel.label.capture import LabeledCapture
from paintlabel.label.sources import FrameSource
from paintlabel.overlay import annotation_classes, class_ids
from schemas.labels import MASK_CLASSES


class LabelRerun:
    def __init__(self, path: Path, sources: list[FrameSource]):
        from paintlabel.rerun_log import RerunLog

        self.log_ = RerunLog(path, application_id="paintlabel-label", recording_id="label")
        self.log_.annotation_context("/", annotation_classes())
        views = {}
        for source in sources:
            name = source.recording
            views[f"{name}: color + labels"] = [f"/{name}/color", f"/{name}/labels"]
            views[f"{name}: depth + labels"] = [f"/{name}/depth", f"/{name}/labels"]
        self.log_.overlay_views(views)

    def log(self, split: str, result: LabeledCapture) -> None:
        row = result.row
        name = result.recording
        self.log_.set_capture(result.capture_index, result.timestamp_us)
        self.log_.encoded_image(f"{name}/color", row["color"]["bytes"], "image/png")
        self.log_.depth_image(f"{name}/depth", decode_png(row["depth"]["bytes"]))
        self.log_.segmentation(f"{name}/labels", class_ids(decode_png(row["mask"]["bytes"])))
        self.log_.text(f"{name}/split", split)
        self.log_.scalars({f"counts/{name}/{cls}": count
                           for cls, count in zip(MASK_CLASSES, result.positives, strict=True)})

    def close(self) -> None:
        self.log_.close()
