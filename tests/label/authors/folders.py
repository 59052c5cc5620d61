"""Small folders in the authors' released layout, written the way their tools write them:
``cv2.imwrite`` for the PNGs (the color as BGR, the labels as uint8 0/255) and ``np.save``
of float32 metres for the depth (whole millimetres made metres in float32, by default the
float32 nearest to mm / 1000; NaN where there is no return)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

SHAPE = (24, 32)  # height, width


def capture_arrays(capture_id: int, shape=SHAPE, times_milli=False) -> dict[str, np.ndarray]:
    """One capture's images: a gradient color, a tilted depth plane with holes, and labels
    (every class some pixels on, different per id)."""
    rng = np.random.default_rng(capture_id)
    height, width = shape
    rows, columns = np.mgrid[0:height, 0:width]
    bgr = np.stack([(columns * 7 + capture_id) % 256, (rows * 9) % 256,
                    rng.integers(0, 256, shape)], axis=2).astype(np.uint8)
    mm = (600 + rows * 3 + columns + capture_id).astype(np.uint16)
    # times_milli: mm times float32 0.001, as OpenCV's convertTo makes them
    metres = (mm.astype(np.float32) * np.float32(0.001) if times_milli
              else mm.astype(np.float32) / np.float32(1000))
    metres[rng.random(shape) < 0.1] = np.nan
    labels = {colour: np.where(rng.random(shape) < fraction, 255, 0).astype(np.uint8)
              for colour, fraction in (("red", 0.05), ("yellow", 0.2), ("green", 0.1))}
    return {"bgr": bgr, "metres": metres, **labels}


def write_capture(folder: Path, capture_id: int, arrays: dict[str, np.ndarray]) -> None:
    cv2.imwrite(str(folder / f"rgb_{capture_id}.png"), arrays["bgr"])
    np.save(folder / f"{capture_id}_depth.npy", arrays["metres"])
    for colour in ("red", "yellow", "green"):
        cv2.imwrite(str(folder / f"{capture_id}_labels_{colour}.png"), arrays[colour])


def write_authors_folder(folder: Path, ids=range(12), shape=SHAPE, times_milli=False
                         ) -> dict[int, dict]:
    """A folder of the given ids; returns each id's arrays."""
    folder.mkdir(parents=True, exist_ok=True)
    written = {}
    for capture_id in ids:
        written[capture_id] = capture_arrays(capture_id, shape, times_milli)
        write_capture(folder, capture_id, written[capture_id])
    return written


def folder_bytes(folder: Path) -> dict[str, bytes]:
    """Every file of a folder (not its hidden or sub-folders), by name."""
    return {path.name: path.read_bytes() for path in sorted(folder.iterdir()) if path.is_file()}
