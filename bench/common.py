"""Shared by the benchmarks: a simulated painted-cloth recording, made once per work folder."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def cli(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "paintlabel", *args], check=True, cwd=REPO,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def simulate_into(workspace: Path, seed: int, seconds: float, keep: str = "all",
                  workers: int = 2, fps: int = 5, vertices: int | None = None) -> Path:
    """``<workspace>/recordings/sim<seed>.mkv``, a ``paintlabel simulate`` recording at
    ``fps`` (``vertices`` per cloth side: the simulate stage's default where None), simulated
    once: same seed and settings, same bytes."""
    mkv = workspace / "recordings" / f"sim{seed}.mkv"
    if not mkv.is_file():
        cloth = [] if vertices is None else ["--vertices", str(vertices)]
        print(f"simulating seed {seed} ({seconds:.0f} s at {fps} fps, --keep {keep}"
              f"{'' if vertices is None else f', {vertices} x {vertices} vertices'}) ...",
              flush=True)
        cli("simulate", "--seconds", str(seconds), "--fps", str(fps), "--seed", str(seed),
            "--keep", keep, "--workers", str(workers), *cloth, "--out", str(mkv), "--overwrite")
    return mkv


def extract_and_label(workspace: Path, recordings: list[Path], workers: int = 2,
                      relabel: bool = False, block_seconds: float | None = None) -> Path:
    """``<workspace>/labels``: each recording extracted once into ``<workspace>/frames``, then
    all labelled into one dataset (again only if ``relabel`` or it is not there yet), in
    ``block_seconds`` blocks where given (else the label stage's default)."""
    for mkv in recordings:
        frames = workspace / "frames" / mkv.stem
        if not frames.is_dir():
            cli("extract", str(mkv), "--out", str(frames), "--overwrite")
    labels = workspace / "labels"
    if relabel or _labelled_recordings(labels) != {mkv.stem for mkv in recordings}:
        blocks = [] if block_seconds is None else ["--block-seconds", f"{block_seconds:.8g}"]
        cli("label", str(workspace / "frames"), "--workers", str(workers), *blocks, "--out",
            str(labels), "--overwrite")
    return labels


def _labelled_recordings(labels: Path) -> set[str] | None:
    """The recordings a labels/1 dataset holds (None: no dataset there), so that one made
    before more recordings were simulated is labelled again with them."""
    info = labels / "meta" / "info.json"
    if not info.is_file():
        return None
    splits = json.loads(info.read_text()).get("splits", {})
    return {name for split in splits.values() for name in split.get("recordings", {})}


def simulated_recording(work: Path, seed: int, seconds: float) -> tuple[Path, Path]:
    """(frames folder, truth file) of a 5 fps ``paintlabel simulate`` recording."""
    mkv = simulate_into(work / f"seed{seed}", seed, seconds)
    frames = work / f"seed{seed}" / "frames" / mkv.stem
    if not frames.is_dir():
        cli("extract", str(mkv), "--out", str(frames), "--overwrite")
    return frames, mkv.with_suffix(".truth.parquet")


def every_split(dataset: Path, names=("train", "validation", "test")) -> list[Path]:
    """The shards of the ``names`` splits of a labels/1 dataset (default all: a held-out
    recording is all test)."""
    from schemas.labels import split_shards

    splits, _ = split_shards(dataset)
    return [shard for name in names for shard in splits[name]]


def heldout_scores(run: Path, dataset: Path, names=("train", "validation", "test")) -> dict:
    """A run on every capture of the ``names`` splits of ``dataset`` (default all), at
    0.5/0.6 and at the run's own thresholds (chosen on its validation split)."""
    from torch.utils.data import DataLoader

    from paintlabel.train.data import LabelsDataset
    from paintlabel.train.evaluate import accumulate
    from paintlabel.train.operating_point import load_thresholds
    from paintlabel.train.run_folder import load_run

    model, config = load_run(run)
    thresholds, _ = load_thresholds(run)
    loader = DataLoader(LabelsDataset(every_split(dataset, names), config.preprocess),
                        batch_size=8)
    metrics = accumulate(model, loader, "cpu", config.preprocess.stride,
                         corner_thresholds=(0.5, thresholds["corner"]))
    return metrics.result(thresholds)


def folder_predictions(folder: Path, dataset: Path, names=("train", "validation", "test")):
    """(segmenter, iterator of (probabilities (3, H', W'), target) per labelled capture of
    the ``names`` splits of ``dataset``): a model folder (``model.onnx`` + ``onnx.json``,
    e.g. an int8 one) run through predict's own ONNX Runtime path, at the network's
    resolution."""
    from paintlabel.io.png import decode_png
    from paintlabel.predict.segmenter import load_segmenter
    from paintlabel.train.preprocess import prepare_depth, prepare_mask
    from schemas.parquet import iter_rows

    segmenter = load_segmenter(folder, backend="onnxruntime")

    def predictions():
        for row in iter_rows(every_split(dataset, names), ["depth", "mask"]):
            if row["depth"] is None or row["mask"] is None:
                continue
            depth = prepare_depth(decode_png(row["depth"]["bytes"]), segmenter.preprocess)
            yield (segmenter.network(depth),
                   prepare_mask(decode_png(row["mask"]["bytes"]), segmenter.preprocess))

    return segmenter, predictions()


def folder_scores(folder: Path, dataset: Path, names=("train", "validation", "test")) -> dict:
    """A model folder on every capture of the ``names`` splits of ``dataset``
    (:func:`folder_predictions`), at 0.5/0.6 and at the folder's thresholds: the figures
    :func:`heldout_scores` gives for a run."""
    from paintlabel.train.metrics import SegmentationMetrics

    segmenter, predictions = folder_predictions(folder, dataset, names)
    thresholds = segmenter.thresholds
    metrics = SegmentationMetrics(segmenter.preprocess.stride, (0.5, thresholds["corner"]))
    for probabilities, target in predictions:
        metrics.add(probabilities[None], target[None])
    return metrics.result(thresholds)


def canny_precision(dataset: Path, splits=("test",), tolerance_px: int = 2
                    ) -> tuple[float, float]:
    """Canny-Depth's edge pixels on ``splits``: the share within ``tolerance_px`` of a true
    outer edge (the rest are folds, creases and noise), and of any true region."""
    import cv2
    import numpy as np

    from paintlabel.grasp.baselines import filled_depth
    from paintlabel.grasp.dataset import read_capture, split_size
    from paintlabel.grasp.inputs import Observation

    on_edge = on_any = total = 0
    kernel = np.ones((2 * tolerance_px + 1, 2 * tolerance_px + 1), np.uint8)
    for split in splits:
        for index in range(split_size(dataset, split)):
            observation = read_capture(dataset, split, index).observation
            depth = filled_depth(Observation(depth_mm=observation.depth_mm))
            if isinstance(depth, str):
                continue
            blurred = cv2.GaussianBlur(depth, (3, 3), 0)
            edges = cv2.Canny(np.clip(blurred * 255, 0, 255).astype(np.uint8), 0, 25) > 0
            outer = cv2.dilate(observation.outer.astype(np.uint8), kernel) > 0
            regions = cv2.dilate((observation.outer | observation.inner | observation.corner)
                                 .astype(np.uint8), kernel) > 0
            total += int(edges.sum())
            on_edge += int((edges & outer).sum())
            on_any += int((edges & regions).sum())
    return on_edge / max(total, 1), on_any / max(total, 1)


def onnx_session(path: Path, threads: int, spinning: bool = True, optimisation: str = "ALL"):
    """An ONNX Runtime CPU session of ``path`` as the latency benches time it: ``threads``
    intra-op threads, one inter-op, ``ORT_ENABLE_<optimisation>``, idle threads spinning
    (ONNX Runtime's default) or not."""
    import onnxruntime as ort

    options = ort.SessionOptions()
    options.intra_op_num_threads, options.inter_op_num_threads = threads, 1
    options.graph_optimization_level = getattr(ort.GraphOptimizationLevel,
                                               f"ORT_ENABLE_{optimisation}")
    options.log_severity_level = 3
    options.add_session_config_entry("session.intra_op.allow_spinning",
                                     "1" if spinning else "0")
    return ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])


def median_ms(call, runs: int = 50, warmup: int = 5) -> float:
    """The median wall time of ``runs`` calls after ``warmup`` untimed ones, in ms."""
    import statistics
    import time

    for _ in range(warmup):
        call()
    times = []
    for _ in range(runs):
        started = time.perf_counter()
        call()
        times.append(time.perf_counter() - started)
    return 1e3 * statistics.median(times)

