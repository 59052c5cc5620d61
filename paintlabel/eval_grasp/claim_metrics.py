"""The paper's claim, measured where it lives: folds, the operating point, the grasp point.

The paper (Qian, Weng et al., IROS 2020) claims a depth-only network tells a cloth's real
outer edge from its folds, where Canny on depth cannot, and that grasping at the least
uncertain predicted edge lands on the border. On held-out simulated recordings, whose
``truth/1`` rows give the cloth's mesh, :func:`claim_metrics` measures for a segmenter (a
model or run folder, through ``paintlabel.predict``) and for the Canny-Depth baseline with
the authors' parameters (``paintlabel.grasp.baselines.canny_depth_edges``, the detector
Canny-Depth grasps from) on the same captures:

* **fold false positives**: of the *fold pixels*
  (:func:`paintlabel.eval_grasp.uv_raster.fold_pixels`: on the cloth, more than 2 cm in UV
  from its border, yet a depth step or ridge of more than 3 mm), the share each calls outer
  edge — the network at its operating point (outer-edge probability above the model's
  threshold), Canny-Depth its edge pixels;
* **outer-edge precision and recall** at the operating point against the HSV labels (the
  figures of ``SegmentationMetrics.result(thresholds)``: ``precision@val``, ``recall@val``)
  and against the simulator's own outer-edge mask;
* **the grasp point**: per capture, whether our method's grasp on the network's maps (as
  ``paintlabel predict`` selects it), and Canny-Depth's, lies within 2 cm (UV) of the
  cloth's border (the judge's edge rule, ``paintlabel.eval_grasp.judge``).

Every pixel figure is counted on **the network's grid**: the segmenter's crop (default
``DEFAULT_CROP``) at its stride, i.e. depth pixels (top + s i, left + s j); the network's
probability there is its own output (``to_native`` repeats it over the stride x stride
block), Canny's edges and the fold pixels are computed at full resolution and sampled there.
docs/claim_metrics.md defines every figure. Needs no PyTorch for an ONNX model folder.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import cv2
import numpy as np
import pyarrow.parquet as pq

from paintlabel.eval_grasp.judge import JudgeRules
from paintlabel.eval_grasp.uv_raster import (
    FoldRule,
    border_distance,
    fold_pixels,
    lens,
    rasterise,
)
from schemas.labels import MASK_CLASSES, SPLITS

OUTER = MASK_CLASSES.index("outer_edge")


@dataclass(frozen=True)
class ClaimRules:
    fold: FoldRule = field(default_factory=FoldRule)
    # the judge's edge rule (a grasp within 2 cm of the border) and its off-cloth distance
    edge_band_m: float = JudgeRules().edge_band_m
    off_cloth_m: float = JudgeRules().off_cloth_m
    shell_m: float = 0.001  # the flex's radius: the rendered top sits this far above the mesh
    tolerance_px: int = 2  # the tolerant fold share: within this many pixels (full res)
    seed: int = 0  # Canny-Depth's random edge pixel: seed + the capture's position


def _grid(image: np.ndarray, preprocess) -> np.ndarray:
    """The network's pixels of a full-resolution image (crop, then every stride-th)."""
    if preprocess.crop is not None:
        top, left, height, width = preprocess.crop
        image = image[top:top + height, left:left + width]
    return image[::preprocess.stride, ::preprocess.stride]


class _Counts:
    """One detector's pixel counts over the captures."""

    def __init__(self) -> None:
        self.c = dict.fromkeys(("fold", "fold_called", "fold_near", "called", "called_fold",
                                "tp_label", "fp_label", "fn_label", "tp_truth", "fp_truth",
                                "fn_truth"), 0)

    def add(self, called_full: np.ndarray, fold_full: np.ndarray, label: np.ndarray,
            truth: np.ndarray, preprocess, tolerance_px: int) -> None:
        size = 2 * tolerance_px + 1
        near_full = cv2.dilate(called_full.astype(np.uint8), np.ones((size, size), np.uint8))
        called, fold, near = (_grid(a, preprocess) > 0 for a in (called_full, fold_full,
                                                                 near_full))
        c = self.c
        c["fold"] += int(fold.sum())
        c["fold_called"] += int((fold & called).sum())
        c["fold_near"] += int((fold & near).sum())
        c["called"] += int(called.sum())
        c["called_fold"] += int((called & fold).sum())
        for name, true in (("label", label), ("truth", truth)):
            c[f"tp_{name}"] += int((called & true).sum())
            c[f"fp_{name}"] += int((called & ~true).sum())
            c[f"fn_{name}"] += int((~called & true).sum())

    def result(self) -> dict:
        c = self.c

        def ratio(a: int, b: int) -> float | None:
            return a / b if b else None

        return {
            "fold_outer_share": ratio(c["fold_called"], c["fold"]),
            "fold_outer_share_near": ratio(c["fold_near"], c["fold"]),
            "outer_on_fold_share": ratio(c["called_fold"], c["called"]),
            "fold_pixels": c["fold"], "outer_pixels": c["called"],
            "outer_precision_labels": ratio(c["tp_label"], c["tp_label"] + c["fp_label"]),
            "outer_recall_labels": ratio(c["tp_label"], c["tp_label"] + c["fn_label"]),
            "outer_precision_truth": ratio(c["tp_truth"], c["tp_truth"] + c["fp_truth"]),
            "outer_recall_truth": ratio(c["tp_truth"], c["tp_truth"] + c["fn_truth"]),
        }


def _truth_rows(truth_files) -> dict:
    rows = {}
    for path in truth_files:
        table = pq.read_table(path, columns=["recording", "capture_index", "episode",
                                             "visible", "mask", "vertex_xyz", "vertex_uv"])
        for row in table.to_pylist():
            rows[row["recording"], row["capture_index"]] = row
    return rows


def _camera(metadata: dict, recording: str):
    """(the posed grasp Camera, the depth lens's intrinsics) of a recording, or None when the
    dataset does not know where its depth camera was (then no truth can be drawn into it)."""
    from paintlabel.calibration import parse_calibration
    from paintlabel.grasp.dataset import camera_of

    facts = metadata.get("recordings", {}).get(recording) or {}
    camera = camera_of(metadata, recording)
    if camera is None or camera.camera_to_world is None:
        return None
    calibration = parse_calibration(facts["calibration"], facts["depth_mode"],
                                    facts["color_mode"])
    return camera, calibration.depth.intrinsics


def chosen_uv(grasp, raster, visible: np.ndarray, off_cloth_m: float
              ) -> tuple[np.ndarray | None, float]:
    """(flat-cloth UV of a grasp's pixel, its distance from the cloth in m): the UV the
    pixel shows where it shows the cloth (distance 0); else, as the grasp judge does, the
    cloth point nearest the grasp's world point (``grasp.poses.point``) among the pixels that
    show the cloth, if within ``off_cloth_m`` (else None, and that distance)."""
    if not grasp.found:
        return None, math.inf
    cloth = raster.covered & (visible > 0)
    if cloth[grasp.v, grasp.u]:
        return raster.uv[grasp.v, grasp.u].copy(), 0.0
    if grasp.poses is None or not cloth.any():
        return None, math.inf
    distance = np.linalg.norm(raster.xyz[cloth] - np.asarray(grasp.poses.point), axis=1)
    best = int(np.argmin(distance))
    if distance[best] > off_cloth_m:
        return None, float(distance[best])
    return raster.uv[cloth][best].copy(), float(distance[best])


def _grasp_record(grasp, raster, visible, side_m: float, rules: ClaimRules) -> dict:
    uv, off = chosen_uv(grasp, raster, visible, rules.off_cloth_m)
    distance = None if uv is None else float(border_distance(uv[None], side_m)[0])
    return {"found": grasp.found, "reason": grasp.reason, "u": grasp.u, "v": grasp.v,
            "uv": None if uv is None else [round(float(x), 6) for x in uv],
            "off_cloth_m": None if math.isinf(off) else round(off, 6),
            "border_distance_m": None if distance is None else round(distance, 6),
            "within": distance is not None and distance <= rules.edge_band_m}


def _grasp_summary(records: list[dict]) -> dict:
    found = [r for r in records if r["found"]]
    within = sum(r["within"] for r in records)
    return {"captures": len(records), "found": len(found), "within": within,
            "off_cloth": sum(r["found"] and r["uv"] is None for r in records),
            "share": within / len(records) if records else None,
            "share_of_found": within / len(found) if found else None}


def _by_episode(records: list[dict]) -> list[dict]:
    """Per simulated episode (one drop or crumple of the cloth, truth/1's ``episode``): its
    captures and how many of each method's grasp points were within the band. Misses cluster
    by episode (a cloth state the model has not learnt), which a share over all captures
    hides (issue 25: version 1's 63 misses sat in 5 of 18 episodes)."""
    groups: dict[tuple[str, int], list[dict]] = {}
    for record in records:
        groups.setdefault((record["recording"], record["episode"]), []).append(record)
    return [{"recording": recording, "episode": episode, "captures": len(group),
             **{name: sum(r[name]["within"] for r in group)
                for name in ("model", "canny_depth")}}
            for (recording, episode), group in sorted(groups.items())]


DEFINITIONS = {
    "grid": "pixel counts on the network's grid: the segmenter's crop at its stride (depth "
            "pixels top + s*i, left + s*j); fold pixels and Canny edges computed at full "
            "resolution and sampled there",
    "fold_pixels": "pixels showing the cloth (the simulator's visible mask and the mesh "
                   "z-buffered into the depth camera) whose flat-cloth UV is more than "
                   "{border} m from the border, with a step or ridge: the seen surface's "
                   "height above the table ranges by more than {step} m over the {window} x "
                   "{window} window (2 sigma of the 1.5 mm depth noise at 0.7 m, above a flat "
                   "layer's 2 mm edge) and its second difference over {reach} px exceeds "
                   "{bend} m (not a tilted plane), and no pixel of that window shows the "
                   "border band (not the cloth's own edge)",
    "fold_outer_share": "fold pixels called outer edge / fold pixels (model: outer-edge "
                        "probability > its threshold; Canny-Depth: its edge pixels)",
    "fold_outer_share_near": "fold pixels within tolerance_px (full resolution) of a pixel "
                             "called outer edge / fold pixels: fair to Canny's 1-pixel lines",
    "outer_on_fold_share": "pixels called outer edge that are fold pixels / pixels called "
                           "outer edge",
    "outer_precision_labels": "called outer edge vs the HSV labels' outer edge, pixel for "
                              "pixel on the grid (the model's equals precision@val)",
    "outer_precision_truth": "the same against the simulator's outer-edge mask (truth/1)",
    "grasp_within_2cm": "captures whose selected grasp point lies within edge_band_m (UV) of "
                        "the cloth's border / captures (no grasp, or a point more than "
                        "off_cloth_m from the cloth, counts as not within); ours on the "
                        "model's maps at its operating point (paintlabel predict's choice), "
                        "Canny-Depth its random edge pixel (seed + capture position) on the "
                        "depth camera's pixels",
}


def claim_metrics(segment, dataset: Path, truth_files, splits=SPLITS,
                  rules: ClaimRules = ClaimRules(), per_capture: bool = True) -> dict:
    """The claim's figures (module docstring) for ``segment`` — a
    :class:`~paintlabel.predict.segmenter.Segmenter` or a model / run folder — and for
    Canny-Depth, on the captures of ``splits`` of the labels/1 ``dataset`` that the truth/1
    files ``truth_files`` describe and whose depth camera's pose is known.

    Returns a JSON-able dict: ``model`` and ``canny_depth`` (each: ``fold_outer_share``,
    ``fold_outer_share_near``, ``outer_on_fold_share``, ``fold_pixels``, ``outer_pixels``,
    ``outer_precision_labels`` / ``outer_recall_labels``, ``outer_precision_truth`` /
    ``outer_recall_truth``, ``grasp_within_2cm`` {captures, found, within, off_cloth, share,
    share_of_found}; the model also ``outer_precision`` / ``outer_recall`` / ``outer_iou``
    from ``SegmentationMetrics.result(thresholds)`` and ``threshold``), ``captures``,
    ``skipped`` (captures without truth or camera pose), ``by_episode`` (per episode of
    the truth: recording, episode, captures, and each method's captures within),
    ``segmenter``, ``rules``,
    ``definitions`` and, with ``per_capture``, one record per capture."""
    from paintlabel.grasp import run_method
    from paintlabel.grasp.baselines import canny_depth_edges
    from paintlabel.grasp.inputs import Observation
    from paintlabel.io.png import decode_png
    from paintlabel.predict.segmenter import (
        Segmenter,
        load_segmenter,
        operating_maps,
        probabilities,
    )
    from paintlabel.train.metrics import SegmentationMetrics
    from paintlabel.train.preprocess import prepare_mask
    from schemas.labels import split_shards
    from schemas.parquet import iter_rows

    segmenter = segment if isinstance(segment, Segmenter) else load_segmenter(Path(segment))
    splits = (splits,) if isinstance(splits, str) else tuple(splits)
    pre, thresholds = segmenter.preprocess, dict(segmenter.thresholds)
    shards, metadata = split_shards(dataset)
    truth = _truth_rows(truth_files)
    metrics = SegmentationMetrics(pre.stride, corner_thresholds=(0.5, thresholds["corner"]))
    counts = {"model": _Counts(), "canny_depth": _Counts()}
    grasps: dict[str, list[dict]] = {"model": [], "canny_depth": []}
    records, cameras, skipped = [], {}, 0
    for split in splits:
        for row in iter_rows(shards[split], ["recording", "capture_index", "depth", "mask"],
                             batch_rows=8):
            key = (row["recording"], row["capture_index"])
            if key[0] not in cameras:
                cameras[key[0]] = _camera(metadata, key[0])
            if key not in truth or cameras[key[0]] is None:
                skipped += 1
                continue
            camera, intrinsics = cameras[key[0]]
            t = truth[key]
            depth, label = decode_png(row["depth"]["bytes"]), decode_png(row["mask"]["bytes"])
            visible = decode_png(t["visible"]["bytes"])
            true_mask = decode_png(t["mask"]["bytes"])
            uv = np.asarray(t["vertex_uv"], np.float64).reshape(-1, 2)
            side_m = float(uv.max())
            raster = rasterise(np.asarray(t["vertex_xyz"]).reshape(-1, 3), uv,
                               camera.camera_to_world, lens(intrinsics), depth.shape,
                               rules.shell_m)
            fold = fold_pixels(raster, visible, side_m, rules.fold)
            label_outer = _grid(label[..., OUTER], pre) > 0
            truth_outer = _grid(true_mask[..., OUTER], pre) > 0

            # the network, as paintlabel predict runs it (probabilities, operating maps)
            probability = probabilities(segmenter, depth, f"{key[0]}:{key[1]}")
            grid_probability = np.stack([_grid(p, pre) for p in probability])
            metrics.add(grid_probability[None], prepare_mask(label, pre)[None])
            called = probability[OUTER] > thresholds["outer_edge"]
            counts["model"].add(called, fold, label_outer, truth_outer, pre, rules.tolerance_px)
            maps = operating_maps(probability, thresholds)
            ours = run_method("ours", Observation(depth_mm=depth, corner=maps[0],
                                                  outer=maps[1], inner=maps[2], camera=camera))

            edges = canny_depth_edges(Observation(depth_mm=depth))
            edges = np.zeros(depth.shape, bool) if isinstance(edges, str) else edges[0] > 0
            counts["canny_depth"].add(edges, fold, label_outer, truth_outer, pre,
                                      rules.tolerance_px)
            canny = run_method("canny-depth", Observation(depth_mm=depth, camera=camera),
                               seed=rules.seed + len(records))

            record = {"recording": key[0], "capture_index": key[1], "split": split,
                      "episode": int(t["episode"]),
                      "fold_pixels": int(_grid(fold, pre).sum())}
            for name, grasp in (("model", ours), ("canny_depth", canny)):
                record[name] = _grasp_record(grasp, raster, visible, side_m, rules)
                grasps[name].append(record[name])
            records.append(record)

    scores = metrics.result(thresholds) if records else None
    out: dict = {"captures": len(records), "skipped": skipped}
    for name in ("model", "canny_depth"):
        out[name] = {**counts[name].result(), "grasp_within_2cm": _grasp_summary(grasps[name])}
    if scores is not None:
        out["model"].update(outer_precision=scores["outer_edge"]["precision@val"],
                            outer_recall=scores["outer_edge"]["recall@val"],
                            outer_iou=scores["outer_edge"]["iou@val"])
    out["model"]["threshold"] = thresholds["outer_edge"]
    out["by_episode"] = _by_episode(records)
    out["segmenter"] = {"path": None if segmenter.path is None else str(segmenter.path),
                        "backend": segmenter.backend, "thresholds": thresholds,
                        "thresholds_chosen": segmenter.thresholds_chosen,
                        "crop": None if pre.crop is None else list(pre.crop),
                        "stride": pre.stride}
    out["rules"] = asdict(rules)
    fold = rules.fold
    out["definitions"] = {k: v.format(border=fold.border_m, step=fold.step_m, bend=fold.bend_m,
                                      reach=fold.reach_px, window=2 * fold.reach_px + 1)
                          for k, v in DEFINITIONS.items()}
    if per_capture:
        out["per_capture"] = records
    return out
