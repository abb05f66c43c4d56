"""
The occupancy network of Khurana et al. (CVPR 2023, appendix), after Zeng et al.'s planner.

The 4D input occupancy [B, T_in, Z, Y, X] is folded into a 2D bird's-eye image with
T_in * Z channels. An encoder of five 3x3 conv + BN + ReLU blocks ([2, 2, 3, 6, 5] layers,
[32, 64, 128, 256, 256] filters; 2x2 max-pool after blocks 1-3; blocks 1-4 resized to 1/4
of the input resolution and concatenated into block 5) feeds a decoder of two stride-2
deconvolutions, each followed by a 3x3 conv, and a final biased 3x3 conv to the output
channels. A biased 3x3 conv straight from the input to the output channels is added as a
skip. Output channels: Z (static), T_out * Z (dynamic) or (1 + T_out) * Z (residual: one
static grid plus one correction per future time).

Density activation: ReLU, as in the authors' model. It gives exact zeros (truly empty
space renders as fully transparent, so rays run to the grid boundary) while staying
linear for positive densities, which keeps the renderer's depth gradients well scaled;
softplus would leave every voxel slightly opaque and bias long rays short.

Layer layout (conv without bias before every BN, biased final and skip convs,
bilinear resize with align_corners=True, 3x3 deconvs with output_padding=1) matches the
authors' definition so that the parameter counts at the paper grid agree exactly
(see test/test_model.py).
"""
from __future__ import annotations

import copy

import torch
import torch.nn.functional as F
from torch import nn

from ..config import Config, ModelConfig


def _conv3x3(c_in: int, c_out: int, bias: bool = False) -> nn.Conv2d:
    return nn.Conv2d(c_in, c_out, kernel_size=3, stride=1, padding=1, bias=bias)


def _conv(c_in: int, c_out: int, kernel: int) -> nn.Conv2d:
    """Biased conv of an odd kernel size that keeps H and W (the skip and the head)."""
    return nn.Conv2d(c_in, c_out, kernel_size=kernel, stride=1, padding=kernel // 2, bias=True)


def _deconv3x3(c_in: int, c_out: int) -> nn.ConvTranspose2d:
    # kernel 3, stride 2, padding 1, output_padding 1: exactly doubles H and W.
    return nn.ConvTranspose2d(c_in, c_out, kernel_size=3, stride=2, padding=1,
                              output_padding=1, bias=False)


def _conv_bn_relu(c_in: int, c_out: int) -> list[nn.Module]:
    return [_conv3x3(c_in, c_out), nn.BatchNorm2d(c_out), nn.ReLU(inplace=True)]


class ConvBlock(nn.Sequential):
    """n_layers of 3x3 conv + BN + ReLU, optionally followed by a 2x2 max-pool."""

    def __init__(self, n_layers: int, c_in: int, c_out: int, max_pool: bool = False):
        layers: list[nn.Module] = []
        for i in range(n_layers):
            layers += _conv_bn_relu(c_in if i == 0 else c_out, c_out)
        if max_pool:
            layers.append(nn.MaxPool2d(kernel_size=2, stride=2))
        super().__init__(*layers)


class Encoder(nn.Module):
    """Five conv blocks; blocks 1-4 are resized to 1/4 resolution and concatenated into 5."""

    def __init__(self, c_in: int, layers: tuple[int, ...], widths: tuple[int, ...]):
        super().__init__()
        self.block1 = ConvBlock(layers[0], c_in, widths[0], max_pool=True)
        self.block2 = ConvBlock(layers[1], widths[0], widths[1], max_pool=True)
        self.block3 = ConvBlock(layers[2], widths[1], widths[2], max_pool=True)
        self.block4 = ConvBlock(layers[3], widths[2], widths[3])
        self.block5 = ConvBlock(layers[4], sum(widths[:4]), widths[4])
        self.out_channels = widths[4]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        size = (x.shape[-2] // 4, x.shape[-1] // 4)
        c1 = self.block1(x)
        c2 = self.block2(c1)
        c3 = self.block3(c2)
        c4 = self.block4(c3)
        # c2 is already at 1/4 resolution; interpolating it is the identity.
        feats = [F.interpolate(c, size=size, mode="bilinear", align_corners=True)
                 if c.shape[-2:] != size else c for c in (c1, c2, c3, c4)]
        return self.block5(torch.cat(feats, dim=1))


class Decoder(nn.Sequential):
    """deconv x2 + conv, deconv x2 + conv, then a biased conv to the output channels."""

    def __init__(self, c_in: int, widths: tuple[int, ...], c_out: int, head_kernel: int = 3):
        w1, w2 = widths
        super().__init__(
            _deconv3x3(c_in, w1), nn.BatchNorm2d(w1), nn.ReLU(inplace=True),
            *_conv_bn_relu(w1, w1),
            _deconv3x3(w1, w2), nn.BatchNorm2d(w2), nn.ReLU(inplace=True),
            *_conv_bn_relu(w2, w2),
            _conv(w2, c_out, head_kernel),
        )


def output_channels(variant: str, n_output: int, n_z: int) -> int:
    """Channels of the network's 2D output for a model variant."""
    if variant == "static":
        return n_z
    if variant == "dynamic":
        return n_output * n_z
    if variant == "residual":
        return (1 + n_output) * n_z
    raise ValueError(f"model.variant = {variant!r} is not one of static, dynamic, residual")


class OccupancyNet(nn.Module):
    """
    Binary past occupancy [B, T_in, Z, Y, X] -> future density sigma >= 0 [B, T_out, Z, Y, X].

    With ``model.free_space_input`` the input has one more slice, [B, T_in + 1, Z, Y, X]:
    the voxels the newest sweep's rays crossed (core/batch.network_input builds it).

    The static variant predicts one grid and expands it over T_out (a view, no copy).
    Y and X need not be multiples of 4: the input is zero-padded up to one and the output
    cropped back, since the two stride-2 deconvolutions return 4 * (size // 4).
    """

    def __init__(self, config: Config):
        super().__init__()
        mc: ModelConfig = config.model
        self.variant = mc.variant
        self.n_input = config.horizon.n_input
        self.n_output = config.horizon.n_output
        self.shape_zyx = config.grid.shape_zyx
        # Input slices: one per past sweep, plus the newest sweep's free space if asked.
        self.n_slices = self.n_input + int(mc.free_space_input)
        n_z = self.shape_zyx[0]
        c_in = self.n_slices * n_z
        c_out = output_channels(mc.variant, self.n_output, n_z)
        self.encoder = Encoder(c_in, mc.encoder_layers, mc.encoder_widths)
        self.decoder = Decoder(self.encoder.out_channels, mc.decoder_widths, c_out,
                               mc.head_kernel)
        self.skip = _conv(c_in, c_out, mc.skip_kernel)

    def logits(self, occupancy: torch.Tensor) -> torch.Tensor:
        """Pre-activation output [B, C_out, Y, X] (C_out as in output_channels)."""
        b, t, z, y, x = occupancy.shape
        if (t, z) != (self.n_slices, self.shape_zyx[0]):
            free = " + 1 free-space slice" if self.n_slices > self.n_input else ""
            raise ValueError(
                f"input occupancy has {t} slices, Z={z}; the model expects "
                f"T_in={self.n_input}{free}, Z={self.shape_zyx[0]}")
        image = occupancy.reshape(b, t * z, y, x)
        pad_y, pad_x = (-y) % 4, (-x) % 4
        if pad_y or pad_x:
            image = F.pad(image, (0, pad_x, 0, pad_y))
        out = self.skip(image) + self.decoder(self.encoder(image))
        return out[..., :y, :x]

    def forward(self, occupancy: torch.Tensor) -> torch.Tensor:
        b, _, z, y, x = occupancy.shape
        out = self.logits(occupancy)
        if self.variant == "static":
            sigma = F.relu(out).reshape(b, 1, z, y, x)
            return sigma.expand(b, self.n_output, z, y, x)
        if self.variant == "dynamic":
            return F.relu(out).reshape(b, self.n_output, z, y, x)
        out = out.reshape(b, 1 + self.n_output, z, y, x)
        return F.relu(out[:, :1] + out[:, 1:])


def _fold_bn(conv: nn.Module, bn: nn.BatchNorm2d) -> nn.Module:
    """Return a copy of conv (Conv2d or ConvTranspose2d) with the eval-mode BN folded into it."""
    fused = copy.deepcopy(conv)
    scale = bn.weight.detach() / torch.sqrt(bn.running_var + bn.eps)
    shift = bn.bias.detach() - bn.running_mean * scale
    w = fused.weight.detach()
    if isinstance(conv, nn.ConvTranspose2d):  # weight is [C_in, C_out, k, k]
        w = w * scale.reshape(1, -1, 1, 1)
    else:
        w = w * scale.reshape(-1, 1, 1, 1)
    bias = shift if conv.bias is None else conv.bias.detach() * scale + shift
    fused.weight = nn.Parameter(w, requires_grad=False)
    fused.bias = nn.Parameter(bias, requires_grad=False)
    return fused


def fuse_for_inference(model: OccupancyNet) -> OccupancyNet:
    """
    Return an eval-mode copy of the model with every BatchNorm folded into the conv before it.

    Same outputs (to float rounding) with one pass fewer over every feature map; for
    inference only (the fused copy cannot be trained).
    """
    fused = copy.deepcopy(model).eval()

    def fuse_sequential(seq: nn.Sequential) -> None:
        mods = list(seq)
        out: list[nn.Module] = []
        i = 0
        while i < len(mods):
            m = mods[i]
            if (isinstance(m, (nn.Conv2d, nn.ConvTranspose2d)) and i + 1 < len(mods)
                    and isinstance(mods[i + 1], nn.BatchNorm2d)):
                out.append(_fold_bn(m, mods[i + 1]))
                i += 2
            else:
                out.append(m)
                i += 1
        for key in list(seq._modules):
            del seq._modules[key]
        for j, m in enumerate(out):
            seq.add_module(str(j), m)

    for module in fused.modules():
        if isinstance(module, nn.Sequential):
            fuse_sequential(module)
    for p in fused.parameters():
        p.requires_grad_(False)
    return fused


def prepare_for_inference(model: OccupancyNet) -> OccupancyNet:
    """
    Return the fastest CPU form measured for online use: BN folded, channels_last weights.

    channels_last (NHWC) lets oneDNN run the 3x3 convolutions without layout
    conversions (about 20 % faster on the 2-core machine, BENCHMARKS.md "Learning");
    folding BN saves one pass per feature map. Call under torch.inference_mode().
    """
    return fuse_for_inference(model).to(memory_format=torch.channels_last)
