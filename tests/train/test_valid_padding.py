"""The ``paper`` preset's valid (unpadded) U-Net mirrors its input by its border, so its
output covers the whole input, as the U-Net paper's overlap-tile strategy does."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
import torch

from paintlabel.predict.segmenter import load_segmenter, probabilities
from paintlabel.predict.stage import depth_images
from paintlabel.train.config import PRESETS, NetworkConfig
from paintlabel.train.loop import train
from paintlabel.train.unet import UNet, build_model, mirror_pad, valid_border, valid_input_size
from tests.tiny_training import tiny_config

SIZES = [(243, 255), (37, 50), (101, 64), (16, 17), (1, 5)]


def test_the_border_is_the_unet_papers():
    assert valid_border(4) == 92  # 572 -> 388
    assert valid_input_size(4, 388) == 572
    assert (valid_input_size(4, 243), valid_input_size(4, 255)) == (428, 444)
    for depth in range(1, 7):
        assert valid_border(depth) == 6 * 2 ** depth - 4


@pytest.mark.parametrize("height, width", SIZES)
def test_the_paper_preset_output_is_its_input_size(height, width):
    network = PRESETS["paper"]["network"]
    assert network.padding == "valid" and network.base_channels == 64
    with torch.device("meta"):  # the preset's own 64..1024 network, shapes only
        model = build_model(network)
        assert model(torch.zeros(2, 1, height, width)).shape == (2, 3, height, width)
    assert model.output_window(height, width) == (0, 0, height, width)


@pytest.mark.parametrize("height, width", SIZES)
def test_every_skip_is_cropped_exactly_at_its_centre(height, width):
    model = UNet(base_channels=2, depth=4, padding="valid").eval()
    sizes = {}
    for name, blocks in (("down", model.down), ("up", model.up)):
        for index, block in enumerate(blocks):
            block.register_forward_hook(
                lambda _m, _i, out, key=(name, index): sizes.__setitem__(key, out.shape[-2:]))
    assert model(torch.rand(1, 1, height, width)).shape[-2:] == (height, width)
    for level in range(4):  # skip of level `level` against the upsampled map it joins
        skip, up = sizes[("down", level)], sizes[("up", 3 - level)]
        assert all((s - u) % 2 == 0 and s > u for s, u in zip(skip, up, strict=True))
    for level in range(1, 5):  # every map that is pooled is even
        assert all(s % 2 == 0 for s in sizes[("down", level - 1)])


def test_the_mirror_is_numpys_reflect_at_any_width():
    rng = np.random.default_rng(0)
    for shape, pads in [((5, 7), (3, 4, 2, 9)), ((3, 4), (10, 11, 12, 13)), ((1, 6), (2, 2, 3, 3))]:
        x = rng.random(shape).astype(np.float32)
        top, bottom, left, right = pads
        got = mirror_pad(torch.from_numpy(x)[None, None], *pads)[0, 0].numpy()
        assert np.array_equal(got, np.pad(x, ((top, bottom), (left, right)), mode="reflect"))


def test_same_padding_is_unchanged():
    torch.manual_seed(0)
    model = UNet(base_channels=4, depth=3, padding="same").eval()
    x = torch.rand(2, 1, 37, 50)
    # the authors' network: replicate-pad to a multiple of 2**depth, crop back
    padded = torch.nn.functional.pad(x, (0, 6, 0, 3), mode="replicate")
    with torch.no_grad():
        assert torch.equal(model(x), model(padded)[..., :37, :50])


def test_a_tiny_valid_network_trains_and_predicts_full_size_maps(tiny_dataset, tmp_path):
    out = tmp_path / "valid"
    config = tiny_config(tiny_dataset, out, epochs=1, max_batches=1)
    train(replace(config, network=NetworkConfig(4, 2, "valid")))
    metrics = json.loads((out / "metrics.json").read_text())
    assert "iou@val" in metrics["test"]["outer_edge"]
    onnx = json.loads((out / "onnx.json").read_text())
    segmenter = load_segmenter(out)
    assert segmenter.config.network.padding == "valid"
    name, depth = next(depth_images(tiny_dataset.parent / "frames" / "tiny"))
    p = probabilities(segmenter, depth)
    assert p.shape == (3, *depth.shape) and np.all(p > 0)  # every pixel has a prediction
    ort = pytest.importorskip("onnxruntime")
    x = np.random.default_rng(0).random((1, 1, *onnx["shape"][2:])).astype(np.float32)
    logits = ort.InferenceSession(str(out / "model.onnx")).run(None, {"depth": x})[0]
    assert logits.shape == (1, 3, *onnx["shape"][2:])
    with torch.no_grad():
        assert np.abs(logits - segmenter.model(torch.from_numpy(x)).numpy()).max() < 1e-4
