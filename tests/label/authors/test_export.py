"""``paintlabel export-dataset --layout authors``: a labels/1 dataset becomes a folder the
authors' training code reads (their file names, float32 metres with NaN, 0/255 label PNGs)."""

from __future__ import annotations

import numpy as np
import pyarrow.parquet as pq
from PIL import Image

from paintlabel.io.png import decode_png
from paintlabel.label.authors import (
    ExportDatasetConfig,
    ImportAuthorsConfig,
    export_dataset,
    import_authors,
)
from paintlabel.label.authors.files import depth_metres, depth_mm
from paintlabel.label.authors.layout import SPLITS_FILE, read_splits_file
from schemas.labels import SPLITS, split_shards
from tests.label.authors.folders import write_authors_folder


def test_every_16_bit_depth_comes_back_from_metres_exactly(tmp_path):
    mm = np.arange(65536, dtype=np.uint16).reshape(256, 256)
    metres = depth_metres(mm)
    assert metres.dtype == np.float32
    assert np.isnan(metres[mm == 0]).all() and not np.isnan(metres[mm > 0]).any()
    assert np.array_equal(depth_mm(metres, tmp_path), mm)


def test_the_export_writes_the_authors_files(tmp_path):
    write_authors_folder(tmp_path / "f", ids=range(6))
    import_authors(ImportAuthorsConfig(folder=tmp_path / "f", out=tmp_path / "labels"))
    summary = export_dataset(ExportDatasetConfig(dataset=tmp_path / "labels",
                                                 out=tmp_path / "out"))
    assert summary.ids == {"train": [0, 1, 2, 3], "validation": [4], "test": [5]}
    assert not summary.warnings and not summary.renumbered
    names = sorted(path.name for path in (tmp_path / "out").iterdir())
    assert names == sorted(f"{kind}" for i in range(6) for kind in (
        f"rgb_{i}.png", f"{i}_depth.npy", f"{i}_labels_red.png", f"{i}_labels_yellow.png",
        f"{i}_labels_green.png"))
    shards, _ = split_shards(tmp_path / "labels")
    row = pq.read_table(shards["train"]).to_pylist()[0]
    # read as their loader reads: PIL for the PNGs, np.load for the depth
    depth = np.load(tmp_path / "out" / "0_depth.npy")
    assert depth.dtype == np.float32 and depth.shape == (24, 32)
    mm = decode_png(row["depth"]["bytes"])
    assert np.array_equal(np.isnan(depth), mm == 0)
    assert np.allclose(depth[mm > 0], mm[mm > 0] / 1000, rtol=0, atol=1e-7)
    mask = decode_png(row["mask"]["bytes"])
    for channel, colour in enumerate(("red", "yellow", "green")):
        label = Image.open(tmp_path / "out" / f"0_labels_{colour}.png")
        assert label.mode == "L" and np.array_equal(np.asarray(label), mask[:, :, channel])
    rgb = Image.open(tmp_path / "out" / "rgb_0.png")
    assert rgb.mode == "RGB" and np.array_equal(np.asarray(rgb), decode_png(row["color"]["bytes"]))


def test_a_paintlabel_dataset_gets_ids_in_split_order_and_a_split_file(tiny_dataset, tmp_path):
    out = tmp_path / "authors"
    summary = export_dataset(ExportDatasetConfig(dataset=tiny_dataset, out=out))
    shards, _ = split_shards(tiny_dataset)
    counts = {split: sum(pq.ParquetFile(s).metadata.num_rows for s in shards[split])
              for split in SPLITS}
    assert summary.renumbered  # capture indices interleave across the time-block splits
    start, expected = 0, {}
    for split in SPLITS:
        expected[split] = list(range(start, start + counts[split]))
        start += counts[split]
    assert summary.ids == expected
    # the label stage's split is not 4:1:1 of consecutive ids: the split file keeps it
    assert (out / SPLITS_FILE).is_file() and SPLITS_FILE in summary.warnings[0]
    assert read_splits_file(out / SPLITS_FILE, list(range(start))) == expected
    assert len(list(out.glob("rgb_*.png"))) == start
