"""An int8 copy of a model folder: ``model.onnx`` quantised statically by ONNX Runtime.

:func:`quantize_model_folder` reads any model folder (``model.onnx`` + ``onnx.json``: a run
after ``paintlabel export``, or a model shipped in :mod:`paintlabel.models`) and writes a new
model folder whose ``model.onnx`` has int8 weights (per output channel) and uint8
activations, with the same input, output, preprocessing and thresholds — ``predict`` runs
it like any other model folder. Its ``onnx.json`` gains a ``quantization`` key saying how it
was made (docs/contracts.md); readers that predate the key ignore it.

**Calibration.** Static quantisation fixes each activation's int8 range from the ranges seen
on calibration inputs. They are captures of the ``train`` split of a labels/1 dataset,
evenly spaced over it, prepared exactly as ``predict`` prepares depth
(:func:`paintlabel.train.preprocess.prepare_depth` with the folder's ``preprocess``): ranges
measured on other inputs (random noise, another normalisation) would clip or waste the 256
levels. MinMax calibration: the ranges are the observed extremes, so the same captures give
the same model, byte for byte.

**Why the graph is prepared first.** The exported graph has a dynamic batch axis, and the
U-Net's padding of odd sizes is computed from it at run time (Shape, Gather, Slice, Pad).
The model folder's contract feeds batch 1 (``shape`` ``[1, 1, H, W]``), so the batch is fixed
to 1 and ONNX Runtime's basic (hardware-independent) optimisation folds those computations
to constants before quantising; the quantised model then holds no fp32 islands for them.
ONNX Runtime's CPU provider has no int8 ConvTranspose: the U-Net's up-sampling would run in
float between dequantise, layout and quantise steps (slower than in the fp32 model), so each
is rewritten first as the 1 x 1 Conv + DepthToSpace that computes the same sums
(:func:`_upsampling_as_conv`), and runs in int8 like every other convolution.
The network's last convolution (the head, whose output is ``logits``) stays float: its
output would otherwise be rounded to 256 levels over the whole logit range, coarse next to
thresholds as high as p > 0.8, and it is a small share of the work.

Imports no torch: ONNX Runtime's quantisation tools and onnx (core dependencies) only.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path
from typing import Literal

import numpy as np

from paintlabel.errors import PaintlabelError
from paintlabel.io.atomic import atomic_output_dir
from paintlabel.predict.model_folder import MODEL_FILE, MODEL_JSON, ModelSpec, read_model_json
from paintlabel.train.config import CALIBRATION_CAPTURES
from paintlabel.train.operating_point import THRESHOLDS_FILE, load_thresholds
from paintlabel.train.preprocess import prepare_depth

QuantFormat = Literal["QDQ", "QOperator"]
DEFAULT_CAPTURES = CALIBRATION_CAPTURES
CALIBRATION_SPLIT = "train"  # the ranges come from training captures, never held-out ones
METHOD = "MinMax"


def calibration_inputs(dataset: Path, spec: ModelSpec, captures: int = DEFAULT_CAPTURES
                       ) -> tuple[list[np.ndarray], list[str]]:
    """Up to ``captures`` prepared depth images ``(1, 1, H, W)`` float32 from the train
    split of a labels/1 dataset, evenly spaced over it, and their names
    (``recording-capture_index``); PaintlabelError (one line) if there are none."""
    import pyarrow.parquet as pq

    from paintlabel.io.png import decode_png
    from schemas.labels import split_shards
    from schemas.parquet import iter_rows

    dataset = Path(dataset)
    if captures < 1:
        raise PaintlabelError(f"--calibration-captures must be at least 1 (got {captures})")
    if not dataset.is_dir():
        raise PaintlabelError("no such calibration dataset (give a labels/1 dataset: "
                              "paintlabel label)", dataset)
    shards = split_shards(dataset)[0][CALIBRATION_SPLIT]  # SchemaError: not labels/1
    rows = sum(pq.ParquetFile(shard).metadata.num_rows for shard in shards)
    if rows == 0:
        raise PaintlabelError(f"the calibration dataset's {CALIBRATION_SPLIT} split is empty",
                              dataset)
    # evenly spaced row indices: the calibration sees the whole split, not its first seconds
    wanted = set(np.unique(np.linspace(0, rows - 1, min(captures, rows)).round().astype(int))
                 .tolist())
    inputs, names = [], []
    for index, row in enumerate(iter_rows(shards, ["recording", "capture_index", "depth"],
                                          batch_rows=16)):
        if index not in wanted or row["depth"] is None:
            continue
        depth = decode_png(row["depth"]["bytes"])
        name = f"{row['recording']}-{row['capture_index']:06d}"
        x = prepare_depth(depth, spec.preprocess)
        if tuple(x.shape) != tuple(spec.input_shape):
            raise PaintlabelError(f"calibration capture {name} gives input {tuple(x.shape)} "
                                  f"after the model's crop and stride; the model takes "
                                  f"{tuple(spec.input_shape)}", dataset)
        inputs.append(np.ascontiguousarray(x, np.float32)[None, None])
        names.append(name)
    if not inputs:
        raise PaintlabelError(f"no capture with depth in the calibration dataset's "
                              f"{CALIBRATION_SPLIT} split", dataset)
    return inputs, names


def _fixed_batch(model) -> None:
    """The batch axis of the model's inputs and outputs fixed to 1, in place."""
    for value in (*model.graph.input, *model.graph.output):
        dims = value.type.tensor_type.shape.dim
        if dims and not (dims[0].HasField("dim_value") and dims[0].dim_value != 1):
            dims[0].dim_value = 1  # replaces a dim_param ("batch")


def _upsampling_as_conv(model) -> int:
    """Each ConvTranspose with kernel = stride k (no padding, one group: the U-Net's
    up-sampling) replaced, in place, by a 1 x 1 Conv to ``k * k`` times the channels and a
    DepthToSpace: the same sums (exact in float32), but ONNX Runtime's CPU provider has an
    int8 kernel for Conv and none for ConvTranspose, which would run in float between
    dequantise, layout and quantise steps. Returns how many were replaced."""
    from onnx import helper, numpy_helper

    initializers = {tensor.name: tensor for tensor in model.graph.initializer}
    nodes, replaced, count = [], set(), 0
    for node in model.graph.node:
        attributes = {a.name: helper.get_attribute_value(a) for a in node.attribute}
        weight = (numpy_helper.to_array(initializers[node.input[1]])
                  if node.op_type == "ConvTranspose" and node.input[1] in initializers
                  else None)
        bias = node.input[2] if len(node.input) > 2 and node.input[2] else None
        k = None if weight is None else weight.shape[2]
        if (weight is None or weight.ndim != 4 or weight.shape[3] != k
                or list(attributes.get("strides", [])) != [k, k]
                or list(attributes.get("kernel_shape", [k, k])) != [k, k]
                or any(attributes.get("pads", [])) or attributes.get("group", 1) != 1
                or any(attributes.get("output_padding", []))
                or any(d != 1 for d in attributes.get("dilations", []))
                or attributes.get("auto_pad", b"NOTSET") not in (b"NOTSET", "NOTSET")
                or "output_shape" in attributes or (bias and bias not in initializers)):
            nodes.append(node)
            continue
        cin, cout = weight.shape[:2]
        count += 1
        # output channel c * k * k + a * k + b is (c, row offset a, column offset b): the
        # channel order of DepthToSpace's CRD mode
        as_conv = weight.transpose(1, 2, 3, 0).reshape(cout * k * k, cin, 1, 1)
        inputs = [node.input[0], f"{node.input[1]}/as_conv"]
        model.graph.initializer.append(numpy_helper.from_array(
            np.ascontiguousarray(as_conv), inputs[1]))
        replaced.add(node.input[1])
        if bias:
            inputs.append(f"{bias}/as_conv")
            model.graph.initializer.append(numpy_helper.from_array(
                np.repeat(numpy_helper.to_array(initializers[bias]), k * k), inputs[2]))
            replaced.add(bias)
        channels = f"{node.output[0]}/channels"
        nodes += [helper.make_node("Conv", inputs, [channels], name=f"{node.name}/as_conv",
                                   kernel_shape=[1, 1]),
                  helper.make_node("DepthToSpace", [channels], list(node.output),
                                   name=f"{node.name}/depth_to_space", blocksize=k,
                                   mode="CRD")]
    still_used = {name for node in nodes for name in node.input}
    kept = [t for t in model.graph.initializer if t.name not in replaced - still_used]
    del model.graph.initializer[:]
    model.graph.initializer.extend(kept)
    del model.graph.node[:]
    model.graph.node.extend(nodes)
    return count


def _float_for_quantization(source: Path, target: Path) -> None:
    """``source`` at batch 1 with its up-sampling as Conv, saved as ``target``."""
    import onnx

    model = onnx.load(str(source))
    _fixed_batch(model)
    _upsampling_as_conv(model)
    onnx.save(model, str(target))


# ops that only move or crop values: between the head's Conv and the output (the U-Net's
# output window is a Slice of the head's output), kept float with the head
_MOVES = {"Slice", "Reshape", "Transpose", "Pad", "Identity", "Squeeze", "Unsqueeze"}


def _head_nodes(path: Path) -> list[str]:
    """Names of the nodes from the last Conv before each graph output to that output (the
    network's head and the crop of its output window)."""
    import onnx

    model = onnx.load(str(path))
    producer = {out: node for node in model.graph.node for out in node.output}
    names: list[str] = []
    for value in model.graph.output:
        node = producer.get(value.name)
        chain = []
        while node is not None and node.op_type in _MOVES:
            chain.append(node)
            node = producer.get(node.input[0])
        if node is not None and node.op_type == "Conv":
            names += [n.name for n in (node, *chain) if n.name]
    return names


def _first_line(exc: Exception) -> str:
    return f"{exc.__class__.__name__}: {(str(exc).strip().splitlines() or [''])[0]}"


def quantize_onnx(source: Path, target: Path, input_name: str, inputs: list[np.ndarray],
                  quant_format: QuantFormat = "QDQ", per_channel: bool = True,
                  float_head: bool = True) -> None:
    """Write ``target``: ``source`` statically quantised on ``inputs`` (fed as
    ``input_name``), uint8 activations and int8 weights."""
    from onnxruntime.quantization import (
        CalibrationDataReader,
        CalibrationMethod,
        QuantFormat,
        QuantType,
        quantize_static,
    )
    from onnxruntime.quantization.shape_inference import quant_pre_process

    class Reader(CalibrationDataReader):
        def __init__(self) -> None:
            self.pending = iter(inputs)

        def get_next(self) -> dict | None:
            x = next(self.pending, None)
            return None if x is None else {input_name: x}

    with tempfile.TemporaryDirectory(prefix="paintlabel-quantize-") as tmp:
        fixed, prepared = Path(tmp) / "fixed.onnx", Path(tmp) / "prepared.onnx"
        try:
            _float_for_quantization(source, fixed)
            # symbolic shape inference gives up on the U-Net's runtime padding; ONNX's own
            # shape inference after the folding is enough for the quantiser
            quant_pre_process(str(fixed), str(prepared), skip_symbolic_shape=True)
        except Exception as exc:  # onnx/ORT raise their own kinds for a graph they refuse
            raise PaintlabelError(f"{MODEL_FILE} cannot be prepared for quantisation "
                                  f"({_first_line(exc)})", source) from None
        try:
            quantize_static(str(prepared), str(target), Reader(),
                            quant_format=getattr(QuantFormat, quant_format),
                            per_channel=per_channel, activation_type=QuantType.QUInt8,
                            weight_type=QuantType.QInt8,
                            calibrate_method=CalibrationMethod.MinMax,
                            nodes_to_exclude=_head_nodes(prepared) if float_head else None)
        except Exception as exc:  # as above: the quantiser's own kinds, one line for the CLI
            raise PaintlabelError(f"{MODEL_FILE} cannot be quantised ({_first_line(exc)})",
                                  source) from None


def quantize_model_folder(source: Path, target: Path, calibration: Path,
                          captures: int = DEFAULT_CAPTURES, quant_format: QuantFormat = "QDQ",
                          per_channel: bool = True, float_head: bool = True,
                          overwrite: bool = False) -> Path:
    """Write the model folder ``target``: ``source``'s network quantised to int8, calibrated
    on ``captures`` train captures of the labels/1 dataset ``calibration``; its
    ``onnx.json`` is the source's with the thresholds that ``predict`` reads for the source
    (a run folder's ``thresholds.json``) and a ``quantization`` record. Returns ``target``'s
    ``model.onnx``. PaintlabelError (one line) for a source that is no model folder, an
    unusable dataset, or a non-empty ``target`` without ``overwrite``."""
    source, target, calibration = Path(source), Path(target), Path(calibration)
    if quant_format not in ("QDQ", "QOperator"):
        raise PaintlabelError(f"quantisation format must be QDQ or QOperator (got "
                              f"{quant_format!r})")
    if not source.is_dir():
        raise PaintlabelError("no such model folder", source)
    for name in (MODEL_FILE, MODEL_JSON):
        if not (source / name).is_file():
            raise PaintlabelError(f"not a model folder: no {name} (paintlabel export writes "
                                  "one)", source)
    if target.resolve() == source.resolve():
        raise PaintlabelError("the int8 model folder must be another folder than its source",
                              target)
    spec = read_model_json(source)  # refuses an onnx.json predict could not read
    document = json.loads((source / MODEL_JSON).read_text())
    if "quantization" in document:
        raise PaintlabelError("this model folder is quantised already", source)
    inputs, names = calibration_inputs(calibration, spec, captures)
    thresholds, from_ = spec.thresholds, document.get("thresholds_from")
    if (source / THRESHOLDS_FILE).is_file():  # a run folder: predict reads this file's
        thresholds, chosen = load_thresholds(source)
        from_ = THRESHOLDS_FILE if chosen else "default"
    document.update(thresholds=thresholds, thresholds_from=from_ or (
        THRESHOLDS_FILE if spec.thresholds_chosen else "default"))
    document["quantization"] = {
        "format": quant_format, "weights": "int8", "activations": "uint8",
        "per_channel": per_channel, "float_head": float_head, "batch": 1,
        "source": source.resolve().name,
        "calibration": {"method": METHOD, "split": CALIBRATION_SPLIT,
                        "captures": len(names), "first": names[0], "last": names[-1],
                        "dataset": calibration.resolve().name}}
    with atomic_output_dir(target, overwrite) as staging:
        quantize_onnx(source / MODEL_FILE, staging / MODEL_FILE, spec.input, inputs,
                      quant_format, per_channel, float_head)
        (staging / MODEL_JSON).write_text(json.dumps(document, indent=2) + "\n")
    return target / MODEL_FILE
