"""Aggregation ray-tracing baseline: a hand-built wall, and real KITTI scans."""
from __future__ import annotations

import numpy as np
import pytest

from occ_forecast_ros.baseline import aggregate_occupancy, ray_tracing_depths, ray_tracing_points
from occ_forecast_ros.config import Config, GridConfig, HorizonConfig
from occ_forecast_ros.frames import Frame, Sample
from occ_forecast_ros.metrics import MetricAccumulator, near_field_errors

GRID = GridConfig((-16.0, 16.0), (-16.0, 16.0), (-2.4, 2.4), 0.2)
WALL_X = 10.1  # the middle of the voxel column [10.0, 10.2)


def wall_sample(rng: np.random.Generator, n_rays: int = 2000) -> Sample:
    """Two past frames see a wall at x = 10.1 m (y, z in [-5, 5] x [-1, 1]); three future
    sensor origins move forward along x and look at the same wall."""
    ys, zs = np.meshgrid(np.arange(-5.0, 5.0, 0.05), np.arange(-1.0, 1.0, 0.05))
    wall = np.stack([np.full(ys.size, WALL_X), ys.ravel(), zs.ravel()], 1)
    inputs = np.concatenate([np.c_[wall[::2], np.zeros(len(wall[::2]))],
                             np.c_[wall[1::2], np.ones(len(wall[1::2]))]]).astype(np.float32)
    future_origins = np.array([[0.5, 0, 0], [1.0, 0, 0], [1.5, 0, 0]], np.float32)
    t = rng.integers(0, 3, n_rays)
    ends = np.stack([np.full(n_rays, WALL_X), rng.uniform(-4, 4, n_rays), rng.uniform(-0.8, 0.8, n_rays)], 1)
    outputs = np.c_[ends, t].astype(np.float32)
    T_out = np.tile(np.eye(4), (3, 1, 1))
    T_out[:, :3, 3] = future_origins
    return Sample(stamp_ns=0, input_points=inputs, input_origins=np.zeros((2, 3), np.float32),
                  output_points=outputs, output_origins=future_origins, T_ref_output=T_out,
                  T_world_ref=np.eye(4), input_stamps_ns=np.array([-100, 0]),
                  output_stamps_ns=np.array([100, 200, 300]))


def test_aggregate_occupancy_merges_all_input_times():
    sample = wall_sample(np.random.default_rng(0))
    occ = aggregate_occupancy(sample, GRID)
    assert tuple(occ.shape) == (1, 1) + GRID.shape_zyx
    ix = int((WALL_X - GRID.x_range[0]) / GRID.voxel_size)
    column = occ[0, 0, :, :, ix]
    # Both input frames (every other wall point each) fill the wall's whole extent.
    iy = slice(int((-5 - GRID.y_range[0]) / 0.2), int((5 - GRID.y_range[0]) / 0.2))
    iz = slice(int((-1 - GRID.z_range[0]) / 0.2), int((1 - GRID.z_range[0]) / 0.2))
    assert bool((column[iz, iy] == 1).all())
    assert float(occ.sum()) == float(column.sum())  # nothing anywhere else


def test_wall_depths_within_a_voxel():
    sample = wall_sample(np.random.default_rng(1))
    depth, valid = ray_tracing_depths(sample, GRID)
    origins, ends, _ = sample.output_rays()
    true = np.linalg.norm(ends - origins, axis=1)
    d = (ends - origins) / true[:, None]
    assert valid.all()
    # The renderer places a ray's stop where it leaves the stopping voxel (d_i of the
    # DESIGN's renderer): the ray enters the opaque wall column [10.0, 10.2) at x = 10.0
    # and leaves its first voxel there through the far face x = 10.2 or a side face.
    near = true * (10.0 - origins[:, 0]) / (WALL_X - origins[:, 0])
    far = true * (10.2 - origins[:, 0]) / (WALL_X - origins[:, 0])
    assert (depth >= near - 2e-3).all() and (depth <= far + 2e-3).all()
    assert np.mean(np.abs(depth - far) < 2e-3) > 0.5  # mostly through the far face
    # So within a voxel, along the ray, of the real return.
    assert (np.abs(depth - true) <= GRID.voxel_size / np.abs(d[:, 0]) + 2e-3).all()
    pts = ray_tracing_points(sample, GRID)
    assert ((pts[:, 0] > 10.0 - 2e-3) & (pts[:, 0] < 10.2 + 2e-3)).all()


def test_escaping_rays_get_the_boundary_depth():
    sample = wall_sample(np.random.default_rng(2), n_rays=10)
    # Turn every real return around: the rays look backwards, where nothing was seen.
    origins, ends, _ = sample.output_rays()
    back = origins - (ends - origins) * 0.1
    sample.output_points[:, :3] = back
    depth, valid = ray_tracing_depths(sample, GRID)
    assert valid.all()
    # Exit distance along each ray: the first box face it crosses.
    d = (back - origins) / np.linalg.norm(back - origins, axis=1, keepdims=True)
    lower, upper = np.array(GRID.lower), np.array(GRID.upper)
    with np.errstate(divide="ignore"):
        t_face = np.where(d > 0, (upper - origins) / d, (lower - origins) / d)
    np.testing.assert_allclose(depth, t_face.min(axis=1), rtol=1e-5)


def test_rays_outside_the_grid_are_invalid():
    sample = wall_sample(np.random.default_rng(3), n_rays=4)
    sample.output_origins[:] = [100.0, 0, 0]  # far outside, looking away from the grid
    sample.output_points[:, :3] = [[120.0, 0, 0]] * 4
    depth, valid = ray_tracing_depths(sample, GRID)
    assert not valid.any() and np.isnan(depth).all()
    empty = wall_sample(np.random.default_rng(3), n_rays=0)
    depth, valid = ray_tracing_depths(empty, GRID)
    assert depth.shape == (0,) and valid.shape == (0,)


@pytest.fixture(scope="module")
def kitti_sample(kitti_dir):
    """Scans 0-2 as input and 3-5 as the future, through the project's sample builder."""
    from occ_forecast_ros.convert.kitti import (lidar_poses, read_calib_tr, read_poses,
                                                read_scan, read_times)
    from occ_forecast_ros.samples import make_sample

    poses = lidar_poses(read_poses(kitti_dir / "poses.txt")[:6], read_calib_tr(kitti_dir / "calib.txt"))
    times = read_times(kitti_dir / "times.txt")[:6]
    frames = [Frame(stamp_ns=int(round(times[i] * 1e9)),
                    points=read_scan(kitti_dir / "velodyne" / f"{i:06d}.bin")[:, :3].copy(),
                    T_world_sensor=poses[i]) for i in range(6)]
    grid = GridConfig((-40.0, 40.0), (-40.0, 40.0), (-3.0, 3.4), 0.2)
    config = Config(grid=grid, horizon=HorizonConfig(3, 3, 0.1, 0.1, 0.03))
    return make_sample(frames[:3], frames[3:], config), config


def test_kitti_next_scans_are_sane(kitti_sample):
    sample, config = kitti_sample
    grid = config.grid
    depth, valid = ray_tracing_depths(sample, grid)
    origins, ends, t = sample.output_rays()
    pred = ray_tracing_points(sample, grid)
    l1, absrel, nf_valid = near_field_errors(origins, ends, pred, grid)
    assert nf_valid.mean() > 0.9
    mean_l1 = float(np.nanmean(l1))
    mean_absrel = float(np.nanmean(absrel))
    # Measured: near-field L1 1.34 m (1.13 / 1.30 / 1.59 at 0.1 / 0.2 / 0.3 s), AbsRel
    # 10.9 %, median L1 0.30 m. The mean is dominated by grazing ground rays that enter
    # the 0.2 m ground layer metres before their return, and by the sequence's
    # approximate poses (about 0.15 m of drift per scan).
    assert mean_l1 < 2.0, mean_l1
    assert mean_absrel < 0.15, mean_absrel
    # Most future returns are met within half a metre by the aggregated past.
    assert np.nanmedian(l1) < 0.5
    acc = MetricAccumulator(config.horizon.output_times_s)
    acc.add_sample(t, origins, ends, pred, grid)
    s = acc.summary()
    assert list(s) == ["0.1", "0.2", "0.3", "mean"]
    assert s["mean"]["l1"] == pytest.approx(np.mean([s[k]["l1"] for k in ("0.1", "0.2", "0.3")]))
    for key in ("0.1", "0.2", "0.3"):
        assert s[key]["samples"] == 1 and s[key]["samples_near_field"] == 1
        assert 0 < s[key]["chamfer_near_field"] < 5.0 and 0 < s[key]["chamfer"] < 50.0
