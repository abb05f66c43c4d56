"""
Which way the level grid stands on logs as they come (estimation/orientation.py).

The same drives, the bundled held-out bag and the real KITTI drive of ../shared/data, are
written again with their odometry frame tilted by 3 and 6 degrees, and with base_link
moved to the LiDAR and yawed by 90 and 180 degrees; a simulated LiDAR pitched 10 degrees
gets its poses from KISS-ICP alone. Each must give the level, forward, complete log's
grid (voxels within one layer), LiDAR height (within 0.05 m) and scores (within 2 %),
and the tools must say what they corrected.
"""
from __future__ import annotations

import itertools
import json
import logging
import math
from pathlib import Path

import numpy as np
import pytest
import torch

from occ_forecast_ros.cli import main as cli_main
from occ_forecast_ros.config import load_config
from occ_forecast_ros.convert.odometry import add_lidar_odometry
from occ_forecast_ros.core.samples import LogFrames, SampleBuilder, reference_pose
from occ_forecast_ros.core.voxelize import voxelize
from occ_forecast_ros.estimation import orientation as orient
from occ_forecast_ros.estimation.ground import fit_ground
from occ_forecast_ros.evaluation.evaluate import evaluate
from occ_forecast_ros.io.frames import Frame
from occ_forecast_ros.io.transforms import level_pose, make_transform, se3_exp, yaw_only
from occ_forecast_ros.learning.checkpoint import load_checkpoint
from occ_forecast_ros.learning.model import OccupancyNet
from occ_forecast_ros.online.forecaster import Forecaster
from occ_forecast_ros.sim.simulate import simulate

from helpers.checkpoints import SHIPPED_CPU_1S
from helpers.poses import rot_x, rot_z
from helpers.processes import REPO
from helpers.repose import repose_bag, tilt

HELDOUT = REPO / "bags" / "sim_heldout.mcap"
GROUND_TRUTH = ("/ground_truth/objects", "/ground_truth/static")
CASES = {"tilt 3": {"tilt_deg": 3.0}, "tilt 6": {"tilt_deg": 6.0},
         "yaw 90": {"base_yaw_deg": 90.0}, "yaw 180": {"base_yaw_deg": 180.0}}
TRUE_HEIGHT_M = {"heldout": 1.85}  # the simulator's mount; the real drive's: its level log's


# --- the pieces ---------------------------------------------------------------------------

def test_level_pose_is_yaw_only_for_a_level_up_and_turns_by_the_offset():
    T = se3_exp(np.array([1.0, 2.0, 3.0, 0.05, -0.03, 1.2]))
    assert np.allclose(level_pose(T, [0, 0, 1]), yaw_only(T), atol=1e-12)
    turned = level_pose(T, [0, 0, 1], math.pi / 2)
    assert np.allclose(turned[:3, 0], yaw_only(T)[:3, 1], atol=1e-12)  # x where y was
    up = tilt(6.0)[:3, 2]
    leaning = level_pose(T, up)
    assert np.allclose(leaning[:3, 2], up) and abs(leaning[:3, 0] @ up) < 1e-12
    assert np.allclose(leaning[:3, :3].T @ leaning[:3, :3], np.eye(3), atol=1e-12)


def _road(height: float, n: int = 30000, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    r, a = rng.uniform(3.0, 25.0, n), rng.uniform(-np.pi, np.pi, n)
    return np.stack([r * np.cos(a), r * np.sin(a), rng.normal(-height, 0.02, n)], 1)


def test_ground_fit_gives_the_road_normal_and_the_height_along_it_for_a_pitched_lidar():
    R = rot_x(np.radians(10.0))  # the LiDAR rolled 10 degrees: the road leans in its frame
    fit = fit_ground(_road(1.7) @ R)  # world -> sensor: R^T p, no pose to level it
    assert fit.height_m == pytest.approx(1.7, abs=0.02)
    assert fit.slope_deg == pytest.approx(10.0, abs=0.3)
    assert np.allclose(R @ fit.normal_sensor, [0, 0, 1], atol=0.005)  # back in the world: up


def _moving(speed: float, n: int = 30, period_s: float = 0.1, reverse_every: int = 0):
    """Stamped poses of a LiDAR facing world x, driving along it (backwards every k-th second)."""
    out, x = [], 0.0
    for k in range(n):
        backwards = reverse_every and (k // 10) % reverse_every == reverse_every - 1
        x += (-speed if backwards else speed) * period_s
        out.append((int(k * period_s * 1e9), make_transform(t=(x, 0.0, 1.7))))
    return out


def _wrapped_deg(a: float) -> float:
    return (a + 180.0) % 360.0 - 180.0


@pytest.mark.parametrize("yaw_deg, expected_deg", [(0, 0), (90, -90), (180, 180), (-90, 90),
                                                   (2.0, 0), (47.0, -47.0), (88.0, -90)])
def test_travel_heading_finds_the_mount_yaw(yaw_deg, expected_deg):
    T_base_sensor = make_transform(rot_z(np.radians(-yaw_deg)))  # base_link at the LiDAR, yawed
    heading = orient.TravelHeading()
    for stamp, T_world_sensor in _moving(5.0):
        heading.add(stamp, T_world_sensor, T_base_sensor)
    offset, measured = heading.offset()
    assert _wrapped_deg(measured + yaw_deg) == pytest.approx(0.0, abs=0.1)
    assert _wrapped_deg(math.degrees(offset) - expected_deg) == pytest.approx(0.0, abs=1e-6)


def test_standing_still_says_nothing_and_reversing_now_and_then_keeps_base_link():
    still = orient.TravelHeading()
    for stamp, T in _moving(0.3, n=50):  # below MIN_SPEED_MPS
        still.add(stamp, T, np.eye(4))
    assert still.offset() == (0.0, None) and len(still) == 0
    mostly_forward = orient.TravelHeading()
    for stamp, T in _moving(4.0, n=90, reverse_every=3):  # a third backwards
        mostly_forward.add(stamp, T, np.eye(4))
    assert mostly_forward.offset()[0] == 0.0


def test_road_up_follows_a_slowly_drifting_frame():
    road_up = orient.RoadUp(window=3)
    for k in range(20):  # the odometry's z drifts from 2 to 6 degrees off the road
        road_up.add(k * 10**9, [0.0, 0.0, 1.0], tilt(2.0 + 0.2 * k))
    early, _ = road_up.at(0)
    late, _ = road_up.at(19 * 10**9)
    assert orient._angle_deg(early, [0, 0, 1]) == pytest.approx(2.2, abs=0.05)  # fits 0-2
    assert orient._angle_deg(late, [0, 0, 1]) == pytest.approx(5.6, abs=0.05)
    assert orient.decide(early, 3, orient.TravelHeading()).up_source == orient.UP_ROAD
    level = orient.decide(np.array([0.0, 0.002, 1.0]), 3, orient.TravelHeading())
    assert level.up_source == orient.UP_ODOMETRY and level.up_world is None


# --- the logs -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def logs(tmp_path_factory, shared_data):
    """(source, case) -> bag: the held-out bag's and the real drive's first sweeps, reposed."""
    root = tmp_path_factory.mktemp("orientation")
    scans = root / "scans"
    scans.mkdir()
    for f in sorted((shared_data / "kitti_raw_drive_pcd").glob("*.pcd"))[60:90]:
        (scans / f.name).symlink_to(f)
    assert cli_main(["convert", "pcd", str(scans), "--out", str(root / "real.mcap"),
                     "--rate", "10", "--quiet"]) == 0
    sources = {"heldout": (HELDOUT, 40), "real": (root / "real.mcap", 30)}
    out = {}
    for name, (bag, frames) in sources.items():
        out[name, "level"] = repose_bag(bag, root / f"{name}_level.mcap", max_frames=frames,
                                        skip_topics=GROUND_TRUTH)
        for case, kwargs in CASES.items():
            out[name, case] = repose_bag(bag, root / f"{name}_{case.replace(' ', '')}.mcap",
                                         max_frames=frames, skip_topics=GROUND_TRUTH, **kwargs)
    return out


@pytest.fixture(scope="module")
def shipped():
    return load_checkpoint(SHIPPED_CPU_1S).model.eval()


def _voxels(frames: LogFrames, config, limit: int | None = None):
    samples = list(itertools.islice(SampleBuilder(config).build(frames), limit))
    grid = voxelize([s.input_points for s in samples], config.horizon.n_input, config.grid)
    return samples, grid.numpy() > 0


def _scores(bag: Path, config, model, out: Path, max_samples: int) -> dict:
    report = evaluate([bag], config, out, model, n_plots=0, progress=False, stride=2,
                      max_samples=max_samples)
    return {m: report[m]["mean"]["l1"] for m in ("model", "ray_tracing")} | {
        "log": report["logs"][0]}


@pytest.mark.parametrize("source", ["heldout", "real"])
def test_leaning_odometry_and_turned_base_link_give_the_level_forward_grid(logs, shipped, source,
                                                                           tmp_path, caplog):
    config = load_config("cpu-1s")
    budget = 1 if source == "real" else 3  # samples scored per log (a real one costs ~3 s)
    compared = 4 if source == "real" else None  # samples whose voxels are compared
    level_frames = LogFrames(logs[source, "level"], grid=config.grid)
    level_samples, level = _voxels(level_frames, config, compared)
    truth_m = TRUE_HEIGHT_M.get(source, level_frames.mount.height_m)
    assert level_frames.mount.height_m == pytest.approx(truth_m, abs=0.05)
    assert level_frames.orientation.heading_source == orient.HEADING_BASE
    base = _scores(logs[source, "level"], config, shipped, tmp_path / "level", budget)
    for case, kwargs in CASES.items():
        with caplog.at_level(logging.WARNING, logger="occ_forecast_ros.core.samples"):
            caplog.clear()
            frames = LogFrames(logs[source, case], grid=config.grid)
            samples, voxels = _voxels(frames, config, compared)
        o = frames.orientation
        assert frames.mount.height_m == pytest.approx(truth_m, abs=0.05), case
        if "tilt_deg" in kwargs:
            assert o.up_source == orient.UP_ROAD and o.tilt_deg > 2.0, case
            assert "the odometry frame is not level" in caplog.text, case
        else:
            assert o.heading_source == orient.HEADING_TRAVEL, case
            assert math.degrees(o.heading_offset_rad) % 360 == pytest.approx(
                -kwargs["base_yaw_deg"] % 360), case
            assert "base_link's x does not point forward" in caplog.text, case
        # The same grid heading: each sample's reference frame is the level log's.
        for ours, theirs in zip(samples, level_samples):
            R = ours.T_world_ref[:3, :3].T @ tilt(kwargs.get("tilt_deg", 0.0))[:3, :3] \
                @ theirs.T_world_ref[:3, :3]
            assert np.degrees(np.arccos(min(1.0, (np.trace(R) - 1) / 2))) < 0.35, case
        # Within one layer: an occupied voxel of the level log has one in its column one
        # layer up or down at most, and above the road nearly all are exactly where they
        # were. (The road lies on the face between the two lowest layers, so its returns
        # change layer under the sub-degree tilt that levelling leaves.)
        near = voxels | np.roll(voxels, 1, axis=-3) | np.roll(voxels, -1, axis=-3)
        assert near[level].mean() > 0.998, case
        above = config.grid.z_centres > config.grid.voxel_size
        assert (level & voxels)[..., above, :, :].sum() > 0.98 * level[..., above, :, :].sum(), case
        got = _scores(logs[source, case], config, shipped, tmp_path / case.replace(" ", ""),
                      budget)
        for method in ("model", "ray_tracing"):
            assert got[method] == pytest.approx(base[method], rel=0.02), (case, method)
        assert got["log"]["orientation"] == o.as_dict()


def test_a_pitched_lidar_with_kiss_icp_poses(tmp_path):
    """
    A LiDAR pitched 10 degrees, posed by KISS-ICP: the odometry frame is its first sweep.

    The level case is the same KISS-ICP poses with their frame turned level (by the first
    sweep's true orientation), so that only the orientation differs between the two.
    """
    config = load_config("cpu-1s")
    truth = simulate(tmp_path / "truth.mcap", seed=5, duration_s=3.0, sensor="vlp16",
                     azimuth_count=360, mount_height=1.85, mount_tilt_deg=10.0,
                     progress=False)
    assert truth["frames"] >= 30
    bare = repose_bag(tmp_path / "truth.mcap", tmp_path / "bare.mcap",
                      skip_topics=("/odom", "/tf", "/tf_static", *GROUND_TRUTH))
    add_lidar_odometry(bare, tmp_path / "kiss.mcap", progress=False)
    first = next(LogFrames(tmp_path / "truth.mcap").reader.frames(points=False))
    T_level_kiss = make_transform(first.T_world_sensor[:3, :3])
    repose_bag(tmp_path / "kiss.mcap", tmp_path / "level.mcap", T_new_odom=T_level_kiss)
    level_frames = LogFrames(tmp_path / "level.mcap", grid=config.grid)
    frames = LogFrames(tmp_path / "kiss.mcap", grid=config.grid)
    o = frames.orientation
    # KISS-ICP adds its own rotation drift to the 10 degrees (about 0.8 over this drive).
    assert o.up_source == orient.UP_ROAD and o.tilt_deg == pytest.approx(10.0, abs=1.0)
    assert o.heading_source == orient.HEADING_BASE  # the LiDAR's x faces forward
    assert level_frames.orientation.tilt_deg < 1.5  # KISS-ICP's drift only
    for log in (frames, level_frames):
        assert log.mount.height_m == pytest.approx(1.85, abs=0.05)
    level_samples, level = _voxels(level_frames, config)
    samples, voxels = _voxels(frames, config)
    near = voxels | np.roll(voxels, 1, axis=-3) | np.roll(voxels, -1, axis=-3)
    assert near[level].mean() > 0.99 and len(samples) == len(level_samples)
    scores = {name: evaluate([tmp_path / f"{name}.mcap"], config, tmp_path / f"eval_{name}",
                             None, n_plots=0, progress=False) for name in ("level", "kiss")}
    for method in ("ray_tracing", "voxel_ray_tracing"):
        assert scores["kiss"][method]["mean"]["l1"] == pytest.approx(
            scores["level"][method]["mean"]["l1"], rel=0.02), method


def test_info_and_metrics_name_the_lean_and_the_heading(logs, tmp_path, capsys):
    assert cli_main(["info", str(logs["heldout", "tilt 6"]), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["orientation"]["up"] == orient.UP_ROAD
    assert info["orientation"]["odometry_tilt_deg"] == pytest.approx(6.0, abs=0.2)
    assert cli_main(["info", str(logs["heldout", "yaw 180"])]) == 0
    text = capsys.readouterr().out
    assert "grid orientation: up: the odometry's z" in text
    assert "ahead: the direction of travel, base_link's x turned" in text
    out = tmp_path / "eval"
    assert cli_main(["evaluate", "--baseline-only", "--preset", "cpu-1s", "--out", str(out),
                     "--no-progress", "--plots", "0", "--max-samples", "2",
                     str(logs["heldout", "tilt 3"])]) == 0
    record = json.loads((out / "metrics.json").read_text())["logs"][0]["orientation"]
    assert record["up"] == orient.UP_ROAD and record["odometry_tilt_deg"] > 2.5
    assert "the odometry's z leans 3.0 deg" in (out / "metrics.md").read_text()


def _frames_of(T_world_odom: np.ndarray, T_base_sensor: np.ndarray, n: int):
    """Return frames of a LiDAR 1.7 m above a flat road, driving along x, in a leaning odom."""
    out = []
    for k in range(n):
        T_world_sensor = make_transform(t=(0.5 * k, 0.0, 1.7))
        T_sensor_world = np.linalg.inv(T_world_sensor)
        road = _road(1.7, n=8000, seed=k) + [0.5 * k, 0.0, 1.7]  # world points
        points = (road @ T_sensor_world[:3, :3].T + T_sensor_world[:3, 3]).astype(np.float32)
        out.append(Frame(stamp_ns=int(1e9 + k * 1e8), points=points,
                         T_world_sensor=T_world_odom @ T_world_sensor, frame_id="lidar",
                         T_base_sensor=T_base_sensor))
    return out


def test_the_forecaster_takes_the_same_rules_online():
    config = load_config("cpu-1s")
    torch.manual_seed(0)
    net = OccupancyNet(config)
    leaning = tilt(5.0)
    T_base_sensor = make_transform(rot_z(np.pi))  # base_link at the LiDAR, facing backwards
    fc = Forecaster(net, config, sensor="vlp16", max_rays=200)
    for f in _frames_of(leaning, T_base_sensor, 2 * config.horizon.n_input * 2):
        fc.add_frame(f)
    forecast = fc.forecast(render_future=False, visibility=False)
    o = fc.orientation
    assert o.up_source == orient.UP_ROAD and o.tilt_deg == pytest.approx(5.0, abs=0.2)
    assert o.heading_source == orient.HEADING_TRAVEL
    # The grid stands on the road, its x along the travel (the odom frame's tilted x).
    assert np.allclose(forecast.T_world_ref[:3, 2], leaning[:3, 2], atol=0.004)
    assert forecast.T_world_ref[:3, 0] @ leaning[:3, 0] > 0.999
    assert fc.mount.height_m == pytest.approx(1.7, abs=0.03)
    assert fc.road_fraction > 0.5
    ref = reference_pose(Frame(0, np.zeros((0, 3)), np.eye(4)), "level_base")
    assert np.allclose(ref, np.eye(4))  # nothing set: the odometry's own level frame
