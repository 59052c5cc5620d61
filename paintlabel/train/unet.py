"""The U-Net of the paper: batch norm after every 3 x 3 convolution, ``depth`` down and up
steps, channels doubling from ``base_channels``, 1 depth channel in, 3 logits out.

``padding="same"`` is the authors' released network: the output has the input's size (the
input is padded up to a multiple of 2**depth and the output cropped back). ``"valid"`` is the
original, unpadded U-Net the paper's appendix describes: the output is smaller than the
input, and :meth:`UNet.output_window` says which part of the input it covers.
"""

from __future__ import annotations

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


class UNet(nn.Module):
    def __init__(self, in_channels: int = 1, classes: int = 3, base_channels: int = 16,
                 depth: int = 4, padding: str = "same"):
        super().__init__()
        self.depth = depth
        self.same = padding == "same"
        pad = 1 if self.same else 0
        widths = [base_channels * 2 ** i for i in range(depth + 1)]
        self.down = nn.ModuleList([DoubleConv(in_channels, widths[0], pad)] + [
            DoubleConv(widths[i], widths[i + 1], pad) for i in range(depth)])
        self.up = nn.ModuleList([nn.ConvTranspose2d(widths[i + 1], widths[i], 2, stride=2)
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
        x = x[..., :height, :width] if self.same else x
        return x.contiguous()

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
        """(top, left, height, width) of the input region the output covers."""
        if self.same:
            return 0, 0, height, width
        with torch.no_grad():
            out = self.forward(torch.zeros(1, self.down[0][0].in_channels, height, width))
        out_h, out_w = out.shape[-2:]
        return (height - out_h) // 2, (width - out_w) // 2, out_h, out_w


def build_model(network) -> UNet:
    model = UNet(1, 3, network.base_channels, network.depth, network.padding)
    return model.to(memory_format=torch.channels_last)
