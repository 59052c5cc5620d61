"""``paintlabel predict INPUT [--model MODEL] --out DIR``: the segmenter on new depth, and its
grasps.

MODEL is a run folder or a model folder (``model.onnx`` + ``onnx.json``: ONNX Runtime, no
PyTorch needed), by default the model shipped in :mod:`paintlabel.models`. INPUT is a
``frames/2`` folder, a ``labels/1`` dataset, an Azure Kinect recording (.mkv) or one 16-bit
depth PNG. Per capture DIR gets ``NAME.corner.png``, ``NAME.outer_edge.png``,
``NAME.inner_edge.png`` (8-bit probabilities in the full depth frame, 0 outside the
network's crop), ``NAME.grasp.json`` (``paintlabel.grasp``'s choice at the model's
operating point: the thresholds of ``thresholds.json`` or ``onnx.json``, 0.5 for a model
without them) and ``NAME.overlay.png`` (the Fig. 1-style figure, regions at the same
thresholds); ``predictions.jsonl`` lists them all and ``predict.json`` says which model,
backend and thresholds were used.
"""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

from paintlabel.errors import PaintlabelError
from paintlabel.io.atomic import atomic_output_dir
from paintlabel.io.png import decode_png, encode_png
from paintlabel.predict.config import PredictConfig
from paintlabel.predict.segmenter import load_segmenter, segment_with_probabilities
from schemas.labels import MASK_CLASSES


@dataclass
class PredictSummary:
    out: Path
    captures: int = 0
    grasps: int = 0
    seconds: float = 0.0
    thresholds: dict = field(default_factory=dict)
    thresholds_chosen: bool = False
    model: Path | None = None
    backend: str = ""

    def line(self) -> str:
        at = ", ".join(f"{name} {value:.3f}" for name, value in self.thresholds.items())
        source = ("chosen on validation" if self.thresholds_chosen else
                  "the default: the model has no chosen thresholds")
        return (f"predicted {self.captures} captures ({self.grasps} with a grasp) to "
                f"{self.out} in {self.seconds:.1f} s with {self.model} ({self.backend}) at "
                f"thresholds {at} ({source})")


def depth_images(source: Path) -> Iterator[tuple[str, np.ndarray]]:
    """(name, uint16 depth) of every capture in a frames/labels folder, recording or PNG."""
    source = Path(source)
    if source.is_file() and source.suffix.lower() == ".png":
        depth = decode_png(source.read_bytes())
        if depth is None or depth.dtype != np.uint16 or depth.ndim != 2:
            raise PaintlabelError("not a 16-bit single-channel depth PNG", source)
        yield source.stem, depth
        return
    if source.is_file():
        yield from _recording_depth(source)
        return
    from schemas.frames import frames_shards
    from schemas.labels import LABELS_V1
    from schemas.parquet import contract_shards, iter_rows

    if (source / "data").is_dir():
        shards, _ = contract_shards(source / "data", LABELS_V1)
    else:
        shards, _ = frames_shards(source)
    for row in iter_rows(shards, ["recording", "capture_index", "depth"], batch_rows=16):
        if row["depth"] is None:
            continue
        depth = decode_png(row["depth"]["bytes"])
        if depth is not None:
            yield f"{row['recording']}-{row['capture_index']:06d}", depth


def _recording_depth(path: Path) -> Iterator[tuple[str, np.ndarray]]:
    from paintlabel.k4a.color_formats import decode_depth
    from paintlabel.k4a.recording import open_recording

    with open_recording(path) as recording:
        track = recording.info.tracks.get("depth")
        if track is None:
            raise PaintlabelError("recording has no depth track", path)
        for capture in recording.captures():
            image = capture.images.get("depth")
            if image is not None:
                depth = decode_depth(recording.read(image), track.fourcc, track.width,
                                     track.height)
                yield f"{path.stem}-{capture.index:06d}", np.asarray(depth, np.uint16)


def _thresholds_from(model: Path, chosen: bool) -> str:
    """predict.json's ``thresholds_from``: the run's thresholds.json, the model folder's
    onnx.json, or ``default`` (0.5 each)."""
    if not chosen:
        return "default"
    return "thresholds.json" if (model / "thresholds.json").is_file() else "onnx.json"


def predict(config: PredictConfig) -> PredictSummary:
    from paintlabel.grasp import run_method
    from paintlabel.grasp.figure import grasp_figure

    config.validate()
    if config.model is None:
        from paintlabel.models import default_model

        model = default_model()
    else:
        model = Path(config.model)
    segmenter = load_segmenter(model, config.device)
    started = time.perf_counter()
    summary = PredictSummary(out=Path(config.out), thresholds=dict(segmenter.thresholds),
                             thresholds_chosen=segmenter.thresholds_chosen, model=model,
                             backend=segmenter.backend)
    images = depth_images(config.source)
    first = next(images, None)
    if first is None:
        raise PaintlabelError("no depth image to predict on", config.source)
    # the first image is segmented before the output folder and the progress bar exist, so
    # a wrong input is one line and nothing written
    try:
        head = (*first, *segment_with_probabilities(segmenter, first[1], name=first[0]))
    except PaintlabelError as exc:
        raise PaintlabelError(str(exc), config.source) from None
    rerun = None
    if config.rrd is not None:
        from paintlabel.predict.rerun_predict import PredictRerun

        rerun = PredictRerun(config.rrd)

    def observed():
        yield head
        for name, depth in images:
            try:
                yield name, depth, *segment_with_probabilities(segmenter, depth, name=name)
            except PaintlabelError as exc:
                raise PaintlabelError(str(exc), config.source) from None

    with atomic_output_dir(config.out, config.overwrite) as staging:
        lines = []
        for number, (name, _depth, observation, probability) in enumerate(tqdm(
                observed(), unit="capture", desc="predict", disable=not config.progress,
                leave=False)):
            for cls, image in zip(MASK_CLASSES, probability, strict=True):  # true p * 255
                (staging / f"{name}.{cls}.png").write_bytes(encode_png(image))
            # the observation's maps put each class's threshold at 0.5: the default
            # threshold of grasp selection is the run's operating point
            grasp = run_method("ours", observation)
            record = {"name": name, **grasp.to_dict()}
            (staging / f"{name}.grasp.json").write_text(json.dumps(record) + "\n")
            figure = grasp_figure(observation, grasp)
            (staging / f"{name}.overlay.png").write_bytes(encode_png(figure))
            lines.append(json.dumps(record))
            summary.captures += 1
            summary.grasps += grasp.found
            if rerun is not None:
                rerun.capture(number, name, observation, probability, grasp)
        (staging / "predictions.jsonl").write_text("\n".join(lines) + "\n")
        (staging / "predict.json").write_text(json.dumps({
            "model": str(model), "backend": segmenter.backend,
            "thresholds": summary.thresholds,
            "thresholds_from": _thresholds_from(model, summary.thresholds_chosen),
            "captures": summary.captures, "grasps": summary.grasps}, indent=2) + "\n")
    if rerun is not None:
        rerun.close()
    summary.seconds = time.perf_counter() - started
    return summary


# the stage protocol (paintlabel/stages.py): every stage is run(config) -> summary
run = predict
