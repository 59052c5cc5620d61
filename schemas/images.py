"""Image columns: the Hugging Face ``datasets`` Image layout, ``struct{bytes, path}``."""

from __future__ import annotations

import pyarrow as pa

# Image columns are declared nullable even where a contract always fills them: `datasets`
# only applies the Image feature from the `huggingface` metadata to a field that equals its
# own (nullable) Arrow field, so a non-nullable image column would load as a plain dict.
IMAGE_TYPE = pa.struct([pa.field("bytes", pa.binary()), pa.field("path", pa.string())])


def hf_feature(arrow_type: pa.DataType) -> dict:
    """The ``datasets`` feature description of a column type (for the ``huggingface`` key)."""
    if arrow_type == IMAGE_TYPE:
        return {"_type": "Image"}
    if pa.types.is_list(arrow_type):
        return {"feature": hf_feature(arrow_type.value_type), "_type": "Sequence"}
    names = {pa.string(): "string", pa.int32(): "int32", pa.int64(): "int64",
             pa.float32(): "float32", pa.float64(): "float64", pa.bool_(): "bool"}
    if arrow_type not in names:
        raise ValueError(f"no Hugging Face feature for Arrow type {arrow_type}")
    return {"dtype": names[arrow_type], "_type": "Value"}
