"""``frames/2``: one row per capture of a recording, as ``paintlabel extract`` writes it.

See docs/contracts.md. Color is the MJPG frame exactly as stored in the recording (other
color formats: lossless PNG); depth and IR are 16-bit grayscale PNGs in millimetres.

A frames/2 folder holds the shards ``frames-NNNNN-of-NNNNN.parquet`` at its top and the
recording's summary in ``.meta/recording.json`` — a dot folder, which pyarrow's and Hugging
Face ``datasets``' discovery both skip, so ``pq.read_table(DIR)``,
``pyarrow.dataset.dataset(DIR)`` and ``datasets.load_dataset("parquet", data_dir=DIR)`` open
the folder as it is. The older ``frames/1`` (same columns, ``recording.json`` beside the
shards, no ``paint`` / ``camera_pose`` metadata) is still read: :func:`frames_shards`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path

import pyarrow as pa

from schemas.contract import Contract, SchemaError, read_contract_metadata
from schemas.images import IMAGE_TYPE

_FIELDS = (
    pa.field("recording", pa.string(), nullable=False),
    pa.field("capture_index", pa.int32(), nullable=False),
    pa.field("color_timestamp_us", pa.int64()),
    pa.field("depth_timestamp_us", pa.int64()),
    pa.field("color", IMAGE_TYPE),
    pa.field("depth", IMAGE_TYPE),
    pa.field("ir", IMAGE_TYPE),
)

FRAMES_V2 = Contract(name="frames", version=2, fields=_FIELDS)
FRAMES_V1 = Contract(name="frames", version=1, fields=_FIELDS)  # read, never written
FRAMES = FRAMES_V2  # what extract writes
READABLE = {contract.id: contract for contract in (FRAMES_V2, FRAMES_V1)}

# the recording's summary (captures, missing, shards, ... and the schema metadata), relative
# to the frames folder
RECORDING_JSON = Path(".meta") / "recording.json"
RECORDING_JSON_V1 = Path("recording.json")  # where frames/1 kept it: beside the shards

# file-level tags of a recording that extract lifts into the frames/2 metadata
PAINT_TAG = "PAINTLABEL_PAINT_TOML"  # the paint-threshold TOML that labels the recording
CAMERA_POSE_TAG = "PAINTLABEL_DEPTH_CAMERA_POSE"  # JSON 4 x 4, row-major, metres


@dataclass
class FrameMetadata:
    """The ``paintlabel`` schema-metadata of a frames/2 table (the recording's facts)."""

    recording: str
    calibration: str | None  # the raw calibration.json text, unchanged
    depth_mode: str | None
    color_mode: str
    color_format: str | None
    ir_mode: str | None
    fps: int
    start_offset_ns: int
    depth_delay_ns: int
    device_serial: str | None
    source_sha256: str
    source_name: str
    paintlabel_version: str
    tags: dict[str, str] = field(default_factory=dict)
    track_tags: dict[str, dict[str, str]] = field(default_factory=dict)
    attachment_tags: dict[str, str] = field(default_factory=dict)
    extract: dict = field(default_factory=dict)  # options used: every, start, end, ir
    # TOML text of the paint-threshold file that labels this recording (None: not known, use
    # the authors' thresholds)
    paint: str | None = None
    # the depth camera's pose in the world (camera -> world, 4 x 4 row-major, metres; OpenCV
    # camera axes: x right, y down, z forward), None when unknown
    camera_pose: list[list[float]] | None = None

    def to_dict(self) -> dict:
        return asdict(self)


def parse_camera_pose(value) -> list[list[float]] | None:
    """A 4 x 4 rigid pose as lists of floats, from a nested list or its JSON text; None when
    ``value`` is None; ValueError (saying what is wrong) for anything else."""
    import json
    import math

    if value is None:
        return None
    if isinstance(value, str):
        try:
            value = json.loads(value)
        except ValueError:
            raise ValueError("not JSON") from None
    if (not isinstance(value, list) or len(value) != 4
            or not all(isinstance(row, list) and len(row) == 4 for row in value)):
        raise ValueError("not a 4 x 4 list of lists")
    if not all(isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
               for row in value for v in row):
        raise ValueError("not all finite numbers")
    pose = [[float(v) for v in row] for row in value]
    if pose[3] != [0.0, 0.0, 0.0, 1.0]:
        raise ValueError("last row is not 0 0 0 1")
    rotation = [row[:3] for row in pose[:3]]
    for i in range(3):
        for j in range(3):
            dot = sum(rotation[k][i] * rotation[k][j] for k in range(3))
            if abs(dot - (i == j)) > 1e-4:
                raise ValueError("its rotation is not orthonormal")
    return pose


def frames_shards(directory: str | Path) -> tuple[list[Path], dict]:
    """The shards of a frames/2 (or older frames/1) folder and its ``paintlabel`` metadata,
    with ``paint`` and ``camera_pose`` (None where a frames/1 folder has none); SchemaError if
    it is neither."""
    import pyarrow.parquet as pq

    from schemas.parquet import contract_shards

    contract = FRAMES
    directory = Path(directory)
    first = next(iter(sorted(p for p in directory.glob("*.parquet")
                             if not p.name.startswith("."))), None) if directory.is_dir() \
        else None
    if first is not None:
        try:
            found = read_contract_metadata(pq.read_schema(first), first).get("schema")
        except (SchemaError, pa.ArrowInvalid, OSError):
            found = None  # contract_shards says what is wrong, naming frames/2
        contract = READABLE.get(found, FRAMES)
    shards, metadata = contract_shards(directory, contract)
    metadata.setdefault("paint", None)
    metadata.setdefault("camera_pose", None)
    return shards, metadata
