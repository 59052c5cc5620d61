"""The data contracts between paintlabel's stages, as versioned Arrow schemas.

Each contract (``frames/2``, ``labels/1``, ...) is one module with its Arrow schema,
the metadata it carries and a validator whose error names the offending column. Stages
read and write Parquet only through these, so a contract changes in exactly one place.
"""

from schemas.contract import Contract, read_contract_metadata
from schemas.frames import FRAMES_V1, FRAMES_V2, FrameMetadata, frames_shards
from schemas.images import IMAGE_TYPE
from schemas.labels import LABELS_V1, MASK_CLASSES, SPLITS
from schemas.truth import TRUTH_V1

__all__ = ["Contract", "FRAMES_V1", "FRAMES_V2", "FrameMetadata", "IMAGE_TYPE", "LABELS_V1",
           "MASK_CLASSES", "SPLITS", "TRUTH_V1", "frames_shards", "read_contract_metadata"]
