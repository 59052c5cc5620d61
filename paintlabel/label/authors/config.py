"""Settings of ``paintlabel import authors`` and ``paintlabel export-dataset``."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from paintlabel.config import check_bounds, setting
from paintlabel.errors import PaintlabelError
from schemas.parquet import DEFAULT_ROW_GROUP_ROWS, DEFAULT_SHARD_BYTES


def _require(value, what: str, where: str) -> None:
    if value is None:
        raise PaintlabelError(f"no {what} given ({where})")


@dataclass
class ImportAuthorsConfig:
    folder: Path | None = None  # a folder in the authors' layout; required
    out: Path | None = None  # the labels/1 dataset folder to write; required
    name: str | None = None  # the recording id of every row; default: the folder's name
    overwrite: bool = False
    max_shard_bytes: int = setting(DEFAULT_SHARD_BYTES, ge=1)
    row_group_rows: int = setting(DEFAULT_ROW_GROUP_ROWS, ge=1)

    def validate(self) -> None:
        check_bounds(self)
        _require(self.folder, "folder", "the FOLDER argument, or 'folder' in the --config file")
        _require(self.out, "output folder", "--out, or 'out' in the --config file")
        if self.name is not None and not self.name.strip():
            raise PaintlabelError("--name must not be empty")


@dataclass
class ExportDatasetConfig:
    dataset: Path | None = None  # a labels/1 dataset folder; required
    layout: Literal["authors"] = "authors"  # the folder layout to write
    out: Path | None = None  # the folder to write; required
    overwrite: bool = False

    def validate(self) -> None:
        check_bounds(self)
        _require(self.dataset, "dataset", "the DATASET argument, or 'dataset' in the --config "
                                          "file")
        _require(self.out, "output folder", "--out, or 'out' in the --config file")
