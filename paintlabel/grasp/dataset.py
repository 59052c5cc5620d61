"""One capture of a ``labels/1`` dataset as a grasp :class:`Observation` (the ground-truth
masks stand in for the network's prediction)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from paintlabel.errors import PaintlabelError, SchemaError
from paintlabel.grasp.inputs import Camera, Observation
from paintlabel.io.png import decode_png
from schemas.labels import SPLITS
from schemas.labels import split_shards as labels_split_shards


@dataclass
class LabelledCapture:
    recording: str
    capture_index: int
    split: str
    index: int
    observation: Observation


def split_shards(dataset: Path, split: str) -> tuple[list[Path], dict]:
    if split not in SPLITS:
        raise PaintlabelError(f"--split must be one of {', '.join(SPLITS)} (got {split!r})")
    splits, metadata = labels_split_shards(dataset)
    chosen = splits[split]
    if not chosen:
        raise SchemaError(f"no {split} shards in the dataset", dataset)
    return chosen, metadata


def split_size(dataset: Path, split: str) -> int:
    shards, _ = split_shards(dataset, split)
    return sum(pq.ParquetFile(shard).metadata.num_rows for shard in shards)


def camera_of(metadata: dict, recording: str) -> Camera | None:
    """The depth camera of a recording from the dataset's metadata (exact lens rays), posed in
    the world when the metadata knows its ``camera_pose`` (then grasps get world poses)."""
    from paintlabel.calibration import parse_calibration, pixel_rays

    facts = metadata.get("recordings", {}).get(recording)
    if not facts or not facts.get("calibration"):
        return None
    calibration = parse_calibration(facts["calibration"], facts["depth_mode"],
                                    facts["color_mode"])
    intrinsics = calibration.depth.intrinsics
    K = np.array([[intrinsics.fx, 0, intrinsics.cx], [0, intrinsics.fy, intrinsics.cy],
                  [0, 0, 1]])
    x, y, _ = pixel_rays(intrinsics)
    pose = facts.get("camera_pose")
    return Camera(K=K, ray_table=(x, y),
                  camera_to_world=None if pose is None else np.asarray(pose, np.float64))


def read_capture(dataset: Path, split: str, index: int) -> LabelledCapture:
    """Row ``index`` of a split (0-based), decoded; PaintlabelError if out of range."""
    shards, metadata = split_shards(dataset, split)
    position = index
    for shard in shards:
        parquet = pq.ParquetFile(shard)
        for group in range(parquet.num_row_groups):
            rows = parquet.metadata.row_group(group).num_rows
            if position < rows:
                row = parquet.read_row_group(group).slice(position, 1).to_pylist()[0]
                return _capture(row, split, index, metadata)
            position -= rows
    total = index - position
    raise PaintlabelError(f"--index {index} is out of range: the {split} split has {total} "
                          "captures", dataset)


def _capture(row: dict, split: str, index: int, metadata: dict) -> LabelledCapture:
    depth = decode_png(row["depth"]["bytes"])
    color = decode_png(row["color"]["bytes"])
    mask = decode_png(row["mask"]["bytes"])
    if depth is None or color is None or mask is None:
        raise PaintlabelError(f"capture {row['recording']}:{row['capture_index']} has an "
                              "image that does not decode")
    observation = Observation(depth_mm=depth, color=color, corner=mask[:, :, 0] > 0,
                              outer=mask[:, :, 1] > 0, inner=mask[:, :, 2] > 0,
                              camera=camera_of(metadata, row["recording"]))
    return LabelledCapture(row["recording"], row["capture_index"], split, index, observation)
