"""``frames/1``: one row per capture of a recording, as ``paintlabel extract`` writes it.

See shared/DESIGN.md §2.1. Color is the MJPG frame exactly as stored in the recording (other
color formats: lossless PNG); depth and IR are 16-bit grayscale PNGs in millimetres.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import pyarrow as pa

from schemas.contract import Contract
from schemas.images import IMAGE_TYPE

FRAMES_V1 = Contract(
    name="frames",
    version=1,
    fields=(
        pa.field("recording", pa.string(), nullable=False),
        pa.field("capture_index", pa.int32(), nullable=False),
        pa.field("color_timestamp_us", pa.int64()),
        pa.field("depth_timestamp_us", pa.int64()),
        pa.field("color", IMAGE_TYPE),
        pa.field("depth", IMAGE_TYPE),
        pa.field("ir", IMAGE_TYPE),
    ),
)


@dataclass
class FrameMetadata:
    """The ``paintlabel`` schema-metadata of a frames/1 table (the recording's facts)."""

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

    def to_dict(self) -> dict:
        return asdict(self)
