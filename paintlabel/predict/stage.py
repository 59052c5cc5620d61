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
backend and thresholds were used. Where the input carries the depth camera's pose in the
world (a simulated recording, its frames and labels: ``camera_pose``), each grasp has its
world ``poses`` too, as ``paintlabel grasp`` gives them (docs/contracts.md).
"""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
from tqdm import tqdm

from paintlabel.errors import PaintlabelError
from paintlabel.grasp.inputs import Camera
from paintlabel.io.atomic import atomic_output_dir
from paintlabel.io.png import decode_png, encode_png
from paintlabel.predict.config import PredictConfig
from paintlabel.predict.segmenter import load_segmenter, segment_with_probabilities
from paintlabel.text import count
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
        return (f"predicted {count(self.captures, 'capture')} ({self.grasps} with a grasp) to "
                f"{self.out} in {self.seconds:.1f} s with {self.model} ({self.backend}) at "
                f"thresholds {at} ({source})")


ACCEPTED = "give a frames folder, a labels dataset, a .mkv recording or a 16-bit depth PNG"
EBML_MAGIC = b"\x1a\x45\xdf\xa3"  # the first bytes of every Matroska file


def _kind(source: Path) -> str:
    """``png``, ``recording``, ``labels`` or ``frames``; anything else is one line saying
    what predict reads."""
    if source.is_file():
        if source.suffix.lower() == ".png":
            return "png"
        if source.suffix.lower() == ".mkv":
            return "recording"  # one that is not Matroska: the reader says what is wrong
        with source.open("rb") as file:
            if file.read(4) == EBML_MAGIC:
                return "recording"
        raise PaintlabelError(f"not an input predict reads: {ACCEPTED}", source)
    if not source.is_dir():
        raise PaintlabelError(f"no such file or folder: {ACCEPTED}", source)
    return "labels" if (source / "data").is_dir() else "frames"


def _shards(source: Path, kind: str) -> tuple[list[Path], dict]:
    """The Parquet shards of a frames folder or labels dataset, and its metadata."""
    from schemas.frames import frames_shards
    from schemas.labels import LABELS_V1
    from schemas.parquet import contract_shards

    if kind == "labels":
        return contract_shards(source / "data", LABELS_V1)
    try:
        return frames_shards(source)
    except PaintlabelError as exc:
        if exc.path != source:  # a shard of the folder is bad: that error names it
            raise
        reason = str(exc).removeprefix(f"{source}: ")
        raise PaintlabelError(f"{reason}: {ACCEPTED}", source) from None


class DepthInput:
    """The captures of one input: ``(name, uint16 depth, posed Camera or None)`` each, and
    how many there are as far as known before reading them (:attr:`total`: a frames or
    labels folder's Parquet row counts, less :attr:`skipped` rows without depth once read;
    1 for a PNG; None for a recording, whose captures are only known by reading it all).
    The camera is given where the input carries the depth camera's pose in the world (a
    simulated recording, its frames and labels): grasps then get world poses."""

    def __init__(self, source: Path):
        self.source = Path(source)
        self.kind = _kind(self.source)
        self.skipped = 0
        self._rows: int | None = None
        if self.kind in ("frames", "labels"):
            self.shards, self.metadata = _shards(self.source, self.kind)
            self._rows = sum(pq.ParquetFile(shard).metadata.num_rows for shard in self.shards)

    @property
    def total(self) -> int | None:
        if self.kind == "png":
            return 1
        return None if self._rows is None else self._rows - self.skipped

    def __iter__(self) -> Iterator[tuple[str, np.ndarray, Camera | None]]:
        if self.kind == "png":
            depth = decode_png(self.source.read_bytes())
            if depth is None or depth.dtype != np.uint16 or depth.ndim != 2:
                raise PaintlabelError("not a 16-bit single-channel depth PNG", self.source)
            yield self.source.stem, depth, None
        elif self.kind == "recording":
            yield from _recording_depth(self.source)
        else:
            yield from self._rows_depth()

    def _camera(self, recording: str) -> Camera | None:
        facts = (self.metadata.get("recordings", {}).get(recording) if self.kind == "labels"
                 else self.metadata)
        return _posed_camera(recording, facts)

    def _rows_depth(self) -> Iterator[tuple[str, np.ndarray, Camera | None]]:
        from schemas.parquet import iter_rows

        cameras: dict[str, Camera | None] = {}
        for row in iter_rows(self.shards, ["recording", "capture_index", "depth"],
                             batch_rows=16):
            depth = None if row["depth"] is None else decode_png(row["depth"]["bytes"])
            if depth is None:
                self.skipped += 1
                continue
            recording = row["recording"]
            if recording not in cameras:
                cameras[recording] = self._camera(recording)
            yield f"{recording}-{row['capture_index']:06d}", depth, cameras[recording]


def _posed_camera(recording: str, facts: dict | None) -> Camera | None:
    """The depth camera of a recording's facts (calibration, modes, ``camera_pose``), only
    where its pose in the world is known: without one a grasp has no world poses anyway."""
    from paintlabel.grasp.dataset import camera_of

    if not facts or facts.get("camera_pose") is None:
        return None
    return camera_of({"recordings": {recording: facts}}, recording)


def capture_count(source: Path) -> int | None:
    """The captures of an input as known without reading them (:attr:`DepthInput.total`)."""
    return DepthInput(source).total


def depth_images(source: Path) -> Iterator[tuple[str, np.ndarray]]:
    """(name, uint16 depth) of every capture in a frames/labels folder, recording or PNG."""
    for name, depth, _ in DepthInput(source):
        yield name, depth


def _recording_depth(path: Path) -> Iterator[tuple[str, np.ndarray, Camera | None]]:
    from paintlabel.k4a.color_formats import decode_depth
    from paintlabel.k4a.recording import open_recording
    from schemas.frames import CAMERA_POSE_TAG, parse_camera_pose

    with open_recording(path) as recording:
        info = recording.info
        track = info.tracks.get("depth")
        if track is None:
            raise PaintlabelError("recording has no depth track", path)
        try:
            pose = parse_camera_pose(info.file_tags.get(CAMERA_POSE_TAG))
        except ValueError:
            pose = None  # unusable: as extract, which leaves it out with a warning
        camera = _posed_camera(path.stem, {
            "calibration": info.calibration_raw, "depth_mode": info.depth_mode,
            "color_mode": info.color_mode, "camera_pose": pose})
        for capture in recording.captures():
            image = capture.images.get("depth")
            if image is not None:
                depth = decode_depth(recording.read(image), track.fourcc, track.width,
                                     track.height)
                yield f"{path.stem}-{capture.index:06d}", np.asarray(depth, np.uint16), camera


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
    source = DepthInput(config.source)
    images = iter(source)
    first_started = time.time()  # the clock of tqdm's rate
    first = next(images, None)
    if first is None:
        raise PaintlabelError("no depth image to predict on", config.source)
    # the first image is segmented before the output folder and the progress bar exist, so
    # a wrong input is one line and nothing written
    try:
        head = (*first, *segment_with_probabilities(segmenter, first[1], camera=first[2],
                                                    name=first[0]))
    except PaintlabelError as exc:
        raise PaintlabelError(str(exc), config.source) from None
    rerun = None
    if config.rrd is not None:
        from paintlabel.predict.rerun_predict import PredictRerun

        rerun = PredictRerun(config.rrd)

    def observed():
        yield head
        for name, depth, camera in images:
            try:
                yield name, depth, camera, *segment_with_probabilities(
                    segmenter, depth, camera=camera, name=name)
            except PaintlabelError as exc:
                raise PaintlabelError(str(exc), config.source) from None

    with atomic_output_dir(config.out, config.overwrite) as staging:
        lines = []
        bar = tqdm(observed(), total=source.total, unit=" captures", desc="predict",
                   disable=not config.progress, leave=False)
        if not bar.disable:  # the rate counts the first capture's time, segmented above
            bar.start_t = bar.last_print_t = first_started
        for number, (name, _depth, _camera, observation, probability) in enumerate(bar):
            if source.total is not None and bar.total != source.total:
                bar.total = source.total  # rows without depth, skipped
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
        bar.close()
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
