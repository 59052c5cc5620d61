"""What training shows in Rerun: loss and metric curves per epoch (each class's curve in the
class's color), and a few validation captures with the predicted and the true mask over the
network's input, side by side, on the ``epoch`` timeline.

Entities::

    curves/loss, curves/learning_rate, curves/corner_f1_20px, curves/iou/<class>
    validation/<index>/input                        the network's input, as gray levels
    validation/<index>/{predicted, true}            class ids, registered to the input
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from paintlabel.overlay import annotation_classes, class_color, class_ids
from paintlabel.rerun.layout import Layout, View, column, grid, row
from paintlabel.train.evaluate import batch_probabilities
from schemas.labels import MASK_CLASSES

EPOCH_TIMELINE = "epoch"


def train_layout(indices: list[int]) -> Layout:
    curves = row(View("series", "loss", "curves/loss"),
                 View("series", "validation IoU per class", "curves/iou"),
                 View("series", "corner F1 (20 px)", "curves/corner_f1_20px"),
                 View("series", "learning rate", "curves/learning_rate"))
    pairs = [View("2d", f"validation {index}: {what}", f"validation/{index}",
                  (f"validation/{index}/input", f"validation/{index}/{what}"))
             for index in indices for what in ("predicted", "true")]
    if not pairs:
        return Layout(curves, EPOCH_TIMELINE)
    return Layout(column(curves, grid(*pairs), shares=(1.0, 2.0)), EPOCH_TIMELINE)


class TrainRerun:
    def __init__(self, path: Path, validation, captures: int, history: list[dict]):
        from paintlabel.rerun.log import RerunLog

        self.log = RerunLog(path, application_id="paintlabel-train", recording_id="train")
        self.log.annotation_context("/", annotation_classes())
        self.dataset = validation
        self.indices = list(np.linspace(0, len(validation) - 1, min(captures, len(validation)))
                            .round().astype(int)) if len(validation) else []
        self.log.layout(train_layout([int(i) for i in self.indices]))
        for cls in MASK_CLASSES:
            self.log.series_style(f"curves/iou/{cls}", cls, class_color(cls))
        self.log.series_style("curves/loss", "training loss", (230, 230, 230))
        self.log.series_style("curves/learning_rate", "learning rate", (160, 160, 160))
        self.log.series_style("curves/corner_f1_20px", "corner F1", class_color("corner"))
        for record in history:  # a resumed run shows the epochs before it too
            self._curves(record)

    def _curves(self, record: dict) -> None:
        self.log.set_step(EPOCH_TIMELINE, record["epoch"])
        values = {"curves/learning_rate": record["learning_rate"]}
        if record["loss"] is not None:
            values["curves/loss"] = record["loss"]
        for name in MASK_CLASSES:
            values[f"curves/iou/{name}"] = record["validation"][name]["iou@0.5"]
        values["curves/corner_f1_20px"] = record["validation"]["corner"]["f1@20px"]
        self.log.scalars(values)

    def epoch(self, epoch: int, record: dict, model, device) -> None:
        self._curves(record)
        for index in self.indices:
            x, y, _ = self.dataset[index]
            probabilities = batch_probabilities(model, x[0].numpy(), device)
            window = model.output_window(*x.shape[-2:])
            top, left, height, width = window
            true = y[:, top:top + height, left:left + width].numpy()
            # the input is not depth but what the network sees: height above the table (or
            # min-max depth) on [0, 1], so it is shown as such, 0 black
            gray = (np.clip(x[0].numpy(), 0.0, 1.0) * 255).astype(np.uint8)
            entity = f"validation/{index}"
            self.log.image(f"{entity}/input", np.repeat(gray[:, :, None], 3, axis=2))
            for what, maps in (("predicted", probabilities > 0.5), ("true", true > 0.5)):
                self.log.segmentation(f"{entity}/{what}",
                                      _in_input_frame(maps, window, gray.shape))

    def close(self) -> None:
        self.log.close()


def _in_input_frame(maps: np.ndarray, window: tuple[int, int, int, int],
                    shape: tuple[int, int]) -> np.ndarray:
    """Class ids of (3, h, w) maps of the network's output window, placed where that window
    lies in the input, so they sit on the input they were predicted from."""
    top, left, height, width = window
    ids = np.zeros(shape, np.uint8)
    ids[top:top + height, left:left + width] = class_ids(
        maps.transpose(1, 2, 0).astype(np.uint8) * 255)
    return ids
