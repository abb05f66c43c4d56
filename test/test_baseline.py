"""The two ray-tracing baselines: hand-built cases, a brute-force reference, real KITTI scans."""
from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from occ_forecast_ros.evaluation.baseline import (EARLY_STOP_EPS, aggregate_occupancy,
                                                  nearest_angle_depths, voxel_ray_tracing_depths)
from occ_forecast_ros.cli import main as cli_main
from occ_forecast_ros.config import PRESETS, Config, GridConfig, HorizonConfig
from occ_forecast_ros.convert.kitti import (convert_kitti, lidar_poses, read_calib_tr, read_poses,
                                            read_scan, read_times)
from occ_forecast_ros.io.frames import Frame, Sample
from occ_forecast_ros.evaluation.accumulator import MetricAccumulator
from occ_forecast_ros.evaluation.metrics import near_field_errors
from occ_forecast_ros.core.rays import points_along_rays
from occ_forecast_ros.core.render import OCCUPIED_SIGMA, render
from occ_forecast_ros.core.render.reference import render_reference
from occ_forecast_ros.core.samples import make_sample

GRID = GridConfig((-16.0, 16.0), (-16.0, 16.0), (-2.4, 2.4), 0.2)
WALL_X = 10.1  # the middle of the voxel column [10.0, 10.2)


def wall_sample(rng: np.random.Generator, n_rays: int = 2000) -> Sample:
    """
    Two past frames see a wall at x = 10.1 m (y, z in [-5, 5] x [-1, 1]).

    Three future sensor origins move forward along x and look at the same wall.
    """
    ys, zs = np.meshgrid(np.arange(-5.0, 5.0, 0.05), np.arange(-1.0, 1.0, 0.05))
    wall = np.stack([np.full(ys.size, WALL_X), ys.ravel(), zs.ravel()], 1)
    inputs = np.concatenate([np.c_[wall[::2], np.zeros(len(wall[::2]))],
                             np.c_[wall[1::2], np.ones(len(wall[1::2]))]]).astype(np.float32)
    future_origins = np.array([[0.5, 0, 0], [1.0, 0, 0], [1.5, 0, 0]], np.float32)
    t = rng.integers(0, 3, n_rays)
    ends = np.stack([np.full(n_rays, WALL_X), rng.uniform(-4, 4, n_rays),
                     rng.uniform(-0.8, 0.8, n_rays)], 1)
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
    depth = voxel_ray_tracing_depths(sample, GRID)
    assert depth.dtype == np.float64
    origins, ends, _ = sample.output_rays()
    true = np.linalg.norm(ends - origins, axis=1)
    d = (ends - origins) / true[:, None]
    assert np.isfinite(depth).all()
    # The renderer places a ray's stop where it leaves the stopping voxel (d_i of the
    # DESIGN's renderer): the ray enters the opaque wall column [10.0, 10.2) at x = 10.0
    # and leaves its first voxel there through the far face x = 10.2 or a side face.
    near = true * (10.0 - origins[:, 0]) / (WALL_X - origins[:, 0])
    far = true * (10.2 - origins[:, 0]) / (WALL_X - origins[:, 0])
    assert (depth >= near - 2e-3).all() and (depth <= far + 2e-3).all()
    assert np.mean(np.abs(depth - far) < 2e-3) > 0.5  # mostly through the far face
    # So within a voxel, along the ray, of the real return.
    assert (np.abs(depth - true) <= GRID.voxel_size / np.abs(d[:, 0]) + 2e-3).all()
    pts = points_along_rays(origins, ends, depth)
    assert ((pts[:, 0] > 10.0 - 2e-3) & (pts[:, 0] < 10.2 + 2e-3)).all()


def test_escaping_rays_get_the_boundary_depth():
    sample = wall_sample(np.random.default_rng(2), n_rays=10)
    # Turn every real return around: the rays look backwards, where nothing was seen.
    origins, ends, _ = sample.output_rays()
    back = origins - (ends - origins) * 0.1
    sample.output_points[:, :3] = back
    depth = voxel_ray_tracing_depths(sample, GRID)
    assert np.isfinite(depth).all()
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
    assert np.isnan(voxel_ray_tracing_depths(sample, GRID)).all()
    empty = wall_sample(np.random.default_rng(3), n_rays=0)
    assert voxel_ray_tracing_depths(empty, GRID).shape == (0,)
    assert nearest_angle_depths(empty).shape == (0,)


@pytest.fixture(scope="module")
def kitti_sample(kitti_dir):
    """
    Build a sample: scans 0-2 as input and 3-5 as the future.

    Built through the project's sample builder.
    """
    poses = lidar_poses(read_poses(kitti_dir / "poses.txt")[:6],
                        read_calib_tr(kitti_dir / "calib.txt"))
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
    origins, ends, t = sample.output_rays()
    pred = points_along_rays(origins, ends, voxel_ray_tracing_depths(sample, grid))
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
    acc = MetricAccumulator(config.horizon.output_times_s, protocol="pooled")
    acc.add_sample(t, origins, ends, pred, grid)
    s = acc.summary()
    assert list(s) == ["0.1", "0.2", "0.3", "mean"]
    assert s["mean"]["l1"] == pytest.approx(np.mean([s[k]["l1"] for k in ("0.1", "0.2", "0.3")]))
    for key in ("0.1", "0.2", "0.3"):
        assert s[key]["samples"] == 1 and s[key]["samples_near_field"] == 1
        assert 0 < s[key]["chamfer_near_field"] < 5.0 and 0 < s[key]["chamfer"] < 50.0


# --- the paper's nearest-angle baseline ----------------------------------------------

def angle_sample(past: np.ndarray, future_origin, ends: np.ndarray) -> Sample:
    """One past frame of points ``past`` (from the origin) and one future frame."""
    origin = np.asarray(future_origin, np.float32)[None]
    T_out = np.eye(4)[None].copy()
    T_out[0, :3, 3] = origin[0]
    return Sample(stamp_ns=0, input_points=np.c_[past, np.zeros(len(past))].astype(np.float32),
                  input_origins=np.zeros((1, 3), np.float32),
                  output_points=np.c_[ends, np.zeros(len(ends))].astype(np.float32),
                  output_origins=origin, T_ref_output=T_out, T_world_ref=np.eye(4),
                  input_stamps_ns=np.array([0]), output_stamps_ns=np.array([100]))


def test_nearest_angle_hand_computed():
    # Past returns, seen from the future origin (1, 0, 0): (10, 0, 0) straight ahead at
    # 9 m; (0, 10, 0) at atan(1/10) = 5.7 deg from +y, sqrt(101) m; (5, 5, 0) at 38.7 deg
    # from +y; (200, 0.5, 0): far outside any grid, 0.14 deg from +x; and a point 5 mm
    # from the origin, which carries no direction and must be ignored.
    past = np.array([[10.0, 0, 0], [0, 10, 0], [5, 5, 0], [200, 0.5, 0], [1.003, 0.004, 0]])
    ends = np.array([[30.0, 0.075, 0.0],   # 0.148 deg left of +x: (200, 0.5, 0), 0.004 off
                     [21.0, 0.0, -1.5],    # 4.3 deg below +x: (10, 0, 0) at 4.3 deg wins
                     [1.0, 7.0, 0.0],      # +y: (0, 10, 0)
                     [1.0, 0.0, 0.0]])     # zero length: no prediction
    depth = nearest_angle_depths(angle_sample(past, [1.0, 0, 0], ends))
    np.testing.assert_allclose(depth[:3], [np.hypot(199.0, 0.5), 9.0, np.sqrt(101.0)], rtol=1e-6)
    assert np.isnan(depth[3])
    # Without any past return there is nothing to choose from.
    assert np.isnan(nearest_angle_depths(angle_sample(np.zeros((0, 3)), [1.0, 0, 0], ends))).all()


def test_nearest_angle_matches_brute_force():
    rng = np.random.default_rng(7)
    past = rng.normal(0, 15, (3000, 3))
    origin = np.array([2.0, -1.0, 0.5])
    ends = origin + rng.normal(0, 10, (500, 3))
    depth = nearest_angle_depths(angle_sample(past, origin, ends))
    # Brute force: the largest cosine between each query direction and every past one.
    p = past.astype(np.float32).astype(np.float64) - origin.astype(np.float32)
    q = ends.astype(np.float32).astype(np.float64) - origin.astype(np.float32)
    cos = ((q / np.linalg.norm(q, axis=1, keepdims=True))
           @ (p / np.linalg.norm(p, axis=1, keepdims=True)).T)
    np.testing.assert_allclose(depth, np.linalg.norm(p, axis=1)[cos.argmax(axis=1)], rtol=1e-9)


def test_paper_and_voxel_baselines_on_the_kitti_sample(kitti_dir, tmp_path, capsys):
    """
    `occ-forecast evaluate --baseline-only` on scans 0-5 converted to a bag.

    3 in / 3 out at 0.1 s, the paper grid, paper protocol: the paper's baseline at
    0.89 m / 6.6 %, the voxel one at 1.69 m / 13.4 %.
    """
    bag = tmp_path / "kitti.mcap"
    convert_kitti(kitti_dir, bag, progress=False)
    cfg = tmp_path / "kitti-3-3.yaml"
    Config(name="kitti-3-3", horizon=HorizonConfig(3, 3, 0.1, 0.1, 0.03)).save_yaml(cfg)
    assert Config().grid == PRESETS["kitti-1s"].grid  # the default grid is the paper's
    out = tmp_path / "eval"
    assert cli_main(["evaluate", "--baseline-only", "--config", str(cfg), "--out", str(out),
                     "--plots", "0", "--no-progress", str(bag)]) == 0
    printed = capsys.readouterr().out
    assert "| mean | 0.89 | 1.69 | 6.58 | 13.44 |" in printed, printed
    report = json.loads((out / "metrics.json").read_text())
    paper = report["ray_tracing"]["mean"]
    voxel = report["voxel_ray_tracing"]["mean"]
    assert report["samples"] == 1 and paper["frames"] == 3 and paper["rays_total"] > 300_000
    assert 0.85 < paper["l1"] < 0.93 and 0.062 < paper["absrel"] < 0.07, paper
    assert 1.64 < voxel["l1"] < 1.74 and 0.13 < voxel["absrel"] < 0.14, voxel
    # The voxel grid lets rays through sparse clouds to the boundary; the paper's never
    # leaves the data: 0.15 % of its points are outside the volume, 2.9 % of the voxel's.
    assert paper["escaped"] < 0.005 < 0.02 < voxel["escaped"]


# --- opaque grids in both precisions -------------------------------------------------

def test_opaque_grid_grazing_rays_float64_matches_the_reference():
    """
    An opaque ground layer with holes and sparse posts, rays grazing it at 0.5-4 deg.

    float64 (the voxel baseline's precision) agrees with the float64 reference within the
    early-stop bound on every ray; float32 picks a neighbouring voxel on a few rays.
    """
    grid = GridConfig((-20.0, 20.0), (-20.0, 20.0), (-2.0, 2.0), 0.2)
    nz, ny, nx = grid.shape_zyx
    rng = np.random.default_rng(0)
    occ = np.zeros(grid.shape_zyx)
    occ[4] = rng.random((ny, nx)) < 0.3
    occ[5:, rng.random((ny, nx)) < 0.01] = 1
    n = 20000
    o = rng.normal(0, 0.3, (n, 3))
    az, el = rng.uniform(-np.pi, np.pi, n), -np.deg2rad(rng.uniform(0.5, 4, n))
    e = o + 30 * np.stack([np.cos(az) * np.cos(el), np.sin(az) * np.cos(el), np.sin(el)], 1)
    args = (torch.zeros(1, n, dtype=torch.int64), torch.ones(1, n, dtype=torch.bool), grid)
    sigma = torch.tensor(occ * OCCUPIED_SIGMA)[None, None]
    ref = render_reference(sigma, torch.tensor(o)[None], torch.tensor(e)[None], *args)["depth"][0]
    depth = {}
    for dt in (torch.float32, torch.float64):
        depth[dt] = render(sigma.to(dt), torch.tensor(o, dtype=dt)[None],
                           torch.tensor(e, dtype=dt)[None], *args,
                           early_stop_eps=EARLY_STOP_EPS).depth[0].double()
    err64 = (depth[torch.float64] - ref).abs()
    assert float(err64.max()) < EARLY_STOP_EPS * 40.0  # measured 1.2e-4 m
    err32 = (depth[torch.float32] - ref).abs()
    # Measured: 3 of 20,000 rays off by more than 1 cm, the worst by 0.70 m.
    assert int((err32 > 0.01).sum()) < 20 and float(err32.max()) < 5.0
