import json

import pyarrow as pa
import pytest

from paintlabel.errors import SchemaError
from schemas import FRAMES_V1
from schemas.images import IMAGE_TYPE


def test_schema_carries_both_metadata_keys():
    schema = FRAMES_V1.schema({"fps": 30})
    assert json.loads(schema.metadata[b"paintlabel"]) == {"schema": "frames/1", "fps": 30}
    features = json.loads(schema.metadata[b"huggingface"])["info"]["features"]
    assert features["depth"] == {"_type": "Image"}
    assert features["capture_index"] == {"dtype": "int32", "_type": "Value"}
    assert FRAMES_V1.validate(schema)["fps"] == 30


def replace_field(schema, name, new_field):
    fields = [new_field if f.name == name else f for f in schema]
    return pa.schema(fields, metadata=schema.metadata)


def test_validator_names_the_offending_column():
    schema = FRAMES_V1.schema()
    with pytest.raises(SchemaError, match="'depth' has type"):
        FRAMES_V1.validate(replace_field(schema, "depth", pa.field("depth", pa.binary())))
    with pytest.raises(SchemaError, match="missing column 'color'"):
        FRAMES_V1.validate(schema.remove(schema.get_field_index("color")))
    with pytest.raises(SchemaError, match="'capture_index' must not be nullable"):
        FRAMES_V1.validate(replace_field(schema, "capture_index",
                                         pa.field("capture_index", pa.int32(), True)))


def test_validator_checks_the_version_and_origin():
    schema = FRAMES_V1.schema()
    newer = schema.with_metadata({b"paintlabel": json.dumps({"schema": "frames/2"}).encode()})
    with pytest.raises(SchemaError, match="frames/2, this paintlabel reads frames/1"):
        FRAMES_V1.validate(newer)
    other = schema.with_metadata({b"paintlabel": json.dumps({"schema": "labels/1"}).encode()})
    with pytest.raises(SchemaError, match="not a frames/1 table"):
        FRAMES_V1.validate(other)
    with pytest.raises(SchemaError, match="not written by paintlabel"):
        FRAMES_V1.validate(pa.schema([pa.field("color", IMAGE_TYPE)]))
