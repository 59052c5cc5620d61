"""Both round trips are byte-stable: export(import(F)) writes F's own files back, and
import(export(D)) gives D's images back, with D's split."""

from __future__ import annotations

import json

import numpy as np
import pyarrow.parquet as pq
import pytest

from paintlabel.label.authors import (
    ExportDatasetConfig,
    ImportAuthorsConfig,
    export_dataset,
    import_authors,
)
from schemas.labels import SPLITS, split_shards
from tests.label.authors.folders import folder_bytes, write_authors_folder

IMAGES = ("depth", "color", "mask")


def images_by_split(dataset) -> dict[str, list[tuple[bytes, ...]]]:
    shards, _ = split_shards(dataset)
    return {split: [tuple(row[column]["bytes"] for column in IMAGES)
                    for row in pq.read_table(shards[split], columns=list(IMAGES)).to_pylist()]
            for split in SPLITS}


@pytest.mark.parametrize("ids", [range(12), range(17), [4, 8, 15, 16, 23, 42, 108], range(3)],
                         ids=["12", "17", "gaps", "3"])
def test_export_of_import_writes_the_folder_back_byte_for_byte(ids, tmp_path):
    folder = tmp_path / "theirs"
    write_authors_folder(folder, ids=ids)
    import_authors(ImportAuthorsConfig(folder=folder, out=tmp_path / "labels"))
    export_dataset(ExportDatasetConfig(dataset=tmp_path / "labels", out=tmp_path / "back"))
    original, back = folder_bytes(folder), folder_bytes(tmp_path / "back")
    assert sorted(back) == sorted(original)
    assert [name for name in original if original[name] != back[name]] == []


def test_metres_made_as_opencv_makes_them_come_back_the_same_way(tmp_path):
    # mm * float32 0.001 differs from the float32 nearest to mm / 1000 in the last bit for
    # most millimetres: the import notes which one the folder's depth is, the export uses it
    folder = tmp_path / "theirs"
    written = write_authors_folder(folder, ids=range(6), times_milli=True)
    metres = written[0]["metres"]
    valid = ~np.isnan(metres)
    nearest = np.rint(metres[valid] * 1000).astype(np.float32) / np.float32(1000)
    assert (nearest != metres[valid]).any()  # the fixture really differs from the default
    import_authors(ImportAuthorsConfig(folder=folder, out=tmp_path / "labels"))
    info = json.loads((tmp_path / "labels" / "meta" / "info.json").read_text())
    assert info["sources"][0]["depth_metres"] == "float32 mm * 0.001f"
    export_dataset(ExportDatasetConfig(dataset=tmp_path / "labels", out=tmp_path / "back"))
    assert folder_bytes(tmp_path / "back") == folder_bytes(folder)


def test_import_of_export_gives_a_labelled_datasets_images_and_split_back(tiny_dataset,
                                                                          tmp_path):
    export_dataset(ExportDatasetConfig(dataset=tiny_dataset, out=tmp_path / "authors"))
    import_authors(ImportAuthorsConfig(folder=tmp_path / "authors", out=tmp_path / "again"))
    assert images_by_split(tmp_path / "again") == images_by_split(tiny_dataset)


def test_import_of_export_of_an_imported_folder_is_the_same_dataset(tmp_path):
    write_authors_folder(tmp_path / "theirs", ids=range(13))
    import_authors(ImportAuthorsConfig(folder=tmp_path / "theirs", out=tmp_path / "d"))
    export_dataset(ExportDatasetConfig(dataset=tmp_path / "d", out=tmp_path / "theirs2"))
    import_authors(ImportAuthorsConfig(folder=tmp_path / "theirs2", out=tmp_path / "d2",
                                       name="theirs"))
    # same images, ids, recording name: the shards are the same bytes
    for split in SPLITS:
        name = f"data/{split}-00000-of-00001.parquet"
        assert (tmp_path / "d" / name).read_bytes() == (tmp_path / "d2" / name).read_bytes()
