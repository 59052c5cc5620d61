"""``paintlabel train``: a labels/1 dataset -> a run folder (docs/contracts.md).

Every epoch ends with a checkpoint (model, optimiser, schedule, epoch, best score, metric
history), written to a temporary name and renamed, so an interrupted run resumes with
``--resume`` exactly where the last finished epoch left it — no epoch lost or repeated.
The weights with the best validation mean IoU@0.5 are kept as ``model.pt``; at the end
a probability threshold per class is chosen on validation with them (``thresholds.json``:
IoU, F1@20px for corners), the run is scored on validation and test at 0.5, 0.6 and those
thresholds, and exported to ONNX.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq
import torch
from torch.utils.data import DataLoader
from tqdm import tqdm

from paintlabel import __version__, workspace
from paintlabel.errors import PaintlabelError
from paintlabel.io.atomic import atomic_path, atomic_write_bytes
from paintlabel.train import distributed, recipe
from paintlabel.train.config import TrainConfig, from_dict
from paintlabel.train.data import Augment, GroupShuffle, LabelsDataset
from paintlabel.train.evaluate import evaluate, score_best, target_window
from paintlabel.train.export import export_onnx
from paintlabel.train.metrics import CRITERION
from paintlabel.train.operating_point import THRESHOLDS_FILE, thresholds_document
from paintlabel.train.run_folder import RUN_FORMAT
from paintlabel.train.unet import build_model
from schemas.labels import split_shards


@dataclass
class TrainSummary:
    out: Path
    epochs_run: int = 0
    best_epoch: int = -1
    best_score: float = float("nan")
    metrics: dict = field(default_factory=dict)
    thresholds: dict = field(default_factory=dict)  # the operating point, from validation
    seconds: float = 0.0
    captures_per_second: float = 0.0
    loader_share: float = 0.0

    def line(self) -> str:
        test = self.metrics.get("test", {})
        names = [name for name in ("corner", "outer_edge", "inner_edge") if name in test]
        scores = ", ".join(f"{name} {test[name]['iou@0.5']:.3f}" for name in names)
        operating = ", ".join(f"{name} {test[name]['iou@val']:.3f} (p > "
                              f"{self.thresholds[name]:.3f})" for name in names
                              if name in self.thresholds and "iou@val" in test[name])
        return (f"trained {self.epochs_run} epochs to {self.out} (best epoch {self.best_epoch}, "
                f"validation mean IoU {self.best_score:.3f}; test IoU@0.5 {scores}; at the "
                f"thresholds chosen on validation {operating}) in {self.seconds:.0f} s "
                f"({self.captures_per_second:.1f} captures/s)")


def _atomic_save(obj, path: Path) -> None:
    with atomic_path(path) as temporary:
        torch.save(obj, temporary)


def _atomic_text(path: Path, text: str) -> None:
    atomic_write_bytes(path, text.encode())


def _loaders(config: TrainConfig, splits, state):
    pre = config.preprocess
    augment = Augment(config.flip_probability, config.rotate_probability,
                      config.rotate_degrees) if config.augment else None
    generator = torch.Generator().manual_seed(config.seed)

    def loader(dataset, sampler):
        return DataLoader(dataset, batch_size=config.batch_size, sampler=sampler,
                          num_workers=config.loader_workers, generator=generator,
                          persistent_workers=False, drop_last=False)

    train_set = LabelsDataset(splits["train"], pre, augment, config.seed)
    sampler = GroupShuffle(train_set, config.seed, True, rank=state.rank, world=state.world)
    evaluation = {}
    for name in ("validation", "test"):
        dataset = LabelsDataset(splits[name], pre)
        evaluation[name] = loader(dataset, GroupShuffle(dataset, shuffle=False, rank=state.rank,
                                                        world=state.world))
    return train_set, sampler, loader(train_set, sampler), evaluation


def _check_dataset(config: TrainConfig):
    splits, metadata = split_shards(config.dataset)
    for name in ("train", "validation"):
        rows = sum(pq.ParquetFile(shard).metadata.num_rows for shard in splits[name])
        if rows == 0:
            raise PaintlabelError(f"the {name} split is empty", config.dataset)
    _check_crop(config, metadata)
    return splits, metadata


def _check_crop(config: TrainConfig, metadata: dict) -> None:
    """A crop that does not fit the dataset's depth images, refused before the run folder
    exists: found later, it is a DataLoader worker's traceback and a half-made run."""
    from paintlabel.k4a.modes import DEPTH_MODES

    crop = config.preprocess.crop
    if crop is None:
        return
    top, left, height, width = crop
    for recording, facts in (metadata.get("recordings") or {}).items():
        mode = DEPTH_MODES.get(facts.get("depth_mode"))
        if mode is None:
            continue  # no known size: the preprocessing's own check stays
        image_width, image_height = mode.output_size
        if top + height > image_height or left + width > image_width:
            raise PaintlabelError(
                f"--crop {top},{left},{height},{width} (top, left, height, width) does not fit "
                f"recording {recording}'s {facts['depth_mode']} depth ({image_width}x"
                f"{image_height}): the image is smaller than the network's crop",
                config.dataset)


@dataclass
class _Session:
    """What one training run holds from set-up to the end: the model (``net`` bare, ``model``
    as trained: under DDP and/or compiled), its optimiser and schedule, the loaders, and the
    history so far (restored from the checkpoint on ``--resume``)."""

    config: TrainConfig
    out: Path
    state: distributed.Distributed
    device: torch.device
    net: torch.nn.Module
    model: torch.nn.Module
    optimizer: torch.optim.Optimizer
    schedule: Any
    train_set: LabelsDataset
    sampler: GroupShuffle
    train_loader: DataLoader
    evaluation: dict
    scaler: torch.amp.GradScaler | None = None
    history: list = field(default_factory=list)
    best_score: float = -1.0
    best_epoch: int = -1
    start_epoch: int = 0
    seen: int = 0  # training captures seen, all processes
    loader_seconds: float = 0.0
    compute_seconds: float = 0.0

    @property
    def checkpoint_path(self) -> Path:
        return self.out / "checkpoint.pt"


def train(config: TrainConfig) -> TrainSummary:
    """Train, keep the best weights, choose the operating point, score and export (the run
    folder of docs/contracts.md). Its parts: :func:`_start` (set-up, resume), :func:`_epoch`
    (one pass and its validation), :func:`_save_epoch` (weights and checkpoint),
    :func:`_finish` (the best weights scored, thresholds, metrics, ONNX)."""
    config.validate()
    if config.out is None:  # the workspace's runs/<preset>; config.json records where
        config = replace(config, out=workspace.run_dir(config.dataset, config.preset))
    state = distributed.start(config.device)
    started = time.perf_counter()
    try:
        session = _start(config, Path(config.out), state)
        rerun = None
        if state.main:
            from paintlabel.train.rerun_train import TrainRerun

            rerun = TrainRerun(session.out / "train.rrd", session.evaluation["validation"].dataset,
                               config.rrd_captures, session.history)
        for epoch in range(session.start_epoch, config.epochs):
            record = _epoch(session, epoch)
            if state.main:
                _save_epoch(session, epoch, record)
                rerun.epoch(epoch + 1, record, session.net, session.device)
        summary = _finish(session, started)
        if state.main:
            rerun.close()
        summary.seconds = time.perf_counter() - started
        return summary
    finally:
        distributed.stop(state)


def _start(config: TrainConfig, out: Path, state) -> _Session:
    """Check the dataset, make (or take up) the run folder, build the model, optimiser,
    loaders and schedule, and restore them from the checkpoint on ``--resume``."""
    splits, _ = _check_dataset(config)
    if state.main:
        _prepare_run_folder(out, config)
    device = torch.device(config.device if config.device == "cpu" else
                          f"cuda:{state.local_rank}")
    if config.device == "cuda" and not torch.cuda.is_available():
        raise PaintlabelError("--device cuda: no CUDA device is available")
    # the seeds, then the model, optimiser, loaders and schedule: in this order, so that a
    # seed gives the same initial weights and the same shuffles on every run
    torch.manual_seed(config.seed)
    np.random.seed(config.seed)
    net = build_model(config.network).to(device)
    optimizer = recipe.build_optimizer(config, net.parameters())
    train_set, sampler, train_loader, evaluation = _loaders(config, splits, state)
    schedule = recipe.build_schedule(config, optimizer, len(train_loader))
    session = _Session(config, out, state, device, net, net, optimizer, schedule, train_set,
                       sampler, train_loader, evaluation)
    if config.resume and session.checkpoint_path.exists():
        _resume(session)
    if state.enabled:
        session.model = torch.nn.parallel.DistributedDataParallel(
            net, device_ids=None if config.device == "cpu" else [state.local_rank])
    if config.compile:
        session.model = torch.compile(session.model)
    session.scaler = torch.amp.GradScaler("cuda", enabled=recipe.uses_grad_scaler(config))
    return session


def _resume(session: _Session) -> None:
    """Everything the last finished epoch left: weights, optimiser, schedule, the RNG, the
    history (exact resume: no epoch lost or repeated)."""
    saved = torch.load(session.checkpoint_path, map_location=session.device, weights_only=False)
    if saved.get("format") != RUN_FORMAT:
        raise PaintlabelError("checkpoint from another paintlabel version",
                              session.checkpoint_path)
    recipe.check_resumable(session.config, saved, len(session.train_loader))
    session.net.load_state_dict(saved["model"])
    session.optimizer.load_state_dict(saved["optimizer"])
    session.schedule.load_state_dict(saved["schedule"])
    torch.set_rng_state(saved["torch_rng"])
    session.history = saved["history"]
    session.best_score, session.best_epoch = saved["best_score"], saved["best_epoch"]
    session.start_epoch = saved["epoch"]


def _epoch(session: _Session, epoch: int) -> dict:
    """One pass over the training split, then the validation scores: the epoch's record."""
    config, state, model = session.config, session.state, session.model
    session.sampler.set_epoch(epoch)
    session.train_set.set_epoch(epoch)
    model.train()
    losses = []
    bar = tqdm(session.train_loader, desc=f"epoch {epoch + 1}/{config.epochs}", unit="batch",
               disable=not (config.progress and state.main), leave=False)
    waited = time.perf_counter()
    for step, (x, y, _) in enumerate(bar):
        if config.max_batches is not None and step >= config.max_batches:
            break
        session.loader_seconds += time.perf_counter() - waited
        computed = time.perf_counter()
        x, y = x.to(session.device), y.to(session.device)
        with recipe.autocast(config):
            logits = model(x)
        loss = recipe.segmentation_loss(logits, target_window(session.net, y), config)
        session.optimizer.zero_grad(set_to_none=True)
        session.scaler.scale(loss).backward()
        session.scaler.step(session.optimizer)
        session.scaler.update()
        if recipe.per_batch(config):
            session.schedule.step()
        losses.append(loss.item())
        session.seen += x.shape[0] * state.world
        session.compute_seconds += time.perf_counter() - computed
        bar.set_postfix(loss=f"{losses[-1]:.4f}")
        waited = time.perf_counter()
    bar.close()
    if not recipe.per_batch(config):
        session.schedule.step()
    # the bare network: DDP's forward would sync buffers, and the processes' shares of a
    # split differ by one capture
    scores = evaluate(session.net, session.evaluation["validation"], session.device,
                      config.preprocess.stride, state)
    record = {"epoch": epoch + 1, "loss": float(np.mean(losses)) if losses else None,
              "learning_rate": session.optimizer.param_groups[0]["lr"], "validation": scores}
    session.history.append(record)
    if scores["mean_iou@0.5"] > session.best_score:
        session.best_score, session.best_epoch = scores["mean_iou@0.5"], epoch + 1
    return record


def _save_epoch(session: _Session, epoch: int, record: dict) -> None:
    """The best weights so far as ``model.pt`` (when this epoch is the best), and the
    checkpoint every epoch (rank 0 only)."""
    config, net = session.config, session.net
    if session.best_epoch == epoch + 1:
        _atomic_save({"format": RUN_FORMAT, "config": config.to_dict(),
                      "state_dict": net.state_dict(), "epoch": epoch + 1,
                      "input_shape": list(session.train_set[0][0].shape[-2:])},
                     session.out / "model.pt")
    _atomic_save({"format": RUN_FORMAT, "model": net.state_dict(),
                  "optimizer": session.optimizer.state_dict(),
                  "schedule": session.schedule.state_dict(),
                  "total_steps": recipe.total_steps(config, len(session.train_loader)),
                  "torch_rng": torch.get_rng_state(), "epoch": epoch + 1,
                  "history": session.history, "best_score": session.best_score,
                  "best_epoch": session.best_epoch}, session.checkpoint_path)


def _finish(session: _Session, started: float) -> TrainSummary:
    """The best weights scored on validation and test, the operating point chosen on
    validation (test scored at it, held out), metrics.json, and the ONNX export."""
    out, state = session.out, session.state
    summary = TrainSummary(out=out, epochs_run=len(session.history),
                           best_epoch=session.best_epoch, best_score=session.best_score)
    elapsed = time.perf_counter() - started
    busy = max(session.loader_seconds + session.compute_seconds, 1e-9)
    summary.captures_per_second = session.seen / busy
    summary.loader_share = session.loader_seconds / busy
    distributed.barrier(state)  # rank 0 has written the best weights
    best = torch.load(out / "model.pt", map_location=session.device, weights_only=False)
    session.net.load_state_dict(best["state_dict"])
    summary.metrics, summary.thresholds = score_best(
        session.net, session.evaluation, session.device, session.config.preprocess.stride,
        state)
    if state.main:
        _atomic_text(out / THRESHOLDS_FILE, json.dumps(
            thresholds_document(summary.thresholds, CRITERION), indent=2) + "\n")
        document = {"format": RUN_FORMAT, "paintlabel_version": __version__,
                    "best_epoch": session.best_epoch, "history": session.history,
                    "thresholds": summary.thresholds, **summary.metrics,
                    "training": {"captures_per_second": summary.captures_per_second,
                                 "loader_share": summary.loader_share,
                                 "seconds": elapsed}}
        _atomic_text(out / "metrics.json", json.dumps(document, indent=2) + "\n")
        export_onnx(out)
    return summary


def _changed_settings(previous: TrainConfig, config: TrainConfig) -> str:
    """``"network.width 4 -> 8, ..."``: the network and preprocessing settings that differ."""
    from dataclasses import asdict

    changes = []
    for part in ("network", "preprocess"):
        before, after = asdict(getattr(previous, part)), asdict(getattr(config, part))
        changes += [f"{part}.{key} {before[key]} -> {after[key]}" for key in before
                    if before[key] != after[key]]
    return ", ".join(changes)


def _prepare_run_folder(out: Path, config: TrainConfig) -> None:
    if out.exists() and not out.is_dir():
        raise PaintlabelError("output path exists and is not a folder", out)
    config_path = out / "config.json"
    if out.exists() and any(out.iterdir()):
        if config.resume and config_path.exists():
            saved = json.loads(config_path.read_text())
            if saved.get("format") != RUN_FORMAT:
                raise PaintlabelError("run folder from another paintlabel version", out)
            previous = from_dict(saved["config"])
            changed = _changed_settings(previous, config)
            if changed:
                raise PaintlabelError("--resume with another network or preprocessing than "
                                      f"the run was started with ({changed})", out)
            return
        if not config.overwrite:
            raise PaintlabelError("run folder exists and is not empty (use --resume or "
                                  "--overwrite)", out)
        for child in out.iterdir():
            if child.is_file():
                child.unlink()
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PaintlabelError(f"cannot write the run folder ({exc.strerror})", out) from None
    _atomic_text(config_path, json.dumps({"format": RUN_FORMAT, "paintlabel_version":
                                          __version__, "config": config.to_dict()},
                                         indent=2) + "\n")


# the stage protocol (paintlabel/stages.py): every stage is run(config) -> summary
run = train
