"""Free space of the newest sweep and carving it out of a density, by hand and end to end."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import torch

from helpers import configs
from occ_forecast_ros.config import GridConfig
from occ_forecast_ros.core.batch import collate_samples, network_input
from occ_forecast_ros.core.free_space import carve, check_free_space, seen_by_newest_sweep
from occ_forecast_ros.evaluation.predictors import ModelPredictor
from occ_forecast_ros.io.frames import Sample
from occ_forecast_ros.learning.model import OccupancyNet

# 4 voxels of 1 m along x, one along y and z: [0, 4) x [0, 1) x [0, 1).
ROW = GridConfig((0.0, 4.0), (0.0, 1.0), (0.0, 1.0), 1.0)


def sample_with(newest: list[tuple[float, float, float]], older=(), origin=(0.5, 0.5, 0.5),
                outputs=((3.5, 0.5, 0.5),)) -> Sample:
    """Return a 2-in / 1-out sample: ``older`` returns at time index 0, ``newest`` at 1."""
    pts = [(*p, 0) for p in older] + [(*p, 1) for p in newest]
    o = np.array([origin, origin], np.float32)
    out = np.array([(*p, 0) for p in outputs], np.float32)
    return Sample(stamp_ns=1, input_points=np.array(pts, np.float32).reshape(-1, 4),
                  input_origins=o, output_points=out, output_origins=o[:1],
                  T_ref_output=np.eye(4)[None], T_world_ref=np.eye(4),
                  input_stamps_ns=np.array([0, 1]), output_stamps_ns=np.array([2]))


def test_a_ray_frees_the_voxels_it_crosses_and_its_return_keeps_its_own():
    seen = seen_by_newest_sweep(sample_with([(3.5, 0.5, 0.5)]), ROW)
    assert seen.free[0, 0].tolist() == [True, True, True, False]
    assert seen.hit[0, 0].tolist() == [False, False, False, True]
    assert seen.carvable[0, 0].tolist() == [True, True, True, False]
    assert seen.observed_columns[0].tolist() == [True, True, True, True]


def test_only_the_newest_sweep_counts():
    # The older sweep saw the far voxel free and hit the second one; the newest saw
    # nothing beyond its return in voxel 1.
    seen = seen_by_newest_sweep(sample_with([(1.5, 0.5, 0.5)], older=[(3.5, 0.5, 0.5)]), ROW)
    assert seen.carvable[0, 0].tolist() == [True, False, False, False]
    assert seen.observed_columns[0].tolist() == [True, True, False, False]


def test_a_voxel_with_a_return_is_never_carved_even_when_crossed_or_thinned_out():
    # Ray A ends in voxel 1; ray B crosses voxel 1 on its way to voxel 3.
    newest = [(1.5, 0.5, 0.5), (3.5, 0.5, 0.5)]
    seen = seen_by_newest_sweep(sample_with(newest), ROW)
    assert seen.carvable[0, 0].tolist() == [True, False, True, False]
    # Tracing one ray only (the first): the untraced return still keeps its voxel.
    thinned = seen_by_newest_sweep(sample_with(newest), ROW, max_rays=1)
    assert thinned.hit[0, 0].tolist() == [False, True, False, True]
    assert not thinned.carvable[0, 0, 3]


def test_a_return_above_the_grid_marks_its_column_not_a_voxel():
    seen = seen_by_newest_sweep(sample_with([(2.5, 0.5, 5.0)]), ROW)
    assert not seen.hit.any()
    assert seen.observed_columns[0, 2]


def test_an_empty_sweep_sees_nothing():
    seen = seen_by_newest_sweep(sample_with([], older=[(3.5, 0.5, 0.5)]), ROW)
    assert not seen.free.any() and not seen.hit.any() and not seen.observed_columns.any()


def test_carve_zeroes_every_future_time_and_leaves_the_input():
    sigma = torch.full((1, 3, 1, 1, 4), 2.0)
    mask = np.array([[[True, False, True, False]]])
    out = carve(sigma, mask)
    assert out[0, :, 0, 0].tolist() == [[0.0, 2.0, 0.0, 2.0]] * 3
    assert sigma.eq(2.0).all()
    batch = carve(torch.ones(2, 1, 1, 1, 4), np.stack([mask, ~mask]))
    assert batch[:, 0, 0, 0].tolist() == [[0, 1, 0, 1], [1, 0, 1, 0]]


def test_bad_mode_names_the_choices():
    assert check_free_space("keep") == "keep"
    with pytest.raises(ValueError, match="free_space = 'cut' is not one of carve, keep"):
        check_free_space("cut")


class PhantomAndWall(torch.nn.Module):
    """A stand-in network: a phantom at 2-3 m and a real wall at 6-7 m, every future time."""

    def __init__(self, config):
        super().__init__()
        z, y, x = config.grid.shape_zyx
        sigma = torch.zeros(1, config.horizon.n_output, z, y, x)
        ix = ((np.array([2.0, 6.0]) - config.grid.x_range[0]) / config.grid.voxel_size).astype(int)
        sigma[..., ix[0]:ix[0] + 2] = 50.0
        sigma[..., ix[1]:ix[1] + 2] = 50.0
        self.register_buffer("sigma", sigma)

    def forward(self, occupancy):
        return self.sigma.expand(occupancy.shape[0], -1, -1, -1, -1)


def test_the_model_predictor_carves_a_phantom_the_newest_sweep_saw_through():
    config = configs.tiny_config(half_width=8.0, z_range=(-1.0, 1.0), voxel_size=0.5,
                                 n_in=2, n_out=1)
    # The newest sweep saw the wall at 6.2 m straight ahead, through the phantom.
    s = sample_with([(6.2, 0.1, 0.1)], older=[(6.2, 0.1, 0.1)], origin=(0.0, 0.1, 0.1),
                    outputs=((6.2, 0.1, 0.1), (6.2, -0.9, 0.1)))
    net = PhantomAndWall(config)
    kept = ModelPredictor(net, config, free_space="keep").predict(s).depth
    carved = ModelPredictor(net, config, free_space="carve").predict(s).depth
    assert kept[0] == pytest.approx(2.0, abs=0.02)   # stopped by the phantom
    assert carved[0] == pytest.approx(6.0, abs=0.02)  # the phantom is gone: the wall's face
    # A ray through a column the sweep did not see keeps the network's phantom.
    assert carved[1] == pytest.approx(2.03, abs=0.02)
    with pytest.raises(ValueError, match="free_space"):
        ModelPredictor(net, config, free_space="cut")


def test_network_input_appends_the_newest_sweeps_free_space_when_asked():
    config = configs.tiny_config(half_width=8.0, z_range=(-1.0, 1.0), voxel_size=0.5,
                                 n_in=2, n_out=1)
    with_free = config.replace(model=replace(config.model, free_space_input=True))
    s = sample_with([(6.2, 0.1, 0.1)], older=[(-3.0, 0.1, 0.1)], origin=(0.0, 0.1, 0.1))
    plain = network_input([s], config)
    both = network_input([s], with_free)
    assert plain.shape == (1, 2) + config.grid.shape_zyx
    assert both.shape == (1, 3) + config.grid.shape_zyx
    torch.testing.assert_close(both[:, :2], plain)
    seen = seen_by_newest_sweep(s, config.grid)
    np.testing.assert_array_equal(both[0, 2].numpy(), seen.free.astype(np.float32))
    assert both[0, 2].sum() == 12  # the 12 voxels from 0 to 6 m; the older sweep adds none
    # The batch, the network and the evaluation's predictor take the extra slice.
    net = OccupancyNet(with_free).eval()
    batch = collate_samples([s, s], with_free)
    assert net(batch.occupancy).shape == (2, 1) + config.grid.shape_zyx
    assert np.isfinite(ModelPredictor(net, with_free).predict(s).depth).all()
