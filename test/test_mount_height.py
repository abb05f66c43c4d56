"""
The road under the LiDAR: the ground estimate, the mount rule, a grid that finds the road.

The same simulated drive is written with base_link on the road, 0.5 m above it and at the
LiDAR (an identity mount, as SLAM tools write it), at two LiDAR heights; the level_base
grid must see the same voxels and the baselines score the same on all three. On the real
KITTI drive of ../shared/data the estimate must match KITTI's published 1.73 m mount.
"""
from __future__ import annotations

import json
import logging

import numpy as np
import pytest
import torch

from occ_forecast_ros.cli import main as cli_main
from occ_forecast_ros.config import load_config
from occ_forecast_ros.core.samples import LogFrames, LogOptions, SampleBuilder
from occ_forecast_ros.core.voxelize import voxelize
from occ_forecast_ros.estimation.ground import (SOURCE_ESTIMATE, SOURCE_OVERRIDE, SOURCE_TF,
                                                SOURCE_TF_UNCHECKED, GroundTracker, SensorHeight,
                                                choose_sensor_height, estimate_sensor_height,
                                                fit_ground)
from occ_forecast_ros.evaluation.evaluate import evaluate
from occ_forecast_ros.io.frames import Frame
from occ_forecast_ros.io.scans import read_scan, scan_files
from occ_forecast_ros.io.transforms import make_transform
from occ_forecast_ros.learning.checkpoint import load_checkpoint
from occ_forecast_ros.learning.model import OccupancyNet
from occ_forecast_ros.online.forecaster import Forecaster
from occ_forecast_ros.sim.simulate import simulate

from helpers.checkpoints import SHIPPED_CPU_1S
from helpers.poses import rot_x

KITTI_MOUNT_M = 1.73  # Geiger et al., 2013
PLACEMENTS = (0.0, 0.5, "sensor")  # base_link on the road, 0.5 m above it, at the LiDAR
HEIGHTS = (1.0, 2.5)


def test_rule_keeps_a_base_link_on_the_road_and_replaces_one_that_is_not():
    on_road = SensorHeight(1.78, 10, 10, 0.02)
    kept = choose_sensor_height(1.73, on_road)
    assert (kept.source, kept.height_m) == (SOURCE_TF, 1.73)
    at_lidar = choose_sensor_height(0.0, on_road)
    assert (at_lidar.source, at_lidar.height_m) == (SOURCE_ESTIMATE, 1.78)
    assert "base_link is +1.78 m off the road" in at_lidar.note
    assert "--sensor-height" in at_lidar.note
    # The tolerance is half a CPU-preset layer: 0.2 m.
    assert choose_sensor_height(1.55, on_road).source == SOURCE_ESTIMATE
    assert choose_sensor_height(1.60, on_road).source == SOURCE_TF
    unchecked = choose_sensor_height(0.0, SensorHeight(None, 0, 12))
    assert (unchecked.source, unchecked.height_m) == (SOURCE_TF_UNCHECKED, 0.0)
    forced = choose_sensor_height(0.0, on_road, override_m=2.0)
    assert (forced.source, forced.height_m) == (SOURCE_OVERRIDE, 2.0)
    assert json.loads(json.dumps(forced.as_dict()))["height_m"] == 2.0


def _plane(height: float, slope_deg: float = 0.0, n: int = 30000, seed: int = 0):
    """Return points on a road plane `height` below a level LiDAR, rising slope_deg along x."""
    rng = np.random.default_rng(seed)
    r = rng.uniform(3.0, 25.0, n)
    a = rng.uniform(-np.pi, np.pi, n)
    x, y = r * np.cos(a), r * np.sin(a)
    z = -height + np.tan(np.radians(slope_deg)) * x + rng.normal(0, 0.02, n)
    return np.stack([x, y, z], axis=1)


def test_fit_resists_cars_walls_curbs_and_follows_slopes():
    road = _plane(1.8)
    rng = np.random.default_rng(1)
    # Parked cars along both sides (lowest returns 0.3 m up), a wall, a curb 0.15 m high.
    cars = np.concatenate([np.stack([rng.uniform(-20, 20, 4000), np.full(4000, s * 4.0),
                                     rng.uniform(-1.5, -0.3, 4000)], 1) for s in (-1, 1)])
    wall = np.stack([rng.uniform(-25, 25, 8000), np.full(8000, 9.0),
                     rng.uniform(-1.8, 2.0, 8000)], 1)
    curb = np.stack([rng.uniform(-25, 25, 5000), rng.uniform(6.0, 8.5, 5000),
                     rng.normal(-1.65, 0.02, 5000)], 1)
    fit = fit_ground(np.concatenate([road, cars, wall, curb]))
    assert fit.height_m == pytest.approx(1.8, abs=0.03)
    sloped = fit_ground(_plane(1.5, slope_deg=6.0))
    assert sloped.height_m == pytest.approx(1.5, abs=0.03)
    assert sloped.slope_deg == pytest.approx(6.0, abs=0.5)
    # A LiDAR pitched 5 degrees: its pose levels the returns before the fit.
    T_world_sensor = make_transform(rot_x(0.0))
    T_world_sensor[:3, :3] = make_transform(R=_rot_y(np.radians(5.0)))[:3, :3]
    tilted = road @ T_world_sensor[:3, :3]  # world -> sensor: R^T p
    assert fit_ground(tilted, T_world_sensor).height_m == pytest.approx(1.8, abs=0.03)


def _rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def test_too_little_road_gives_no_estimate_and_the_tracker_bounds_and_smooths():
    sky = np.random.default_rng(2).normal(size=(5000, 3)) * 20 + [0, 0, 10]
    assert fit_ground(sky) is None
    assert fit_ground(np.zeros((0, 3))) is None
    assert estimate_sensor_height([(sky, None)]).height_m is None
    tracker = GroundTracker(window=5)
    for k in range(7):
        est = tracker.update(_plane(1.2 + 0.01 * (k % 2), seed=k), None)
    tracker.update(_plane(7.0), None)  # beyond HEIGHT_BOUNDS_M: refused
    assert est.height_m == pytest.approx(1.2, abs=0.03)
    assert tracker.estimate.sweeps_used == 5 and tracker.estimate.sweeps_seen == 8
    assert tracker.estimate.height_m == pytest.approx(est.height_m)


def test_kitti_drive_estimate_matches_the_published_mount(shared_data):
    files = scan_files(shared_data / "kitti_raw_drive_pcd")
    sweeps = [(read_scan(f)[0], None) for f in files[::9]]
    est = estimate_sensor_height(sweeps)
    assert est.sweeps_used == len(sweeps) == 12
    assert est.height_m == pytest.approx(KITTI_MOUNT_M, abs=0.1)
    assert est.spread_m < 0.1


@pytest.fixture(scope="module")
def drives(tmp_path_factory):
    """(LiDAR height, base_link placement) -> the same simulated drive's bag."""
    root = tmp_path_factory.mktemp("mounts")
    out = {}
    for height in HEIGHTS:
        for base in PLACEMENTS:
            path = root / f"h{height}_{base}.mcap"
            simulate(path, seed=5, duration_s=2.0, sensor="vlp16", azimuth_count=360,
                     mount_height=height, base_height=base, progress=False)
            out[height, base] = path
    return out


def _input_voxels(bag, config):
    frames = LogFrames(bag, grid=config.grid)
    sample = next(SampleBuilder(config).build(frames))
    grid = voxelize([sample.input_points], config.horizon.n_input, config.grid)
    return frames, grid[0].numpy() > 0


def test_same_drive_same_voxels_and_scores_wherever_base_link_sits(drives, tmp_path):
    config = load_config("cpu-1s")
    shipped = load_checkpoint(SHIPPED_CPU_1S).model.eval()
    for height in HEIGHTS:
        voxels, scores = {}, {}
        for base in PLACEMENTS:
            frames, voxels[base] = _input_voxels(drives[height, base], config)
            assert frames.mount.height_m == pytest.approx(height, abs=0.1)
            assert frames.mount.source == (SOURCE_TF if base == 0.0 else SOURCE_ESTIMATE)
            assert frames.road_fraction > 0.05
            report = evaluate([drives[height, base]], config, tmp_path / f"{height}_{base}",
                              shipped, n_plots=0, progress=False, past_returns=False)
            assert report["logs"][0]["mount"]["source"] == frames.mount.source
            scores[base] = report
        road = voxels[0.0]
        assert road.any()
        for base in PLACEMENTS[1:]:
            other = voxels[base]
            # Within one layer: every occupied voxel has one in the same column one layer
            # up or down at most, and above the road most are exactly where they were.
            # (The road lies on the face between the two lowest layers, so a centimetre
            # of height estimate moves its returns from one to the other.)
            near = other | np.roll(other, 1, axis=-3) | np.roll(other, -1, axis=-3)
            assert near[road].all(), (height, base)
            above = config.grid.z_centres > config.grid.voxel_size
            kept = (road & other)[:, above].sum()
            assert kept >= 0.9 * road[:, above].sum(), (height, base)
            # The forecast and the paper's baseline. (Not the voxel ray tracing: its opaque
            # road layer is the one the road's returns fall in, 0.4 m up or down.)
            for method in ("model", "ray_tracing"):
                for metric in ("l1", "absrel"):
                    ref = scores[0.0][method]["mean"][metric]
                    got = scores[base][method]["mean"][metric]
                    assert got == pytest.approx(ref, rel=0.02), (height, base, method, metric)


def test_commands_print_and_record_the_height_and_take_an_override(drives, tmp_path, capsys,
                                                                   caplog):
    bag = drives[1.0, "sensor"]
    assert cli_main(["info", str(bag), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["poses"] == "/odom (nav_msgs/Odometry)"
    assert info["mount"]["source"] == SOURCE_ESTIMATE
    assert info["mount"]["height_m"] == pytest.approx(1.0, abs=0.1)
    assert cli_main(["info", str(bag), "--sensor-height", "1.2"]) == 0
    assert "LiDAR 1.20 m above the road (set by the user" in capsys.readouterr().out
    out = tmp_path / "eval"
    assert cli_main(["evaluate", "--baseline-only", "--preset", "cpu-1s", "--out", str(out),
                     "--no-progress", "--plots", "0", "--sensor-height", "1.0",
                     str(bag)]) == 0
    record = json.loads((out / "metrics.json").read_text())["logs"][0]
    assert record["mount"]["source"] == SOURCE_OVERRIDE
    assert "set by the user" in (out / "metrics.md").read_text()
    assert cli_main(["info", str(bag), "--sensor-height", "-1"]) == 2
    assert "--sensor-height -1 must be in (0, 10] m" in capsys.readouterr().err


def test_a_grid_that_misses_the_road_is_warned_about(drives, caplog):
    config = load_config("cpu-1s")
    with caplog.at_level(logging.WARNING, logger="occ_forecast_ros.core.samples"):
        frames = LogFrames(drives[2.5, "sensor"], LogOptions(sensor_height_m=6.0), config.grid)
        assert frames.mount.source == SOURCE_OVERRIDE
    assert frames.road_fraction < 0.02
    assert "the grid may miss the road" in caplog.text


def _road_frames(height: float, n: int, period_s: float = 0.2):
    """Return frames of a level LiDAR `height` above a flat road, base_link at the LiDAR."""
    out = []
    for k in range(n):
        T = make_transform(t=(1.0 * k, 0.0, height))
        out.append(Frame(stamp_ns=int(1e9 + k * period_s * 1e9),
                         points=_plane(height, n=8000, seed=k).astype(np.float32),
                         T_world_sensor=T, frame_id="lidar"))
    return out


def test_the_forecaster_takes_the_same_rule_online():
    config = load_config("cpu-1s")
    torch.manual_seed(0)
    net = OccupancyNet(config)
    fc = Forecaster(net, config, sensor="vlp16", max_rays=200)
    for f in _road_frames(1.6, config.horizon.n_input):
        fc.add_frame(f)
    forecast = fc.forecast(render_future=False, visibility=False)
    assert fc.mount.source == SOURCE_ESTIMATE  # base_link at the LiDAR: the road is estimated
    assert fc.mount.height_m == pytest.approx(1.6, abs=0.03)
    # The grid sits on the road: its origin 1.6 m below the LiDAR.
    assert forecast.T_world_ref[2, 3] == pytest.approx(0.0, abs=0.03)
    assert fc.road_fraction > 0.5
    forced = Forecaster(net, config, sensor="vlp16", max_rays=200, sensor_height_m=5.0)
    for f in _road_frames(1.6, config.horizon.n_input):
        forced.add_frame(f)
    forced.forecast(render_future=False, visibility=False)
    assert (forced.mount.source, forced.mount.height_m) == (SOURCE_OVERRIDE, 5.0)
    assert forced.road_fraction < 0.02  # the road lies 3.4 m above the grid's z = 0


def test_the_ground_is_fitted_as_frames_come_in_not_in_the_forecast(monkeypatch):
    """The first sweeps pay the fits before a forecast is possible, off its latency."""
    config = load_config("cpu-1s")
    torch.manual_seed(0)
    fc = Forecaster(OccupancyNet(config), config, sensor="vlp16", max_rays=200)
    frames = _road_frames(1.6, config.horizon.n_input + 1)
    for f in frames[:-1]:
        fc.add_frame(f)
    assert fc._ground.estimate.sweeps_used == 3  # every sweep until 3 fits, then every 2 s
    monkeypatch.setattr("occ_forecast_ros.online.forecaster.fit_ground",
                        lambda *a: pytest.fail("fitted in forecast()"))
    fc.forecast(render_future=False, visibility=False)
    assert fc.mount.height_m == pytest.approx(1.6, abs=0.03)
    fc.add_frame(frames[-1])  # 0.1 s later: no fit due
    fc.forecast(render_future=False, visibility=False)
