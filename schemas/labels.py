"""``labels/1``: the training dataset ``paintlabel label`` writes (docs/contracts.md).

A Hugging Face–compatible folder: ``data/{train,validation,test}-NNNNN-of-NNNNN.parquet``,
a dataset card ``README.md`` and ``meta/info.json``. Every image is in the depth camera's
pixel frame at native resolution: ``depth`` is the recording's 16-bit PNG (millimetres,
0 = invalid) passed through unchanged, ``color`` the color image resampled into the depth
frame (8-bit RGB PNG, black where no color was seen), ``mask`` an 8-bit RGB PNG with channel
0 = corner, 1 = outer edge, 2 = inner edge, 255 = on.

The ``paintlabel`` schema metadata holds, per recording (``recordings``: name -> facts), the
raw ``calibration``, ``depth_mode``, ``color_mode``, ``fps`` and — only where the recording
knows it (a simulated one does) — ``camera_pose``: the depth camera's pose in the world,
4 x 4 camera -> world, row-major, metres, OpenCV camera axes. Absent means unknown.
"""

from __future__ import annotations

from pathlib import Path

import pyarrow as pa

from schemas.contract import Contract
from schemas.images import IMAGE_TYPE

SPLITS = ("train", "validation", "test")

LABELS_V1 = Contract(
    name="labels",
    version=1,
    fields=(
        pa.field("recording", pa.string(), nullable=False),
        pa.field("capture_index", pa.int32(), nullable=False),
        pa.field("timestamp_us", pa.int64(), nullable=False),
        pa.field("depth", IMAGE_TYPE),
        pa.field("color", IMAGE_TYPE),
        pa.field("mask", IMAGE_TYPE),
    ),
)

# mask channels, in order
MASK_CLASSES = ("corner", "outer_edge", "inner_edge")


def split_shards(dataset: str | Path) -> tuple[dict[str, list[Path]], dict]:
    """The shards of each split of a labels/1 dataset folder (``DIR/data/SPLIT-*``), and its
    ``paintlabel`` metadata; SchemaError if the folder is not labels/1."""
    from schemas.parquet import contract_shards

    shards, metadata = contract_shards(Path(dataset) / "data", LABELS_V1)
    return {name: [s for s in shards if s.name.startswith(f"{name}-")] for name in SPLITS}, \
        metadata
