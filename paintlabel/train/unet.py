"""The U-Net of the paper: batch norm after every 3 x 3 convolution, ``depth`` down and up
steps, channels doubling from ``base_channels``, 1 depth channel in, 3 logits out.

``padding="same"`` is the authors' released network: the output has the input's size (the
input is padded up to a multiple of 2**depth and the output cropped back). ``"valid"`` is the
original, unpadded U-Net the paper's appendix describes; as in the U-Net paper's overlap-tile
strategy (one tile here), the input is first mirrored (reflect padding) by the network's
border, 6 * 2**depth - 4 pixels a side (92 for depth 4), and on up to the next size at which
every pooled map is even, so the valid convolutions' output covers the whole input and is
cropped back to it. Either way the output has the input's size.

``upsampling="transposed"`` is the authors' up-step (a 2 x 2 transposed convolution of stride
2). ``"nearest"`` is a 1 x 1 convolution to the level's channels at the low resolution, then
nearest-neighbour x 2 (the two commute: the same function as upsampling first, at a quarter of
the work): the same maps and parameter count but for the up-steps' 4x fewer weights, and in
int8 ONNX Runtime keeps its whole graph channels-last, where the transposed convolution's
pixel shuffle (DepthToSpace) has no channels-last kernel and is transposed around at every
level (docs/figures.md: 0.84x the time of the int8 network).
"""

from __future__ import annotations

import warnings

import torch
from torch import nn
from torch.nn import functional as F


class DoubleConv(nn.Sequential):
    def __init__(self, cin: int, cout: int, padding: int):
        super().__init__(
            nn.Conv2d(cin, cout, 3, padding=padding, bias=False), nn.BatchNorm2d(cout),
            nn.ReLU(inplace=True),
            nn.Conv2d(cout, cout, 3, padding=padding, bias=False), nn.BatchNorm2d(cout),
            nn.ReLU(inplace=True))


def _level_sizes(depth: int, bottom: int) -> tuple[int, int]:
    """(input size, output size) of a valid U-Net whose bottom level's maps are ``bottom``
    pixels wide: each double convolution takes 4, each pooling halves an even size."""
    size = bottom
    for _ in range(depth):
        size = 2 * (size + 4)  # the level above: its convolved size, before pooling
    out = bottom
    for _ in range(depth):
        out = 2 * out - 4  # transposed convolution, then the double convolution
    return size + 4, out


def valid_border(depth: int) -> int:
    """Pixels a valid U-Net loses on each side: 2 per double 3 x 3 convolution at each
    level's scale, 6 * 2**depth - 4 in all (the U-Net paper's 572 -> 388: 92)."""
    size, out = _level_sizes(depth, 8)
    return (size - out) // 2


def valid_input_size(depth: int, size: int) -> int:
    """The smallest input of at least ``size + 2 * border`` pixels at which every pooled map
    of a valid U-Net is even (so the output is exactly the input less the border)."""
    smallest, _ = _level_sizes(depth, 0)
    bottom = max(3, -(-(size + 2 * valid_border(depth) - smallest) // 2 ** depth))
    return _level_sizes(depth, bottom)[0]


def mirror_pad(x: torch.Tensor, top: int, bottom: int, left: int, right: int) -> torch.Tensor:
    """Reflect padding of any width: reflected again and again where the pad is wider than
    the image (replicated where the image is a single pixel)."""
    while top or bottom or left or right:
        height, width = x.shape[-2:]
        step = [min(left, width - 1), min(right, width - 1), min(top, height - 1),
                min(bottom, height - 1)]
        mode = "reflect"
        if not any(step):  # a single row or column: nothing to reflect
            step, mode = [left, right, top, bottom], "replicate"
        x = F.pad(x, step, mode=mode)
        left, right, top, bottom = (left - step[0], right - step[1], top - step[2],
                                    bottom - step[3])
    return x


def _up_step(cin: int, cout: int, upsampling: str) -> nn.Module:
    if upsampling == "transposed":
        return nn.ConvTranspose2d(cin, cout, 2, stride=2)
    if upsampling == "nearest":
        return nn.Sequential(nn.Conv2d(cin, cout, 1), nn.Upsample(scale_factor=2,
                                                                  mode="nearest"))
    raise ValueError(f"upsampling must be transposed or nearest (got {upsampling!r})")


class UNet(nn.Module):
    def __init__(self, in_channels: int = 1, classes: int = 3, base_channels: int = 16,
                 depth: int = 4, padding: str = "same", upsampling: str = "transposed"):
        super().__init__()
        self.depth = depth
        self.same = padding == "same"
        pad = 1 if self.same else 0
        widths = [base_channels * 2 ** i for i in range(depth + 1)]
        self.down = nn.ModuleList([DoubleConv(in_channels, widths[0], pad)] + [
            DoubleConv(widths[i], widths[i + 1], pad) for i in range(depth)])
        self.up = nn.ModuleList([_up_step(widths[i + 1], widths[i], upsampling)
                                 for i in reversed(range(depth))])
        self.merge = nn.ModuleList([DoubleConv(2 * widths[i], widths[i], pad)
                                    for i in reversed(range(depth))])
        self.head = nn.Conv2d(widths[0], classes, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        # channels-last lets oneDNN's CPU convolutions run ~1.3x faster in training and
        # ~2x in inference; the model's parameters are converted by to_channels_last()
        x = x.contiguous(memory_format=torch.channels_last)
        height, width = x.shape[-2:]
        if self.same:
            multiple = 2 ** self.depth
            x = F.pad(x, (0, (-width) % multiple, 0, (-height) % multiple), mode="replicate")
        else:  # mirror by the border (and on to a valid size): the output covers the input
            with warnings.catch_warnings():  # traced for ONNX: H, W fixed, the pads constant
                warnings.simplefilter("ignore", torch.jit.TracerWarning)
                border = valid_border(self.depth)
                x = mirror_pad(x, border, valid_input_size(self.depth, height) - height - border,
                               border, valid_input_size(self.depth, width) - width - border)
        skips = []
        for level, block in enumerate(self.down):
            x = block(x if level == 0 else F.max_pool2d(x, 2))
            skips.append(x)
        x = skips.pop()
        for up, merge in zip(self.up, self.merge, strict=True):
            x = up(x)
            skip = skips.pop()
            if not self.same:  # centre-crop the skip to the upsampled size
                dy = (skip.shape[-2] - x.shape[-2]) // 2
                dx = (skip.shape[-1] - x.shape[-1]) // 2
                skip = skip[..., dy:dy + x.shape[-2], dx:dx + x.shape[-1]]
            x = merge(torch.cat([skip, x], dim=1))
        x = self.head(x)
        return x[..., :height, :width].contiguous()

    def for_inference(self) -> UNet:
        """Eval mode with every batch norm folded into the convolution before it (the same
        function, fewer passes over memory), channels-last."""
        from torch.nn.utils.fusion import fuse_conv_bn_eval

        self.eval()
        for block in self.modules():
            if isinstance(block, DoubleConv):
                for conv, norm in ((0, 1), (3, 4)):
                    if isinstance(block[norm], nn.BatchNorm2d):
                        block[conv] = fuse_conv_bn_eval(block[conv], block[norm])
                        block[norm] = nn.Identity()
        return self.to(memory_format=torch.channels_last)

    def output_window(self, height: int, width: int) -> tuple[int, int, int, int]:
        """(top, left, height, width) of the input region the output covers: all of it, with
        either padding (kept for the callers that place the output in the input frame)."""
        return 0, 0, height, width


def build_model(network) -> UNet:
    model = UNet(1, 3, network.base_channels, network.depth, network.padding,
                 network.upsampling)
    return model.to(memory_format=torch.channels_last)
