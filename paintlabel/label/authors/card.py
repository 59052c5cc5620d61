"""The dataset card of a labels/1 dataset imported from the authors' layout: the front matter
and split table of every labels/1 card (paintlabel/label/card.py), and a description that
says where the images came from and what they are not."""

from __future__ import annotations

import json
from pathlib import Path

from paintlabel.label.card import front_matter, split_table
from schemas.labels import LABELS_V1


def write_authors_card(directory: Path, name: str, info: dict, out: Path) -> None:
    source = info["sources"][0]
    rule = info["split_rule"]
    split_text = (f"as listed in the folder's `{rule['file']}` (written by `paintlabel "
                  "export-dataset`)" if "file" in rule else
                  "the authors' 4:1:1 as consecutive ids: of n ids sorted as numbers and "
                  "v = n // 6, train the first 4v, validation the next v, test the rest "
                  "(fewer than 6 ids: all train)")
    lines = front_matter(info) + [
        f"# {name}",
        "",
        "Cloth-region segmentation labels imported by `paintlabel import authors` from a "
        "folder in the layout of the authors' released dataset (Qian, Weng et al., *Cloth "
        "Region Segmentation for Robust Grasp Selection*, IROS 2020; "
        "github.com/thomasweng15/cloth-segmentation): `rgb_<id>.png`, `<id>_depth.npy` "
        "and `<id>_labels_{red,yellow,green}.png`.",
        "",
        "## Contents",
        "",
        f"Schema `{LABELS_V1.id}`, but **not** in a depth camera's pixel frame: the images are "
        "the authors' own, in their frame (in their dataset, the Azure Kinect's depth "
        "registered into its 1280 x 720 color camera, cropped and subsampled to 255 x 243). "
        "No calibration, depth or color mode, frame rate or camera pose is known.",
        "",
        "| column | content |",
        "|---|---|",
        f"| `recording` | `{source['recording']}` |",
        "| `capture_index` | the authors' id (`rgb_<id>.png`) |",
        "| `timestamp_us` | 0: the layout has no time |",
        "| `depth` | 16-bit PNG, millimetres (their metres, rounded), 0 = no return "
        "(their NaN) |",
        "| `color` | their `rgb_<id>.png` (its bytes, where it is an 8-bit RGB PNG) |",
        "| `mask` | 8-bit RGB PNG: channel 0 corner (their red), 1 outer edge (yellow), 2 "
        "inner edge (green); 255 = on |",
        "",
        *split_table(info),
        "",
        "## How it was split",
        "",
        f"{split_text[0].upper()}{split_text[1:]}.",
        "",
        "## Loading",
        "",
        "```python",
        "import datasets",
        f"ds = datasets.load_dataset(\"parquet\", data_dir={json.dumps(str(out))})",
        "```",
        "",
    ]
    (directory / "README.md").write_text("\n".join(lines))
