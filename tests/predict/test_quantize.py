"""``paintlabel export FOLDER --int8``: an int8 model folder (paintlabel.predict.quantize)
that predict runs as it is, close to the float32 one, the same bytes every time, and one
clear line for what cannot be quantised.

The float32 folder is a small U-Net made by hand with onnx (two levels: Conv, MaxPool,
ConvTranspose, Concat, a 1 x 1 head; a dynamic batch axis as ``paintlabel export`` writes
it), on the input of the tiny dataset (tests/conftest.py ``tiny_dataset``: 288 x 320 depth,
stride 4): no torch, no training, and the same ops as the shipped model."""

from __future__ import annotations

import json

import numpy as np
import pytest

from paintlabel.errors import PaintlabelError
from paintlabel.io.png import decode_png
from paintlabel.predict import load_segmenter
from paintlabel.predict.quantize import _upsampling_as_conv, quantize_model_folder
from paintlabel.predict.segmenter import probabilities
from tests.helpers import assert_clean_error, assert_nothing_written, run_cli

ort = pytest.importorskip("onnxruntime")
onnx = pytest.importorskip("onnx")
SHAPE = (72, 80)  # the tiny dataset's 288 x 320 depth at stride 4
THRESHOLDS = {"corner": 0.55, "outer_edge": 0.45, "inner_edge": 0.6}


def tiny_unet() -> onnx.ModelProto:
    """depth (batch, 1, 72, 80) -> logits (batch, 3, 72, 80), seeded random weights."""
    from onnx import TensorProto, helper, numpy_helper

    rng = np.random.default_rng(7)

    def weight(name, *shape):
        fan_in = np.prod(shape[1:])
        return numpy_helper.from_array(
            (rng.standard_normal(shape) * np.sqrt(2 / fan_in)).astype(np.float32), name)

    def bias(name, n):
        return numpy_helper.from_array((0.1 * rng.standard_normal(n)).astype(np.float32), name)

    inits = [weight("w1", 4, 1, 3, 3), bias("b1", 4), weight("w2", 8, 4, 3, 3), bias("b2", 8),
             # ConvTranspose weights are (in, out, k, k); its output 4 channels
             weight("wu", 8, 4, 2, 2), bias("bu", 4), weight("w3", 4, 8, 3, 3), bias("b3", 4),
             weight("wh", 3, 4, 1, 1), bias("bh", 3)]
    same = {"kernel_shape": [3, 3], "pads": [1, 1, 1, 1]}
    nodes = [
        helper.make_node("Conv", ["depth", "w1", "b1"], ["c1"], name="/down0/Conv", **same),
        helper.make_node("Relu", ["c1"], ["r1"], name="/down0/Relu"),
        helper.make_node("MaxPool", ["r1"], ["p1"], name="/pool", kernel_shape=[2, 2],
                         strides=[2, 2]),
        helper.make_node("Conv", ["p1", "w2", "b2"], ["c2"], name="/down1/Conv", **same),
        helper.make_node("Relu", ["c2"], ["r2"], name="/down1/Relu"),
        helper.make_node("ConvTranspose", ["r2", "wu", "bu"], ["u"], name="/up/ConvTranspose",
                         kernel_shape=[2, 2], strides=[2, 2]),
        helper.make_node("Concat", ["r1", "u"], ["cat"], name="/cat", axis=1),
        helper.make_node("Conv", ["cat", "w3", "b3"], ["c3"], name="/merge/Conv", **same),
        helper.make_node("Relu", ["c3"], ["r3"], name="/merge/Relu"),
        helper.make_node("Conv", ["r3", "wh", "bh"], ["logits"], name="/head/Conv",
                         kernel_shape=[1, 1]),
    ]
    graph = helper.make_graph(
        nodes, "tiny", [helper.make_tensor_value_info("depth", TensorProto.FLOAT,
                                                      ["batch", 1, *SHAPE])],
        [helper.make_tensor_value_info("logits", TensorProto.FLOAT, ["batch", 3, *SHAPE])],
        inits)
    return helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])


@pytest.fixture(scope="module")
def fp32_folder(tmp_path_factory):
    """A model folder as ``paintlabel export`` writes one, of :func:`tiny_unet`."""
    folder = tmp_path_factory.mktemp("fp32") / "tiny"
    folder.mkdir()
    onnx.save(tiny_unet(), str(folder / "model.onnx"))
    (folder / "onnx.json").write_text(json.dumps(
        {"format": 1, "input": "depth", "shape": [1, 1, *SHAPE], "output": "logits",
         "preprocess": {"crop": None, "stride": 4, "normalize": "height"},
         "thresholds": THRESHOLDS, "thresholds_from": "thresholds.json"}, indent=2))
    return folder


@pytest.fixture(scope="module")
def int8_folder(fp32_folder, tiny_dataset, tmp_path_factory):
    target = tmp_path_factory.mktemp("int8") / "tiny-int8"
    written = quantize_model_folder(fp32_folder, target, tiny_dataset, captures=4)
    assert written == target / "model.onnx"
    return target


def test_the_int8_folder_runs_in_predict_and_agrees_with_fp32(fp32_folder, int8_folder,
                                                              frames, depth_png):
    from paintlabel.predict.stage import depth_images

    fp32, int8 = load_segmenter(fp32_folder), load_segmenter(int8_folder)
    assert int8.backend == "onnxruntime" and int8.thresholds == THRESHOLDS
    assert int8.thresholds_chosen and int8.input_shape == SHAPE
    # really int8: the convolutions' inputs are quantised, and no ConvTranspose is left
    graph = onnx.load(str(int8_folder / "model.onnx")).graph
    ops = {node.op_type for node in graph.node}
    assert {"QuantizeLinear", "DequantizeLinear", "DepthToSpace"} <= ops
    assert "ConvTranspose" not in ops
    # but the head stays float: its weights and its output, the logits, are not rounded
    head = next(node for node in graph.node if node.name == "/head/Conv")
    assert list(head.input[1:]) == ["wh", "bh"] and list(head.output) == ["logits"]
    differences = []
    for _, depth in list(depth_images(frames))[::6]:
        p32, p8 = probabilities(fp32, depth), probabilities(int8, depth)
        assert p8.shape == p32.shape == (3, *depth.shape) and p8.dtype == np.float32
        differences.append(np.abs(p8 - p32))
    differences = np.stack(differences)
    # a random network's logits are steep: a few pixels move far; nearly all stay close
    assert differences.mean() < 0.01, differences.mean()
    assert np.quantile(differences, 0.99) < 0.05
    assert differences.max() > 0  # it is another network, not the fp32 file copied
    record = json.loads((int8_folder / "onnx.json").read_text())
    source = json.loads((fp32_folder / "onnx.json").read_text())
    assert {k: v for k, v in record.items() if k != "quantization"} == source
    assert record["quantization"]["format"] == "QDQ"
    assert record["quantization"]["calibration"]["captures"] == 4
    assert record["quantization"]["calibration"]["split"] == "train"
    # predict as a user runs it: the int8 folder is a model folder like any other
    out = depth_png.parent / "predicted"
    result = run_cli("predict", depth_png, "--model", int8_folder, "--out", out)
    assert result.returncode == 0, result.stderr
    assert json.loads((out / "predict.json").read_text())["backend"] == "onnxruntime"
    stem = depth_png.stem
    written = decode_png((out / f"{stem}.outer_edge.png").read_bytes())
    expected = np.round(probabilities(int8, decode_png(depth_png.read_bytes()))[1] * 255)
    assert np.abs(written.astype(int) - expected).max() <= 1


def test_the_same_inputs_give_the_same_bytes(fp32_folder, int8_folder, tiny_dataset,
                                             tmp_path):
    # the command line, too: no torch is needed for a folder without model.pt
    again = tmp_path / "again"
    result = run_cli("export", fp32_folder, "--int8", "--calibration", tiny_dataset,
                     "--calibration-captures", 4, "--out", again)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == f"wrote {again / 'model.onnx'} (int8)"
    for name in ("model.onnx", "onnx.json"):
        assert (again / name).read_bytes() == (int8_folder / name).read_bytes(), name
    other = quantize_model_folder(fp32_folder, tmp_path / "other", tiny_dataset, captures=2)
    assert other.read_bytes() != (int8_folder / "model.onnx").read_bytes()  # calibration counts


def test_upsampling_as_conv_computes_what_conv_transpose_does():
    model = tiny_unet()
    x = np.random.default_rng(3).random((2, 1, *SHAPE), np.float32)
    before = ort.InferenceSession(model.SerializeToString()).run(None, {"depth": x})[0]
    assert _upsampling_as_conv(model) == 1
    assert "ConvTranspose" not in {node.op_type for node in model.graph.node}
    after = ort.InferenceSession(model.SerializeToString()).run(None, {"depth": x})[0]
    assert np.abs(after - before).max() < 1e-5


def test_what_cannot_be_quantised_is_one_line(fp32_folder, int8_folder, tiny_dataset,
                                              frames, tmp_path):
    target = tmp_path / "int8"
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "onnx.json").write_bytes((fp32_folder / "onnx.json").read_bytes())
    (broken / "model.onnx").write_bytes(b"not an onnx file")
    cases = [
        ((fp32_folder, target, tmp_path / "missing"), "no such calibration dataset"),
        ((fp32_folder, target, frames), "not a labels/1 folder"),
        ((tmp_path / "nowhere", target, tiny_dataset), "no such model folder"),
        ((frames, target, tiny_dataset), "not a model folder: no model.onnx"),
        ((int8_folder, target, tiny_dataset), "quantised already"),
        ((fp32_folder, fp32_folder, tiny_dataset), "another folder than its source"),
        ((broken, target, tiny_dataset), "model.onnx cannot be prepared for quantisation"),
    ]
    for args, message in cases:
        with pytest.raises(PaintlabelError, match=message) as caught:
            quantize_model_folder(*args)
        assert "\n" not in str(caught.value)
    with pytest.raises(PaintlabelError, match="at least 1"):
        quantize_model_folder(fp32_folder, target, tiny_dataset, captures=0)
    assert_nothing_written(target)
    # the command line: one line, exit 2, nothing written
    assert_clean_error(run_cli("export", frames, "--int8", "--calibration", tiny_dataset,
                               "--out", target), "not a model folder: no model.onnx")
    assert_clean_error(run_cli("export", fp32_folder, "--int8", "--out", target),
                       "--int8 needs --calibration")
    assert_clean_error(run_cli("export", fp32_folder, "--calibration", tiny_dataset),
                       "--calibration is an --int8 option")
    assert_nothing_written(target)


def test_export_int8_of_a_run_folder_exports_then_quantises(tiny_run, tiny_dataset, tmp_path):
    pytest.importorskip("torch")
    import shutil

    run = tmp_path / "run"
    shutil.copytree(tiny_run[0], run)  # the package's run is shared: work on a copy
    (run / "onnx.json").unlink()  # export writes it again from model.pt first
    result = run_cli("export", run, "--int8", "--calibration", tiny_dataset,
                     "--calibration-captures", 2)
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == [f"wrote {run / 'model.onnx'}",
                                          f"wrote {run / 'int8' / 'model.onnx'} (int8)"]
    chosen = json.loads((run / "thresholds.json").read_text())
    record = json.loads((run / "int8" / "onnx.json").read_text())
    assert record["thresholds"] == {name: chosen[name] for name in record["thresholds"]}
    assert record["thresholds_from"] == "thresholds.json"
    assert record["quantization"]["source"] == "run"
    segmenter = load_segmenter(run / "int8")
    assert segmenter.backend == "onnxruntime" and segmenter.thresholds == record["thresholds"]


def test_a_nearest_upsampling_run_quantises_without_a_pixel_shuffle(tiny_dataset, frames,
                                                                   tmp_path):
    """``--upsampling nearest``: the int8 graph has Resize where the transposed network has
    ConvTranspose (rewritten as Conv + DepthToSpace), and agrees with the float32 one."""
    pytest.importorskip("torch")
    from dataclasses import replace

    from paintlabel.train.loop import train
    from tests.tiny_training import tiny_config

    run = tmp_path / "nearest"
    config = tiny_config(tiny_dataset, run, epochs=1)
    train(replace(config, network=replace(config.network, upsampling="nearest")))
    result = run_cli("export", run, "--int8", "--calibration", tiny_dataset,
                     "--calibration-captures", 2)
    assert result.returncode == 0, result.stderr
    ops = {node.op_type for node in onnx.load(str(run / "int8" / "model.onnx")).graph.node}
    assert "Resize" in ops and not ops & {"ConvTranspose", "DepthToSpace"}
    from paintlabel.predict.stage import depth_images

    _, depth = next(iter(depth_images(frames)))
    p32 = probabilities(load_segmenter(run), depth)
    p8 = probabilities(load_segmenter(run / "int8"), depth)
    assert np.abs(p32 - p8).mean() < 0.01
