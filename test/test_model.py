"""The occupancy network: faithful parameter counts, output shapes, density >= 0, BN folding."""
from dataclasses import replace

import pytest
import torch

from helpers.configs import tiny_config
from helpers.training import synthetic_samples, training_config
from occ_forecast_ros.config import PRESETS, ConfigError, ModelConfig
from occ_forecast_ros.core.batch import collate_samples
from occ_forecast_ros.learning.model import OccupancyNet, fuse_for_inference
from occ_forecast_ros.learning.train import forward_loss

# The authors' definition at the paper grid (700 x 700 x 45): counting needs no forward pass.
PAPER_COUNTS = [
    ("nuscenes-1s", "dynamic", 7_853_752),   # 2 in / 2 out
    ("nuscenes-3s", "dynamic", 8_592_832),   # 6 / 6
    ("kitti-1s", "dynamic", 8_353_387),      # 5 / 5
    ("kitti-1s", "static", 7_884_847),       # 5 / 5
]


@pytest.mark.parametrize("preset_name,variant,expected", PAPER_COUNTS)
def test_parameter_counts_match_the_authors(preset_name, variant, expected):
    cfg = PRESETS[preset_name]
    cfg = cfg.replace(model=ModelConfig(variant=variant))
    # BN running statistics are buffers, not parameters.
    assert sum(p.numel() for p in OccupancyNet(cfg).parameters()) == expected


@pytest.mark.parametrize("variant", ["static", "dynamic", "residual"])
def test_output_shape_and_non_negative_density(variant):
    cfg = tiny_config(variant=variant, half_width=6.2)  # 31 voxels, not a multiple of 4:
    # exercises pad/crop
    z, y, x = cfg.grid.shape_zyx
    model = OccupancyNet(cfg)
    occ = (torch.rand(2, 3, z, y, x) < 0.1).float()
    sigma = model(occ)
    assert sigma.shape == (2, 2, z, y, x)
    assert (sigma >= 0).all()
    if variant == "static":
        assert torch.equal(sigma[:, 0], sigma[:, 1])
    sigma.sum().backward()
    assert all(p.grad is not None for p in model.parameters())


def test_wrong_input_shape_names_the_dimensions():
    model = OccupancyNet(tiny_config(half_width=6.4))
    with pytest.raises(ValueError, match="has 2 slices, Z=4; the model expects T_in=3, Z=5"):
        model(torch.zeros(1, 2, 4, 32, 32))


def test_free_space_input_is_one_more_slice_of_z_channels():
    config = tiny_config(half_width=6.4)
    with_free = config.replace(model=replace(config.model, free_space_input=True))
    plain, free = OccupancyNet(config), OccupancyNet(with_free)
    z = config.grid.shape_zyx[0]
    assert free.skip.in_channels == plain.skip.in_channels + z
    assert free(torch.zeros(1, 4, z, 32, 32)).shape == (1, 2, z, 32, 32)
    with pytest.raises(ValueError, match="expects T_in=3 \\+ 1 free-space slice"):
        free(torch.zeros(1, 3, z, 32, 32))
    with pytest.raises(ConfigError, match="model.free_space_input = 'yes' must be true or false"):
        replace(config.model, free_space_input="yes")


def test_cpu_presets_use_1x1_skip_and_head_the_paper_presets_3x3():
    for name, config in PRESETS.items():
        net = OccupancyNet(config)
        kernel = 1 if name.startswith("cpu-") else 3
        assert net.skip.kernel_size == net.decoder[-1].kernel_size == (kernel, kernel), name
    # A 1x1 skip and head keep the output size and still learn from every input voxel.
    config = tiny_config(half_width=6.2)
    config = config.replace(model=replace(config.model, skip_kernel=1, head_kernel=1))
    net = OccupancyNet(config)
    z, y, x = config.grid.shape_zyx
    sigma = net((torch.rand(1, 3, z, y, x) < 0.1).float())
    assert sigma.shape == (1, 2, z, y, x)
    sigma.sum().backward()
    assert net.skip.weight.grad.abs().sum() > 0


def test_folding_batchnorm_keeps_the_output():
    torch.manual_seed(0)
    model = OccupancyNet(tiny_config(variant="residual", half_width=6.4))
    for m in model.modules():  # non-trivial BN statistics
        if isinstance(m, torch.nn.BatchNorm2d):
            m.running_mean.uniform_(-0.5, 0.5)
            m.running_var.uniform_(0.5, 2.0)
            m.weight.data.uniform_(0.5, 2.0)
            m.bias.data.uniform_(-0.5, 0.5)
    model.eval()
    fused = fuse_for_inference(model)
    assert not any(isinstance(m, torch.nn.BatchNorm2d) for m in fused.modules())
    occ = (torch.rand(1, 3, *model.shape_zyx) < 0.1).float()
    with torch.no_grad():
        torch.testing.assert_close(fused(occ), model(occ), rtol=1e-4, atol=1e-5)


def test_static_variant_trains_through_a_shared_grid():
    config = training_config(variant="static")
    batch = collate_samples(synthetic_samples(1, config), config, "cpu")
    model = OccupancyNet(config)
    loss, result = forward_loss(model, batch, config, "absrel", torch.device("cpu"))
    loss.backward()
    assert result.valid.any() and float(loss.detach()) > 0
    assert model.skip.weight.grad.abs().sum() > 0
