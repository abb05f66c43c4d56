"""Voxelization of time-stamped points into the binary occupancy grid."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from occ_forecast_ros.config import GridConfig
from occ_forecast_ros.core.voxelize import voxelize

GRID = GridConfig((-2.0, 2.0), (-1.0, 1.0), (-0.5, 0.5), 0.5)  # X=8, Y=4, Z=2


def test_points_land_in_floor_index_voxels():
    pts = np.array([[-2.0, -1.0, -0.5, 0],    # lower corner -> (0, 0, 0)
                    [1.99, 0.99, 0.49, 0],    # just inside the upper corner -> (7, 3, 1)
                    [0.25, -0.26, 0.0, 1],    # -> ix 4, iy 1, iz 1 at time 1
                    ], dtype=np.float32)
    occ = voxelize([pts], 2, GRID)
    assert occ.shape == (1, 2, 2, 4, 8) and occ.dtype == torch.float32
    expected = torch.zeros_like(occ)
    expected[0, 0, 0, 0, 0] = 1
    expected[0, 0, 1, 3, 7] = 1
    expected[0, 1, 1, 1, 4] = 1
    assert torch.equal(occ, expected)


def test_points_outside_or_not_finite_are_ignored():
    pts = np.array([[2.0, 0.0, 0.0, 0],       # x == x_max is outside
                    [-2.01, 0.0, 0.0, 0],
                    [0.0, 5.0, 0.0, 0],
                    [0.0, 0.0, -0.6, 0],
                    [1e30, 0.0, 0.0, 0],       # far away: must not overflow the index
                    [np.nan, 0.0, 0.0, 0],
                    [0.1, 0.1, 0.1, 0]], dtype=np.float64)
    occ = voxelize([pts], 1, GRID)
    assert occ.sum() == 1
    assert occ[0, 0, 1, 2, 4] == 1


def test_batches_and_input_types():
    a = torch.tensor([[0.0, 0.0, 0.0, 0.0]])
    b = np.array([[0.0, 0.0, 0.0, 2.0], [0.0, 0.0, 0.0, 2.0]], dtype=np.float32)
    empty = np.zeros((0, 4), np.float32)
    occ = voxelize([a, b, empty], 3, GRID, device="cpu")
    assert occ.shape == (3, 3, 2, 4, 8)
    assert occ[0].sum() == 1 and occ[0, 0, 1, 2, 4] == 1
    assert occ[1].sum() == 1 and occ[1, 2, 1, 2, 4] == 1
    assert occ[2].sum() == 0


def test_extra_slices_stay_zero_after_the_points_slices():
    a = np.array([[0.0, 0.0, 0.0, 1.0]], np.float32)
    b = np.array([[0.0, 0.0, 0.0, 0.0]], np.float32)
    occ = voxelize([a, b], 2, GRID, slices=3)
    assert occ.shape == (2, 3, 2, 4, 8)
    torch.testing.assert_close(occ[:, :2], voxelize([a, b], 2, GRID))
    assert occ[:, 2].sum() == 0
    with pytest.raises(ValueError, match="slices = 1 must be an integer >= n_time 2"):
        voxelize([a], 2, GRID, slices=1)


def test_matches_a_numpy_histogram_on_a_real_scan(kitti_dir):
    scan = np.fromfile(kitti_dir / "velodyne" / "000000.bin", np.float32).reshape(-1, 4)
    grid = GridConfig((-20.0, 20.0), (-20.0, 20.0), (-3.0, 1.0), 0.4)
    pts = np.concatenate([scan[:, :3], np.zeros((len(scan), 1), np.float32)], axis=1)
    occ = voxelize([pts], 1, grid)[0, 0].numpy()
    edges = [np.linspace(lo, hi, n + 1) for (lo, hi), n in
             zip((grid.z_range, grid.y_range, grid.x_range), grid.shape_zyx)]
    hist, _ = np.histogramdd(scan[:, [2, 1, 0]].astype(np.float64), bins=edges)
    # histogramdd closes the last bin on the right; the grid does not (x == x_max is out).
    assert np.array_equal(occ > 0, hist > 0)
    assert 1000 < occ.sum() < len(scan)


@pytest.mark.parametrize("bad_t", [-1, 3, 0.5])
def test_bad_time_index_is_named(bad_t):
    pts = np.array([[0.0, 0.0, 0.0, bad_t]])
    with pytest.raises(ValueError, match=r"points_list\[0\] has time index"):
        voxelize([pts], 3, GRID)


def test_bad_shapes_are_rejected():
    with pytest.raises(ValueError, match=r"points_list\[1\] must be \(M, 4\)"):
        voxelize([np.zeros((1, 4)), np.zeros((5, 3))], 1, GRID)
    with pytest.raises(ValueError, match="n_time"):
        voxelize([np.zeros((1, 4))], 0, GRID)
