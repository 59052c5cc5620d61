import json

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from paintlabel.errors import SchemaError
from schemas import FRAMES_V1, FRAMES_V2, frames_shards
from schemas.frames import parse_camera_pose
from schemas.images import IMAGE_TYPE


def test_schema_carries_both_metadata_keys():
    schema = FRAMES_V2.schema({"fps": 30})
    assert json.loads(schema.metadata[b"paintlabel"]) == {"schema": "frames/2", "fps": 30}
    features = json.loads(schema.metadata[b"huggingface"])["info"]["features"]
    assert features["depth"] == {"_type": "Image"}
    assert features["capture_index"] == {"dtype": "int32", "_type": "Value"}
    assert FRAMES_V2.validate(schema)["fps"] == 30
    assert FRAMES_V1.validate(FRAMES_V1.schema({"fps": 5}))["fps"] == 5  # still importable
    assert FRAMES_V1.fields == FRAMES_V2.fields  # frames/2 changed the folder, not the columns


def replace_field(schema, name, new_field):
    fields = [new_field if f.name == name else f for f in schema]
    return pa.schema(fields, metadata=schema.metadata)


def test_validator_names_the_offending_column():
    schema = FRAMES_V2.schema()
    with pytest.raises(SchemaError, match="'depth' has type"):
        FRAMES_V2.validate(replace_field(schema, "depth", pa.field("depth", pa.binary())))
    with pytest.raises(SchemaError, match="missing column 'color'"):
        FRAMES_V2.validate(schema.remove(schema.get_field_index("color")))
    with pytest.raises(SchemaError, match="'capture_index' must not be nullable"):
        FRAMES_V2.validate(replace_field(schema, "capture_index",
                                         pa.field("capture_index", pa.int32(), True)))


def test_validator_checks_the_version_and_origin():
    schema = FRAMES_V2.schema()
    newer = schema.with_metadata({b"paintlabel": json.dumps({"schema": "frames/3"}).encode()})
    with pytest.raises(SchemaError, match="frames/3, this paintlabel reads frames/2"):
        FRAMES_V2.validate(newer)
    other = schema.with_metadata({b"paintlabel": json.dumps({"schema": "labels/1"}).encode()})
    with pytest.raises(SchemaError, match="not a frames/2 table"):
        FRAMES_V2.validate(other)
    with pytest.raises(SchemaError, match="not written by paintlabel"):
        FRAMES_V2.validate(pa.schema([pa.field("color", IMAGE_TYPE)]))


def write_shard(folder, contract, metadata):
    folder.mkdir(exist_ok=True)
    pq.write_table(contract.schema(metadata).empty_table(),
                   folder / "frames-00000-of-00001.parquet")
    return folder


def test_frames_shards_reads_both_versions(tmp_path):
    pose = [[1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.7],
            [0.0, 0.0, 0.0, 1.0]]
    new = write_shard(tmp_path / "new", FRAMES_V2, {"recording": "a", "paint": "x = 1",
                                                    "camera_pose": pose})
    _, metadata = frames_shards(new)
    assert metadata["schema"] == "frames/2" and metadata["camera_pose"] == pose
    assert metadata["paint"] == "x = 1"
    old = write_shard(tmp_path / "old", FRAMES_V1, {"recording": "b"})
    shards, metadata = frames_shards(old)
    assert [s.name for s in shards] == ["frames-00000-of-00001.parquet"]
    assert metadata["schema"] == "frames/1" and metadata["recording"] == "b"
    assert metadata["paint"] is None and metadata["camera_pose"] is None
    newer = write_shard(tmp_path / "newer", FRAMES_V2, {})
    pq.write_table(pa.table({"x": [1]}).replace_schema_metadata(
        {b"paintlabel": json.dumps({"schema": "frames/3"}).encode()}),
        newer / "frames-00000-of-00001.parquet")
    with pytest.raises(SchemaError, match="frames/3, this paintlabel reads frames/2"):
        frames_shards(newer)
    with pytest.raises(SchemaError, match="not a frames/2 folder"):
        frames_shards(tmp_path / "nowhere")


def test_camera_pose_is_a_rigid_4x4():
    pose = [[0, 1, 0, 0.5], [1, 0, 0, 0], [0, 0, -1, 1], [0, 0, 0, 1]]
    assert parse_camera_pose(json.dumps(pose)) == [[float(v) for v in r] for r in pose]
    assert parse_camera_pose(None) is None
    for bad, why in [("{", "not JSON"), ([[1, 0, 0], [0, 1, 0], [0, 0, 1]], "4 x 4"),
                     ([[1, 0, 0, "x"]] + pose[1:], "finite numbers"),
                     ([[1, 0, 0, float("nan")]] + pose[1:], "finite numbers"),
                     (pose[:3] + [[0, 0, 1, 1]], "0 0 0 1"),
                     ([[2, 0, 0, 0]] + pose[1:], "orthonormal")]:
        with pytest.raises(ValueError, match=why):
            parse_camera_pose(bad)
