"""``paintlabel view`` of a predict folder: each input's regions, grasp and probability maps."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from paintlabel.rerun.viewer import Selection, Viewer, progress_bar


def is_predict(path: Path) -> bool:
    return path.is_dir() and (path / "predict.json").is_file()


def write_predict(path: Path, selection: Selection, out: Path, progress: bool) -> list[Path]:
    from paintlabel.grasp.rerun_grasp import GraspImages
    from paintlabel.io.png import decode_png
    from paintlabel.overlay import annotation_classes, class_ids
    from paintlabel.predict.rerun_predict import log_probabilities, predict_layout
    from paintlabel.rerun.log import RerunLog
    from schemas.labels import MASK_CLASSES

    facts = json.loads((path / "predict.json").read_text())
    thresholds = facts.get("thresholds") or {}
    lines = (path / "predictions.jsonl").read_text().splitlines() \
        if (path / "predictions.jsonl").is_file() else []
    log = RerunLog(out, application_id="paintlabel-predict", recording_id="predict")
    log.annotation_context("/", annotation_classes())
    images = GraspImages(log, "camera")
    try:
        with progress_bar(progress) as bar:
            for number, line in selection.pick(enumerate(lines)):
                record = json.loads(line)
                name = record["name"]
                maps = [decode_png((path / f"{name}.{cls}.png").read_bytes())
                        for cls in MASK_CLASSES]
                log.set_capture(number, None)
                overlay = decode_png((path / f"{name}.overlay.png").read_bytes())
                # the figure's left half is the depth with the regions: the base image here
                log.image("camera/overlay", overlay[:, :maps[0].shape[1]])
                on = np.stack([m > 255 * thresholds.get(cls, 0.5)
                               for m, cls in zip(maps, MASK_CLASSES, strict=True)], axis=2)
                images.regions(class_ids(on))
                if record.get("found"):
                    images.grasp(SimpleNamespace(**record))
                log_probabilities(log, maps)
                log.document("capture", f"## {name}\n\n```\n{json.dumps(record)}\n```")
                bar.update()
        log.layout(predict_layout(images.bounds, base="camera/overlay"))
    finally:
        log.close()
    return [out]



VIEWERS = (Viewer("predict", is_predict, write_predict),)
