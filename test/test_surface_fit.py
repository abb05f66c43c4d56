"""Range-image surface fit: analytic surfaces and a real KITTI scan as its own prediction."""
from __future__ import annotations

import math
import time

import numpy as np
import pytest

from occ_forecast_ros.config import GridConfig
from occ_forecast_ros.evaluation.accumulator import MetricAccumulator
from occ_forecast_ros.core.rays import points_along_rays
from occ_forecast_ros.evaluation.surface_fit import default_resolution, depths_from_points


def random_directions(rng, n, el_low_deg, el_high_deg):
    az = rng.uniform(-np.pi, np.pi, n)
    el = np.radians(rng.uniform(el_low_deg, el_high_deg, n))
    return np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=1)


def test_sphere_around_origin():
    rng = np.random.default_rng(0)
    origin = np.array([3.0, -2.0, 1.0])
    radius = 20.0
    points = origin + radius * random_directions(rng, 60000, -25, 5)
    queries = random_directions(rng, 30000, -24, 4)
    nearest = depths_from_points(points, origin, queries, method="nearest")
    np.testing.assert_allclose(nearest, radius, rtol=1e-12)
    mesh = depths_from_points(points, origin, queries)
    assert np.isfinite(mesh).all()
    # Flat triangles under a sphere: the chord error of a ~0.3 degree pixel is a few mm.
    assert np.abs(mesh - radius).max() < 0.01


def test_ground_plane_is_reproduced():
    rng = np.random.default_rng(1)
    origin = np.array([1.0, 2.0, 0.0])
    height = 1.7
    d = random_directions(rng, 60000, -25, -3)
    points = origin + d * (height / -d[:, 2])[:, None]
    queries = random_directions(rng, 30000, -24, -4)
    truth = height / -queries[:, 2]
    depth = depths_from_points(points, origin, queries)
    assert np.isfinite(depth).all()
    rel = np.abs(depth - truth) / truth
    # Rays meeting a triangle (or its plane) are exact (measured: 96 % of the rays for
    # these random, Poisson-spaced points); the rest, whose neighbourhood has no usable
    # triangle, take a neighbouring pixel's range, off by about a pixel of slope.
    assert np.mean(rel < 1e-6) > 0.95
    assert rel.max() < 0.2


def test_no_support_is_nan():
    rng = np.random.default_rng(2)
    points = 10.0 * random_directions(rng, 5000, -20, -10)
    queries = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.3], [0.0, 0.0, 0.0], [np.nan, 0.0, 0.0]])
    depth = depths_from_points(points, np.zeros(3), queries)
    assert np.isnan(depth).all()
    assert np.isnan(depths_from_points(np.zeros((0, 3)), np.zeros(3), queries[:2])).all()
    with pytest.raises(ValueError, match="method"):
        depths_from_points(points, np.zeros(3), queries, method="cubic")


def test_nearest_surface_wins_and_edges_are_not_bridged():
    # Background wall at x = 20, foreground wall at x = 5 covering y > 0 only.
    ys, zs = np.meshgrid(np.linspace(-10, 10, 400), np.linspace(-3, 3, 120))
    back = np.stack([np.full(ys.size, 20.0), ys.ravel() * 2, zs.ravel() * 2], 1)
    front = np.stack([np.full(ys.size, 5.0), np.abs(ys.ravel()) / 2, zs.ravel() / 2], 1)
    points = np.concatenate([back, front])
    rng = np.random.default_rng(3)
    az = np.radians(rng.uniform(-10, 10, 4000))
    el = np.radians(rng.uniform(-5, 5, 4000))
    queries = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], 1)
    depth = depths_from_points(points, np.zeros(3), queries, resolution=math.radians(0.3))
    along_x = depth * queries[:, 0]  # x coordinate of the fitted point
    on_front = np.abs(along_x - 5.0) < 0.05
    on_back = np.abs(along_x - 20.0) < 0.05
    assert (on_front | on_back).all(), "a fitted depth lies between the two walls"
    # Away from the edge (|azimuth| > 1 degree) every ray sees the right wall.
    clear = np.abs(np.degrees(az)) > 1.0
    assert on_front[clear & (az > 0)].all() and on_back[clear & (az < 0)].all()


def test_default_resolution():
    rng = np.random.default_rng(4)
    d = random_directions(rng, 100000, -25, 3)
    span = math.radians(28)
    expected = 0.5 * math.sqrt(2 * math.pi * span / 100000)
    assert default_resolution(d) == pytest.approx(expected, rel=0.01)
    assert default_resolution(d, scale=1.0) == pytest.approx(2 * expected, rel=0.01)
    assert default_resolution(d[:10]) == pytest.approx(math.radians(2.0))  # clipped


@pytest.fixture(scope="module")
def kitti_scan(kitti_dir):
    scan = np.fromfile(kitti_dir / "velodyne" / "000000.bin", np.float32).reshape(-1, 4)[:, :3]
    scan = scan.astype(np.float64)
    rng = np.linalg.norm(scan, axis=1)
    keep = rng > 2.0  # a handful of returns off the car body carry no useful direction
    return scan[keep], rng[keep]


def test_kitti_scan_as_its_own_prediction(kitti_scan):
    scan, rng = kitti_scan
    t0 = time.perf_counter()
    depth = depths_from_points(scan, np.zeros(3), scan)
    elapsed = time.perf_counter() - t0
    err = np.abs(depth - rng)
    assert np.isfinite(depth).all()
    # Measured: median 0, 90th percentile 0 (< 1 mm), mean 0.06 m; the mean comes from
    # returns that share a pixel with a nearer one (the z-buffer keeps the nearest).
    assert np.median(err) < 1e-6
    assert np.percentile(err, 90) < 0.01
    assert err.mean() < 0.1
    assert elapsed < 10.0, f"{len(scan)} rays took {elapsed:.1f} s"


def test_kitti_held_out_returns(kitti_scan):
    # Half the returns predict the other half: the realistic case (points != rays).
    scan, rng = kitti_scan
    depth = depths_from_points(scan[::2], np.zeros(3), scan[1::2])
    err = np.abs(depth - rng[1::2])
    assert np.isnan(depth).mean() < 0.001
    # Measured: mean 0.25 m, median 0.012 m, AbsRel 1.2 %.
    assert np.nanmedian(err) < 0.03
    assert np.nanmean(err) < 0.4
    assert np.nanmean(err / rng[1::2]) < 0.02


def test_surface_fit_feeds_the_ray_metrics(kitti_scan):
    # A point-cloud forecast scored on the ray metrics: fitted depth -> P -> accumulator.

    scan, _ = kitti_scan
    origin = np.zeros(3)
    queries = scan[1::2]
    depth = depths_from_points(scan[::2], origin, queries)
    pred = points_along_rays(np.zeros_like(queries), queries, depth)
    acc = MetricAccumulator([0.1])
    grid = GridConfig((-40.0, 40.0), (-40.0, 40.0), (-3.0, 3.4), 0.2)
    acc.add_sample(np.zeros(len(queries), np.int64), np.zeros_like(queries), queries, pred, grid)
    s = acc.summary()["0.1"]
    assert s["rays"] + s["rays_no_prediction"] + s["rays_outside"] == len(queries)
    assert s["l1"] < 0.3 and s["absrel"] < 0.02
    assert s["chamfer_near_field"] < 0.05
