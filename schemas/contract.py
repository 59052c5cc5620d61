"""A versioned Arrow schema plus its validator."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import pyarrow as pa

from schemas.errors import SchemaError
from schemas.images import hf_feature

PAINTLABEL_KEY = b"paintlabel"
HUGGINGFACE_KEY = b"huggingface"


@dataclass(frozen=True)
class Contract:
    """One contract: ``name/version`` (e.g. ``frames/1``) and its columns."""

    name: str
    version: int
    fields: tuple[pa.Field, ...]

    @property
    def id(self) -> str:
        return f"{self.name}/{self.version}"

    def schema(self, metadata: dict | None = None) -> pa.Schema:
        """The Arrow schema with the ``paintlabel`` and ``huggingface`` metadata keys."""
        body = {"schema": self.id, **(metadata or {})}
        features = {field.name: hf_feature(field.type) for field in self.fields}
        return pa.schema(list(self.fields), metadata={
            PAINTLABEL_KEY: json.dumps(body, sort_keys=True).encode(),
            HUGGINGFACE_KEY: json.dumps({"info": {"features": features}}).encode(),
        })

    def validate(self, schema: pa.Schema, source: str | Path | None = None) -> dict:
        """Check ``schema`` against the contract; return its ``paintlabel`` metadata.

        Raises SchemaError naming the first offending column (missing, wrong type, nullable
        where it must not be) or the wrong schema version.
        """
        metadata = read_contract_metadata(schema, source)
        found = metadata.get("schema")
        if found != self.id:
            if isinstance(found, str) and found.split("/")[0] == self.name:
                raise SchemaError(f"schema version {found}, this paintlabel reads {self.id}",
                                  source)
            raise SchemaError(f"not a {self.id} table (schema {found!r})", source)
        for expected in self.fields:
            index = schema.get_field_index(expected.name)
            if index < 0:
                raise SchemaError(f"missing column {expected.name!r} ({self.id})", source)
            actual = schema.field(index)
            if not actual.type.equals(expected.type):
                raise SchemaError(f"column {expected.name!r} has type {actual.type}, "
                                  f"{self.id} requires {expected.type}", source)
            if actual.nullable and not expected.nullable:
                raise SchemaError(f"column {expected.name!r} must not be nullable ({self.id})",
                                  source)
        return metadata


def read_contract_metadata(schema: pa.Schema, source: str | Path | None = None) -> dict:
    raw = (schema.metadata or {}).get(PAINTLABEL_KEY)
    if raw is None:
        raise SchemaError("no 'paintlabel' schema metadata: not written by paintlabel", source)
    try:
        metadata = json.loads(raw)
    except ValueError:
        raise SchemaError("'paintlabel' schema metadata is not JSON", source) from None
    if not isinstance(metadata, dict):
        raise SchemaError("'paintlabel' schema metadata is not a JSON object", source)
    return metadata
