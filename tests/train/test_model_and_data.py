"""The U-Net, the shared preprocessing, the metrics and the on-demand dataset."""

import numpy as np
import pytest
import torch

from paintlabel.errors import PaintlabelError
from paintlabel.train.config import PRESETS, Preprocess
from paintlabel.train.data import Augment, GroupShuffle, LabelsDataset
from paintlabel.train.metrics import SegmentationMetrics, match_points
from paintlabel.train.preprocess import prepare_depth, prepare_mask, to_native
from paintlabel.train.unet import UNet, build_model
from schemas.labels import split_shards


@pytest.mark.parametrize("height, width", [(243, 255), (64, 80), (37, 50)])
def test_same_padding_keeps_any_input_size(height, width):
    model = UNet(base_channels=4, depth=4).eval()
    assert model(torch.zeros(2, 1, height, width)).shape == (2, 3, height, width)
    batch_norms = [m for m in model.modules() if isinstance(m, torch.nn.BatchNorm2d)]
    convs = [m for m in model.modules() if isinstance(m, torch.nn.Conv2d)
             and m.kernel_size == (3, 3)]
    assert len(batch_norms) == len(convs) == 2 * (4 + 1 + 4)  # after every 3 x 3 conv


def test_presets_are_the_authors_and_the_papers_networks():
    authors = build_model(PRESETS["authors"]["network"])
    widths = [block[0].out_channels for block in authors.down]
    assert widths == [16, 32, 64, 128, 256]
    paper = PRESETS["paper"]["network"]
    assert paper.base_channels == 64 and paper.padding == "valid"
    valid = UNet(base_channels=2, depth=2, padding="valid").eval()
    # mirrored by its border first, the valid network's output covers the whole input
    assert valid.output_window(100, 120) == (0, 0, 100, 120)
    assert valid(torch.zeros(1, 1, 100, 120)).shape[-2:] == (100, 120)


@pytest.mark.parametrize("padding", ["same", "valid"])
def test_nearest_upsampling_is_the_same_network_but_its_up_steps(padding):
    from paintlabel.train.config import NetworkConfig

    transposed = UNet(base_channels=4, depth=3, padding=padding).eval()
    nearest = build_model(NetworkConfig(4, 3, padding, "nearest")).eval()
    x = torch.rand(1, 1, 61, 70)
    assert nearest(x).shape == transposed(x).shape == (1, 3, 61, 70)
    assert not any(isinstance(m, torch.nn.ConvTranspose2d) for m in nearest.modules())
    # each up-step's weights: 1 x 1 instead of 2 x 2, the rest of the network alike
    count = [sum(p.numel() for p in net.parameters()) for net in (transposed, nearest)]
    up_weights = sum(4 * 2 ** (i + 1) * 4 * 2 ** i for i in range(3))
    assert count[0] - count[1] == 3 * up_weights
    # the 1 x 1 convolution before the nearest x 2 is the same as after it
    step = nearest.up[0]
    low = torch.rand(1, 32, 5, 6)
    after = torch.nn.functional.conv2d(torch.nn.functional.interpolate(low, scale_factor=2),
                                       step[0].weight, step[0].bias)
    assert torch.allclose(step(low), after, atol=1e-5)
    with pytest.raises(PaintlabelError, match="upsampling must be one of"):
        NetworkConfig(4, 3, padding, "bilinear").validate()


def test_one_preprocessing_fills_holes_and_normalises():
    depth = np.full((40, 60), 700, np.uint16)
    depth[10:20, 10:30] = 650
    depth[0, 0] = 0  # a hole becomes the farthest depth, as the table around it
    x = prepare_depth(depth, Preprocess(crop=None, stride=1, normalize="minmax"))
    assert x.dtype == np.float32 and x.min() == 0 and x.max() == 1 and x[0, 0] == 1
    assert np.all(x[10:20, 10:30] == 0)
    assert np.all(prepare_depth(np.zeros((8, 8), np.uint16), Preprocess(None, 1)) == 0)
    with pytest.raises(PaintlabelError, match="16-bit"):
        prepare_depth(depth.astype(np.float32), Preprocess(None, 1))
    with pytest.raises(PaintlabelError, match="smaller than the network's crop"):
        prepare_depth(depth, Preprocess(crop=(0, 0, 80, 80), stride=1))
    mask = np.zeros((40, 60, 3), np.uint8)
    mask[6, 6, 1] = 255  # crop-local (2, 2): kept by the stride
    mask[7, 6, 1] = 255  # crop-local (3, 2): dropped by it
    pre = Preprocess(crop=(4, 4, 32, 48), stride=2)
    y = prepare_mask(mask, pre)
    assert y.shape == (3, 16, 24) and y[1, 1, 1] == 1 and y.sum() == 1
    back = to_native(y, (40, 60), pre)
    assert back.shape == (3, 40, 60) and back[1, 6:8, 6:8].min() == 1 and back.sum() == 4


def test_metrics_on_known_predictions():
    truth = np.zeros((1, 3, 40, 40), np.float32)
    truth[0, :, 10:20, 10:20] = 1
    metrics = SegmentationMetrics(stride=1)
    metrics.add(truth * 0.9 + 0.05, truth)  # perfect at either threshold
    result = metrics.result()
    for name in ("corner", "outer_edge", "inner_edge"):
        assert result[name]["iou@0.5"] == 1 and result[name]["average_precision"] == 1
    assert result["corner"]["f1@20px"] == 1
    shifted = SegmentationMetrics(stride=1)
    prediction = np.zeros_like(truth)
    prediction[0, :, 10:20, 15:25] = 0.7
    shifted.add(prediction, truth)
    r = shifted.result()["outer_edge"]
    assert r["iou@0.5"] == pytest.approx(50 / 150) and r["precision"] == 0.5
    assert r["iou@0.6"] == pytest.approx(50 / 150)
    # recall is 0.5 at every threshold that keeps the prediction, 0 above it: never 0.6
    assert r["precision@recall0.6"] == 0.0
    assert result["outer_edge"]["precision@recall0.6"] == 1.0


def test_precision_at_recall_reads_the_best_threshold_that_reaches_the_recall():
    truth = np.zeros((1, 3, 10, 10), np.float32)
    truth[0, :, :5] = 1  # 50 true pixels per class
    prediction = np.zeros_like(truth)
    prediction[0, :, :3] = 0.9  # 30 true at 0.9
    prediction[0, :, 3:5] = 0.4  # 20 more true at 0.4 ...
    prediction[0, :, 5:7] = 0.4  # ... with 20 false at 0.4
    metrics = SegmentationMetrics(stride=1)
    metrics.add(prediction, truth)
    # recall 0.6 needs 30 true: p > 0.5 gives them with precision 1
    assert metrics.precision_at_recall(1, 0.6) == 1.0
    # recall 0.8 needs the 0.4 pixels: 50 true, 20 false
    assert metrics.precision_at_recall(1, 0.8) == pytest.approx(50 / 70)
    assert match_points(np.array([[0.0, 0], [50, 50]]), np.array([[3.0, 4], [90, 90]]), 20) == 1


def test_the_dataset_decodes_on_demand_and_augments_depth_and_mask_alike(tiny_dataset):
    splits, _ = split_shards(tiny_dataset)
    pre = Preprocess(crop=None, stride=4)
    dataset = LabelsDataset(splits["train"], pre, Augment(1.0, 0.0, 30), seed=1)
    plain = LabelsDataset(splits["train"], pre)
    assert len(dataset) == len(plain) > 0
    x, y, index = dataset[0]
    x0, y0, _ = plain[0]
    assert x.shape == (1, 72, 80) and y.shape == (3, 72, 80) and index == 0
    # both flips applied (p = 1) to depth and mask together
    assert torch.equal(x[0], x0[0].flip(0).flip(1)) and torch.equal(y, y0.flip(1).flip(2))
    again = LabelsDataset(splits["train"], pre, Augment(0.5, 0.5, 30), seed=1)
    a, b = again[3], again[3]
    assert torch.equal(a[0], b[0])  # the draw depends on (seed, epoch, index) only
    sampler = GroupShuffle(plain, seed=0)
    order = list(sampler)
    assert sorted(order) == list(range(len(plain)))
    sampler.set_epoch(1)
    assert list(sampler) != order and sorted(sampler) == list(range(len(plain)))
    shares = [list(GroupShuffle(plain, rank=r, world=2)) for r in (0, 1)]
    assert len(shares[0]) == len(shares[1]) and set(shares[0]) | set(shares[1]) == set(order)
