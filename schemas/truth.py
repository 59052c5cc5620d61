"""``truth/1``: the simulator's ground truth, one row per capture of a simulated recording.

Written by ``paintlabel simulate`` beside the recording as ``REC.truth.parquet``. Masks are in
the depth camera's pixel frame at native resolution with the ``labels/1`` mask encoding
(8-bit 3-channel PNG; channel 0 corner, 1 outer edge, 2 inner edge; 255 = on); ``visible`` is
the cloth's silhouette. Vertex positions are world coordinates in metres (z up, table top at
z = 0), flattened x, y, z per vertex; ``vertex_uv`` is each vertex's position on the flat
cloth in metres from a corner, flattened u, v — what grasp evaluation judges folds with.
"""

from __future__ import annotations

import pyarrow as pa

from schemas.contract import Contract
from schemas.images import IMAGE_TYPE

TRUTH_V1 = Contract(
    name="truth",
    version=1,
    fields=(
        pa.field("recording", pa.string(), nullable=False),
        pa.field("capture_index", pa.int32(), nullable=False),
        pa.field("timestamp_us", pa.int64(), nullable=False),
        pa.field("episode", pa.int32(), nullable=False),
        pa.field("episode_kind", pa.string(), nullable=False),
        pa.field("held", pa.bool_(), nullable=False),
        pa.field("mask", IMAGE_TYPE),
        pa.field("visible", IMAGE_TYPE),
        pa.field("vertex_xyz", pa.list_(pa.float32()), nullable=False),
        pa.field("vertex_uv", pa.list_(pa.float32()), nullable=False),
    ),
)
