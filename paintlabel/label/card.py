"""The dataset card (``README.md``) and ``meta/info.json`` of a ``labels/1`` folder."""

from __future__ import annotations

import json
from pathlib import Path

from schemas.labels import LABELS_V1, MASK_CLASSES, SPLITS

_FEATURES_YAML = """\
  features:
  - name: recording
    dtype: string
  - name: capture_index
    dtype: int32
  - name: timestamp_us
    dtype: int64
  - name: depth
    dtype: image
  - name: color
    dtype: image
  - name: mask
    dtype: image
"""


def write_info(directory: Path, info: dict) -> None:
    meta = directory / "meta"
    meta.mkdir(exist_ok=True)
    (meta / "info.json").write_text(json.dumps(info, indent=2, sort_keys=True) + "\n")


def front_matter(info: dict) -> list[str]:
    """The card's YAML front matter: what Hugging Face reads (the three splits' files, the
    features, the sizes). Shared by every writer of a labels/1 card."""
    splits = info["splits"]
    lines = ["---", "configs:", "- config_name: default", "  data_files:"]
    for split in SPLITS:
        lines += [f"  - split: {split}", f"    path: data/{split}-*"]
    lines += ["dataset_info:", _FEATURES_YAML.rstrip("\n"), "  splits:"]
    for split in SPLITS:
        lines += [f"  - name: {split}", f"    num_bytes: {splits[split]['bytes']}",
                  f"    num_examples: {splits[split]['rows']}"]
    return lines + ["task_categories:", "- image-segmentation", "tags:", "- robotics",
                    "- cloth", "- depth", "- paintlabel", "---", ""]


def split_table(info: dict) -> list[str]:
    """Rows and positive-pixel percentages per split, then over all splits."""
    splits = info["splits"]
    fractions = info["positive_fraction"]
    lines = ["| split | captures | " + " | ".join(f"{c} px" for c in MASK_CLASSES) + " |",
             "|---|---|" + "---|" * len(MASK_CLASSES)]
    for split in SPLITS:
        stats = splits[split]
        lines.append(f"| {split} | {stats['rows']} | " + " | ".join(
            f"{100 * stats['positive_fraction'][c]:.2f} %" for c in MASK_CLASSES) + " |")
    return lines + [
        "",
        "Positive pixels over all splits: " + ", ".join(
            f"{c} {100 * fractions[c]:.2f} %" for c in MASK_CLASSES) + ".",
    ]


def write_card(directory: Path, name: str, info: dict, out: Path) -> None:
    """``out``: the dataset folder as ``paintlabel label`` was given it (relative to where
    it ran, or absolute), which the loading snippet names: a path that exists from there."""
    rule = info["split_rule"]
    lines = front_matter(info)
    lines += [
        f"# {name}",
        "",
        "Cloth-region segmentation labels made by `paintlabel label` from RGB-D video of a "
        "painted cloth (red corners, yellow outer edges, green inner edges; Qian, Weng et al., "
        "*Cloth Region Segmentation for Robust Grasp Selection*, IROS 2020). The paint gives "
        "the labels for free: HSV thresholds on the color image, registered into the depth "
        "camera. A network is meant to learn the regions from **depth alone**.",
        "",
        "## Contents",
        "",
        f"Schema `{LABELS_V1.id}`. Every image is in the depth camera's pixel frame at its "
        "native resolution.",
        "",
        "| column | content |",
        "|---|---|",
        "| `recording` | recording id |",
        "| `capture_index` | capture number within the recording (as in its frames) |",
        "| `timestamp_us` | device timestamp of the depth image, µs |",
        "| `depth` | 16-bit PNG, millimetres, 0 = no return (the recording's own bytes) |",
        "| `color` | 8-bit RGB PNG: the color image resampled into the depth frame, black "
        "where the color camera saw no such point |",
        "| `mask` | 8-bit RGB PNG: channel 0 corner, 1 outer edge, 2 inner edge; 255 = on |",
        "",
        *split_table(info),
        "",
        "## How it was split",
        "",
        f"Each recording's timeline is cut into contiguous blocks of {rule['block_seconds']} s; "
        "every run of six blocks is dealt four to train, one to validation and one to test "
        f"(order drawn from seed {rule['seed']}). Captures within {rule['guard_seconds'] / 2} s "
        "of a border between blocks of different splits are left out, so no two splits hold "
        "near-identical neighbouring frames. Skipped captures: "
        + (", ".join(f"{n} {reason}" for reason, n in sorted(info["skipped"].items()))
           or "none") + ".",
        "",
        "## Thresholds",
        "",
        f"Paint thresholds `{info['paint']['source']}` (OpenCV HSV, hue 0–180), verbatim in "
        "`meta/info.json` with the calibration of every recording, its depth camera's pose in "
        "the world where known (`camera_pose`, 4 x 4 camera to world, metres) and the SHA-256 "
        "of every source shard.",
        "",
        "## Loading",
        "",
        "From the folder `paintlabel label` ran in (elsewhere, give this folder's path; from "
        "inside it, `data_dir=\".\"`):",
        "",
        "```python",
        "import datasets",
        f"ds = datasets.load_dataset(\"parquet\", data_dir={json.dumps(str(out))})",
        'ds["train"][0]["mask"]  # a PIL image',
        "```",
        "",
    ]
    (directory / "README.md").write_text("\n".join(lines))


def splits_info(stats, shards: dict[str, list]) -> dict:
    """meta/info.json's ``splits``: each split's counts, its shard files and their bytes."""
    return {split: {**stats.splits[split].describe(),
                    "shards": [path.name for path in shards[split]],
                    "bytes": sum(path.stat().st_size for path in shards[split])}
            for split in SPLITS}
