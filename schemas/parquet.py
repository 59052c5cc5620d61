"""Writing and reading a contract's Parquet shards."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from schemas.contract import Contract
from schemas.errors import SchemaError

DEFAULT_SHARD_BYTES = 256 << 20
DEFAULT_ROW_GROUP_ROWS = 100


class ShardWriter:
    """Rows of one contract into ``PREFIX-NNNNN-of-NNNNN.parquet`` shards in a folder.

    Images are already compressed (JPEG/PNG), so columns are stored uncompressed and without
    statistics: compressing them again costs time and gains nothing.
    """

    def __init__(self, directory: Path, prefix: str, schema: pa.Schema | Callable[[], pa.Schema],
                 max_shard_bytes: int = DEFAULT_SHARD_BYTES,
                 row_group_rows: int = DEFAULT_ROW_GROUP_ROWS,
                 statistics_columns: list[str] | None = None):
        self.directory = Path(directory)
        self.prefix = prefix
        # a callable is resolved at the first write, so metadata that is still being
        # computed (the source file's hash) can finish alongside the first row group
        self._schema = schema
        self.max_shard_bytes = max_shard_bytes
        self.row_group_rows = row_group_rows
        self.statistics_columns = statistics_columns or []
        self._rows: list[dict] = []
        self._writer: pq.ParquetWriter | None = None
        self._shard_bytes = 0  # image bytes already in the open shard
        self._pending_bytes = 0  # image bytes of the buffered rows
        self._shards: list[Path] = []
        self.rows_written = 0

    def write(self, row: dict, nbytes: int = 0) -> None:
        self._rows.append(row)
        self._pending_bytes += nbytes
        if len(self._rows) >= self.row_group_rows:
            self._flush()

    @property
    def schema(self) -> pa.Schema:
        if callable(self._schema):
            self._schema = self._schema()
        return self._schema

    def _flush(self) -> None:
        if not self._rows:
            return
        if self._writer is not None and (
                self._shard_bytes + self._pending_bytes > self.max_shard_bytes):
            # start a new shard rather than let this row group push the open one past the cap
            self._writer.close()
            self._writer = None
            self._shard_bytes = 0
        if self._writer is None:
            path = self.directory / f".{self.prefix}-{len(self._shards):05d}.parquet"
            self._writer = pq.ParquetWriter(
                path, self.schema, compression="none", use_dictionary=["recording"],
                write_statistics=self.statistics_columns)
            self._shards.append(path)
        table = pa.Table.from_pylist(self._rows, schema=self.schema)
        self._writer.write_table(table, row_group_size=len(self._rows))
        self.rows_written += len(self._rows)
        self._shard_bytes += self._pending_bytes
        self._rows = []
        self._pending_bytes = 0

    def close(self) -> list[Path]:
        """Flush, close and give shards their final ``-NNNNN-of-NNNNN`` names."""
        self._flush()
        if self._writer is not None:
            self._writer.close()
            self._writer = None
        if not self._shards:
            # an empty table still records the schema (and the recording's metadata)
            path = self.directory / f".{self.prefix}-00000.parquet"
            pq.write_table(self.schema.empty_table(), path)
            self._shards.append(path)
        total = len(self._shards)
        final = []
        for index, path in enumerate(self._shards):
            target = self.directory / f"{self.prefix}-{index:05d}-of-{total:05d}.parquet"
            os.replace(path, target)
            final.append(target)
        return final


def contract_shards(directory: str | Path, contract: Contract) -> tuple[list[Path], dict]:
    """The shards of a contract folder and its metadata; SchemaError if it is not one."""
    directory = Path(directory)
    if not directory.is_dir():
        raise SchemaError(f"not a {contract.id} folder (no such folder)", directory)
    shards = sorted(p for p in directory.glob("*.parquet") if not p.name.startswith("."))
    if not shards:
        raise SchemaError(f"not a {contract.id} folder (no .parquet files)", directory)
    metadata: dict = {}
    for shard in shards:
        try:
            schema = pq.read_schema(shard)
        except (pa.ArrowInvalid, OSError) as exc:
            raise SchemaError(f"unreadable Parquet file ({exc})", shard) from None
        metadata = contract.validate(schema, shard)
    return shards, metadata


def iter_rows(shards: list[Path], columns: list[str] | None = None,
              batch_rows: int = 64) -> Iterator[dict]:
    """Rows as dicts, one record batch at a time (never the whole dataset in memory)."""
    for shard in shards:
        parquet = pq.ParquetFile(shard)
        for batch in parquet.iter_batches(batch_size=batch_rows, columns=columns):
            yield from batch.to_pylist()
