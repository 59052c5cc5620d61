"""What training shows in Rerun: loss and metric curves per epoch, and a few validation
captures with predicted and true masks."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from paintlabel.overlay import annotation_classes, class_ids
from paintlabel.train.evaluate import batch_probabilities
from schemas.labels import MASK_CLASSES


class TrainRerun:
    def __init__(self, path: Path, validation, captures: int, history: list[dict]):
        from paintlabel.rerun_log import RerunLog

        self.log = RerunLog(path, application_id="paintlabel-train", recording_id="train")
        self.log.annotation_context("/", annotation_classes())
        self.dataset = validation
        self.indices = list(np.linspace(0, len(validation) - 1, min(captures, len(validation)))
                            .round().astype(int)) if len(validation) else []
        for record in history:  # a resumed run shows the epochs before it too
            self._curves(record)

    def _curves(self, record: dict) -> None:
        self.log.stream.set_time("epoch", sequence=record["epoch"])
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
            top, left, height, width = model.output_window(*x.shape[-2:])
            true = y[:, top:top + height, left:left + width].numpy()
            entity = f"validation/{index}"
            self.log.depth_image(f"{entity}/depth", (x[0].numpy() * 1000).astype(np.uint16))
            self.log.segmentation(f"{entity}/predicted", class_ids(
                (probabilities > 0.5).transpose(1, 2, 0).astype(np.uint8) * 255))
            self.log.segmentation(f"{entity}/true", class_ids(
                true.transpose(1, 2, 0).astype(np.uint8) * 255))

    def close(self) -> None:
        self.log.close()
