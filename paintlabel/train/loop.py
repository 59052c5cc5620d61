"""``paintlabel train``: a labels/1 dataset -> a run folder (docs/contracts.md).

Every epoch ends with a checkpoint (model, optimiser, schedule, epoch, best score, metric
history), written to a temporary name and renamed, so an interrupted run resumes with
``--resume`` exactly where the last finished epoch left it — no epoch lost or repeated.
A fresh run that fails (an error, Ctrl-C) before its first checkpoint removes what it wrote
(the run folder, if it made it): there is nothing to resume, and nothing left that would make
the next run refuse its folder. ``--resume`` of a folder without a checkpoint is refused.
The weights with the best validation mean IoU@0.5 are kept as ``model.pt``; at the end
a probability threshold per class is chosen on validation with them (``thresholds.json``:
IoU, F1@20px for corners), the run is scored on validation and test at 0.5, 0.6 and those
thresholds, and exported to ONNX.
"""

from __future__ import annotations

import itertools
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
from paintlabel.text import count
from paintlabel.train import distributed, recipe
from paintlabel.train.config import TrainConfig, from_dict
from paintlabel.train.data import Augment, GroupShuffle, LabelsDataset
from paintlabel.train.evaluate import evaluate, score_best, target_window
from paintlabel.train.export import export_onnx
from paintlabel.train.metrics import CRITERION
from paintlabel.train.operating_point import THRESHOLDS_FILE, thresholds_document
from paintlabel.train.run_folder import RUN_FORMAT, read_model_pt
from paintlabel.train.unet import build_model
from schemas.labels import split_shards


@dataclass
class TrainSummary:
    out: Path
    epochs_run: int = 0  # the run's epochs in all (a resumed run's earlier ones too)
    best_epoch: int = -1
    best_score: float = float("nan")
    metrics: dict = field(default_factory=dict)
    thresholds: dict = field(default_factory=dict)  # the operating point, from validation
    seconds: float = 0.0
    captures_per_second: float = 0.0
    loader_share: float = 0.0
    epochs_trained: int | None = None  # by this call (--resume: after the checkpoint's); None: all
    finished_early: bool = False  # --finish ended it before the epochs it had planned

    def line(self) -> str:
        test = self.metrics.get("test", {})
        names = [name for name in ("corner", "outer_edge", "inner_edge") if name in test]
        scores = ", ".join(f"{name} {test[name]['iou@0.5']:.3f}" for name in names)
        operating = ", ".join(f"{name} {test[name]['iou@val']:.3f} (p > "
                              f"{self.thresholds[name]:.3f})" for name in names
                              if name in self.thresholds and "iou@val" in test[name])
        result = (f"best epoch {self.best_epoch}, validation mean IoU {self.best_score:.3f}; "
                  f"test IoU@0.5 {scores}; at the thresholds chosen on validation "
                  f"{operating}")
        trained = self.epochs_run if self.epochs_trained is None else self.epochs_trained
        if trained == 0 and self.finished_early:  # --finish before the planned last epoch
            return (f"{self.out} ended after {count(self.epochs_run, 'epoch')} (--finish): "
                    f"{result}; scored and exported in {self.seconds:.0f} s")
        if trained == 0:  # --resume of a run whose last epoch was done: scored again only
            return (f"{self.out} was already complete ({count(self.epochs_run, 'epoch')}): "
                    f"nothing left to train; {result}; scored and exported again in "
                    f"{self.seconds:.0f} s")
        if trained < self.epochs_run:
            head = (f"trained {count(trained, 'more epoch')} to {self.out} "
                    f"({self.epochs_run} in all; ")
        else:
            head = f"trained {count(trained, 'epoch')} to {self.out} ("
        return (f"{head}{result}) in {self.seconds:.0f} s ({self.captures_per_second:.1f} "
                "captures/s)")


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


def _is_frames_folder(folder: Path) -> bool:
    from schemas.frames import frames_shards

    try:
        frames_shards(folder)
    except PaintlabelError:
        return False
    return True


def _dataset_shards(dataset: Path):
    """The labels/1 splits; a folder that is not one is named as typed (not its ``data/``),
    saying what is accepted, and for frames the command that makes a dataset of them."""
    dataset = Path(dataset)
    if not (dataset / "data").is_dir():
        if not dataset.is_dir():
            what = "no such folder: give a labels/1 dataset, which paintlabel label writes"
        elif _is_frames_folder(dataset):
            what = f"a frames folder: run paintlabel label {dataset} first"
        elif any(_is_frames_folder(child) for child in sorted(dataset.iterdir())
                 if child.is_dir()):
            what = f"a folder of frames folders: run paintlabel label {dataset} first"
        else:
            what = ("a labels/1 dataset has data/*.parquet: paintlabel label FRAMES_DIR "
                    "writes one")
        raise PaintlabelError(f"not a labels dataset ({what})", dataset)
    return split_shards(dataset)


def _check_dataset(config: TrainConfig):
    splits, metadata = _dataset_shards(config.dataset)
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
    if config.device == "cuda" and not torch.cuda.is_available():  # before the run folder
        raise PaintlabelError("--device cuda: no CUDA device is available")
    state = distributed.start(config.device)
    started = time.perf_counter()
    out, fresh = Path(config.out), None
    try:
        splits, _ = _check_dataset(config)
        if state.main:
            fresh = _prepare_run_folder(out, config)
        session = _start(config, out, state, splits)
        rerun = None
        if state.main:
            from paintlabel.train.rerun_train import TrainRerun

            rerun = TrainRerun(session.out / "train.rrd", session.evaluation["validation"].dataset,
                               config.rrd_captures, session.history)
        # --finish: end the run where its checkpoint stands (no more epochs)
        last_epoch = session.start_epoch if config.finish else config.epochs
        for epoch in range(session.start_epoch, last_epoch):
            record = _epoch(session, epoch)
            if state.main:
                _save_epoch(session, epoch, record)
                rerun.epoch(epoch + 1, record, session.net, session.device)
        summary = _finish(session, started)
        summary.epochs_trained = max(0, last_epoch - session.start_epoch)
        summary.finished_early = last_epoch < config.epochs
        if state.main:
            rerun.close()
        summary.seconds = time.perf_counter() - started
        return summary
    except BaseException:
        if fresh is not None:
            _discard_unstarted(out, fresh)
        raise
    finally:
        distributed.stop(state)


def _start(config: TrainConfig, out: Path, state, splits) -> _Session:
    """Build the model, optimiser, loaders and schedule, and restore them from the
    checkpoint on ``--resume``."""
    device = torch.device(config.device if config.device == "cpu" else
                          f"cuda:{state.local_rank}")
    # the seeds, then the model, optimiser, loaders and schedule: in this order, so that a
    # seed gives the same initial weights and the same shuffles on every run
    torch.manual_seed(config.seed)
    np.random.seed(config.seed)
    net = build_model(config.network).to(device)
    if config.init_from is not None and not config.resume:
        net.load_state_dict(_initial_weights(config))
    optimizer = recipe.build_optimizer(config, net.parameters())
    train_set, sampler, train_loader, evaluation = _loaders(config, splits, state)
    schedule = recipe.build_schedule(config, optimizer, len(train_loader))
    session = _Session(config, out, state, device, net, net, optimizer, schedule, train_set,
                       sampler, train_loader, evaluation)
    if config.resume and session.checkpoint_path.exists():  # checked by _prepare_run_folder
        _resume(session)
    if state.enabled:
        session.model = torch.nn.parallel.DistributedDataParallel(
            net, device_ids=None if config.device == "cpu" else [state.local_rank])
    if config.compile:
        session.model = torch.compile(session.model)
    session.scaler = torch.amp.GradScaler("cuda", enabled=recipe.uses_grad_scaler(config))
    return session


def _initial_weights(config: TrainConfig) -> dict:
    """The state dict of ``--init-from``'s run folder (its best weights, model.pt); one
    line if it is not a run folder of the same network."""
    source = Path(config.init_from)
    path = source / "model.pt" if source.is_dir() else source
    try:
        saved, previous = read_model_pt(path, source)
    except PaintlabelError as error:  # the run folder's own reasons, said as --init-from's
        raise PaintlabelError(f"--init-from: {error.message}", error.path) from None
    changed = _changed_settings(previous, config, parts=("network",))
    if changed:
        raise PaintlabelError(f"--init-from: its network differs from this run's ({changed})",
                              path)
    return saved["state_dict"]


def _resume(session: _Session) -> None:
    """Everything the last finished epoch left: weights, optimiser, schedule, the RNG, the
    history (exact resume: no epoch lost or repeated)."""
    saved = torch.load(session.checkpoint_path, map_location=session.device, weights_only=False)
    if saved.get("format") != RUN_FORMAT:
        raise PaintlabelError("checkpoint from another paintlabel version",
                              session.checkpoint_path)
    if not session.config.finish:  # --finish runs no step of the schedule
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
    # the batches this epoch runs (--max-batches): the bar's total, and no batch loaded past it
    batches = recipe.epoch_batches(config, len(session.train_loader))
    bar = tqdm(itertools.islice(session.train_loader, batches), total=batches,
               desc=f"epoch {epoch + 1}/{config.epochs}", unit="batch",
               disable=not (config.progress and state.main), leave=False)
    waited = time.perf_counter()
    for x, y, _ in bar:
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
        if session.config.finish:  # the figures above are this call's, which ran no epoch
            document["training"]["ended_by"] = "--resume --finish"
        _atomic_text(out / "metrics.json", json.dumps(document, indent=2) + "\n")
        export_onnx(out)
    return summary


def _changed_settings(previous: TrainConfig, config: TrainConfig,
                      parts: tuple[str, ...] = ("network", "preprocess")) -> str:
    """``"network.width 4 -> 8, ..."``: the settings of ``parts`` that differ."""
    from dataclasses import asdict

    changes = []
    for part in parts:
        before, after = asdict(getattr(previous, part)), asdict(getattr(config, part))
        changes += [f"{part}.{key} {before[key]} -> {after[key]}" for key in before
                    if before[key] != after[key]]
    return ", ".join(changes)


@dataclass(frozen=True)
class _Fresh:
    """A run started anew in its folder: whether this run made the folder, and what was in it
    already (subfolders ``--overwrite`` leaves); what else is there when it fails before its
    first checkpoint is this run's, and is removed (:func:`_discard_unstarted`)."""

    made: bool
    kept: frozenset[str]


def _prepare_run_folder(out: Path, config: TrainConfig) -> _Fresh | None:
    """Check the run folder and start it (its config.json); None on ``--resume`` (the folder
    has a checkpoint to continue), else what :func:`_discard_unstarted` needs."""
    if out.exists() and not out.is_dir():
        raise PaintlabelError("output path exists and is not a folder", out)
    config_path = out / "config.json"
    if config.resume:
        if not (out / "checkpoint.pt").is_file():
            started = out.is_dir() and any(out.iterdir())
            raise PaintlabelError(
                f"nothing to resume in {out}" + (
                    " (no checkpoint.pt): "
                    "--overwrite instead of --resume starts the run anew" if started else
                    ": run without --resume to start"))
        if not config_path.is_file():
            raise PaintlabelError("checkpoint.pt without config.json: not a run folder of "
                                  "paintlabel train", out)
        saved = json.loads(config_path.read_text())
        if saved.get("format") != RUN_FORMAT:
            raise PaintlabelError("run folder from another paintlabel version", out)
        previous = from_dict(saved["config"])
        changed = _changed_settings(previous, config)
        if changed:
            raise PaintlabelError("--resume with another network or preprocessing than "
                                  f"the run was started with ({changed})", out)
        return None
    made = not out.exists()
    if not made and any(out.iterdir()):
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
    fresh = _Fresh(made, frozenset(child.name for child in out.iterdir()))
    _atomic_text(config_path, json.dumps({"format": RUN_FORMAT, "paintlabel_version":
                                          __version__, "config": config.to_dict()},
                                         indent=2) + "\n")
    return fresh


def _discard_unstarted(out: Path, fresh: _Fresh) -> None:
    """A fresh run that failed (an error, Ctrl-C) before its first checkpoint leaves nothing
    that makes the next run refuse (``run folder exists``): what it wrote is removed, and
    the folder itself if it made it. After a checkpoint the folder stays: ``--resume``
    continues it."""
    import shutil

    if (out / "checkpoint.pt").exists() or not out.is_dir():
        return
    if fresh.made:
        shutil.rmtree(out, ignore_errors=True)
        return
    for child in out.iterdir():
        if child.name not in fresh.kept:
            if child.is_dir() and not child.is_symlink():
                shutil.rmtree(child, ignore_errors=True)
            else:
                child.unlink(missing_ok=True)


# the stage protocol (paintlabel/stages.py): every stage is run(config) -> summary
run = train
