"""A torch ``Dataset`` over a ``labels/1`` split that decodes captures on demand.

Nothing is loaded up front but the shards' row counts: an item is read from its Parquet row
group when asked for (each DataLoader worker keeps the last few row groups it read, so a
batch costs one read, not eight) and decoded there. :class:`GroupShuffle` orders the items
so that this works: each epoch it shuffles the row groups, takes them a few at a time and
shuffles the rows of those together — batches mix several stretches of time, and a worker
reads each row group once.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from pathlib import Path

import cv2
import numpy as np
import pyarrow.parquet as pq
import torch
from torch.utils.data import Dataset, Sampler

from paintlabel.errors import PaintlabelError
from paintlabel.io.png import decode_png
from paintlabel.train.config import Preprocess
from paintlabel.train.preprocess import prepare_depth, prepare_mask

COLUMNS = ["recording", "capture_index", "depth", "mask"]



class Augment:
    """Flips and a rotation, each with its probability, drawn per item from the seed, epoch
    and index (so any worker count gives the same batches); the same transform for depth
    (bilinear) and mask (nearest)."""

    def __init__(self, flip_p: float, rotate_p: float, degrees: float):
        self.flip_p, self.rotate_p, self.degrees = flip_p, rotate_p, degrees

    def __call__(self, depth: np.ndarray, mask: np.ndarray, rng: np.random.Generator):
        if rng.random() < self.flip_p:
            depth, mask = depth[:, ::-1], mask[:, :, ::-1]
        if rng.random() < self.flip_p:
            depth, mask = depth[::-1, :], mask[:, ::-1, :]
        if rng.random() < self.rotate_p:
            angle = rng.uniform(-self.degrees, self.degrees)
            height, width = depth.shape
            matrix = cv2.getRotationMatrix2D(((width - 1) / 2, (height - 1) / 2), angle, 1.0)
            depth = cv2.warpAffine(np.ascontiguousarray(depth), matrix, (width, height),
                                   flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            mask = np.stack([cv2.warpAffine(np.ascontiguousarray(m), matrix, (width, height),
                                            flags=cv2.INTER_NEAREST,
                                            borderMode=cv2.BORDER_CONSTANT, borderValue=0)
                             for m in mask])
        return np.ascontiguousarray(depth), np.ascontiguousarray(mask)


class LabelsDataset(Dataset):
    def __init__(self, shards: list[Path], pre: Preprocess, augment: Augment | None = None,
                 seed: int = 0, cached_groups: int = 4):
        self.shards = list(shards)
        self.pre, self.augment, self.seed = pre, augment, seed
        self.epoch = 0
        self.cached_groups = cached_groups
        # (shard, row group, first item) for every row group: the only thing held up front
        self.groups: list[tuple[int, int, int, int]] = []
        total = 0
        for shard_index, shard in enumerate(self.shards):
            meta = pq.ParquetFile(shard).metadata
            for group in range(meta.num_row_groups):
                rows = meta.row_group(group).num_rows
                if rows:
                    self.groups.append((shard_index, group, total, rows))
                    total += rows
        self.size = total
        self._starts = np.array([g[2] for g in self.groups], np.int64)
        self._cache: OrderedDict = OrderedDict()

    def __len__(self) -> int:
        return self.size

    def set_epoch(self, epoch: int) -> None:
        self.epoch = epoch

    def _group_rows(self, group_index: int) -> list[dict]:
        rows = self._cache.get(group_index)
        if rows is None:
            shard_index, group, _, _ = self.groups[group_index]
            table = pq.ParquetFile(self.shards[shard_index]).read_row_group(group, COLUMNS)
            rows = table.to_pylist()
            self._cache[group_index] = rows
            while len(self._cache) > self.cached_groups:
                self._cache.popitem(last=False)
        else:
            self._cache.move_to_end(group_index)
        return rows

    def row(self, index: int) -> dict:
        group_index = int(np.searchsorted(self._starts, index, side="right") - 1)
        return self._group_rows(group_index)[index - self.groups[group_index][2]]

    def __getitem__(self, index: int):
        row = self.row(index)
        depth = decode_png(row["depth"]["bytes"])
        mask = decode_png(row["mask"]["bytes"])
        if depth is None or mask is None or mask.ndim != 3:
            raise PaintlabelError(f"capture {row['recording']}:{row['capture_index']} has an "
                                  "image that does not decode")
        x = prepare_depth(depth, self.pre)
        y = prepare_mask(mask, self.pre)
        if self.augment is not None:
            rng = np.random.default_rng([self.seed, self.epoch, index])
            x, y = self.augment(x, y, rng)
        return torch.from_numpy(x[None]), torch.from_numpy(y), index


def _digest(*parts: int) -> int:
    return int.from_bytes(hashlib.sha256(repr(parts).encode()).digest()[:8], "little")


class GroupShuffle(Sampler[int]):
    """Row groups shuffled, then ``mix`` groups at a time with their rows shuffled together;
    with several processes (DDP), each takes every ``world``-th item of that order."""

    def __init__(self, dataset: LabelsDataset, seed: int = 0, shuffle: bool = True,
                 mix: int = 4, rank: int = 0, world: int = 1):
        self.dataset, self.seed, self.shuffle, self.mix = dataset, seed, shuffle, mix
        self.rank, self.world = rank, world
        self.epoch = 0

    def set_epoch(self, epoch: int) -> None:
        self.epoch = epoch

    def order(self) -> list[int]:
        groups = list(range(len(self.dataset.groups)))
        if not self.shuffle:
            return list(range(len(self.dataset)))
        rng = np.random.default_rng(_digest(self.seed, self.epoch))
        rng.shuffle(groups)
        order: list[int] = []
        for start in range(0, len(groups), self.mix):
            items = [self.dataset.groups[g][2] + r for g in groups[start:start + self.mix]
                     for r in range(self.dataset.groups[g][3])]
            rng.shuffle(items)
            order.extend(items)
        return order

    def __iter__(self):
        order = self.order()
        if self.world > 1 and self.shuffle:  # training: equal shares, padded by wrapping
            per = -(-len(order) // self.world)
            order = (order * 2)[:per * self.world]
        return iter(order[self.rank::self.world])

    def __len__(self) -> int:
        if self.shuffle:
            return -(-len(self.dataset) // self.world)
        return len(range(self.rank, len(self.dataset), self.world))
