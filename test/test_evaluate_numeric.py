"""
`evaluate` end to end on a hand-built bag whose every metric is worked out by hand.

The world: a flat wall at x = W = 10.6 m (odom frame). The ego drives along +x at
4 m/s; the LiDAR sits 1 m above base_link (`/tf_static`) and scans at 10 Hz. Frame i
(t = 0.1 i s, ego at x = 0.4 i) returns 14 points on the wall: y = c_j - 0.1 + 0.05 i
for seven voxel-column centres c_j, at 0.2 m above and below the sensor. So the wall
points move 5 cm sideways every frame, and a future return is never a past one.

With 2 in / 2 out at 0.1 s there are two samples (t0 = frames 1 and 2). In the
reference frame (the LiDAR at t0 = frame i) the wall is the plane x = X_w = W - 0.4 i,
and the future sensor of step k (k = 0, 1) is at O = (0.4 (k + 1), 0, 0), D = X_w - O_x
in front of it. For a future return Q = (X_w, y_q, z), |OQ| = sqrt(D^2 + y_q^2 + z^2):

* a perfect predictor (the wall plane intersected by the query ray): L1 = 0;
* an offset predictor (perfect depth + 0.5 m at step 0, + 1.0 m at step 1): L1 = the
  offset, AbsRel = mean over the frame's rays of offset / |OQ|;
* the paper's ray tracing: the past return nearest in angle to Q is the same column's
  point of frame i (5 cm closer in y than frame i - 1's), at y_p = y_q - 0.05 (k + 1),
  so the error is |sqrt(D^2 + y_p^2 + z^2) - |OQ||;
* the voxel ray tracing (0.4 m voxels, x boundaries at ..., 10.0, 10.4): the wall
  (X_w = 10.2 or 9.8) fills one voxel column and every ray leaves it through its far
  face X_exit = 10.4 or 10.0 (the points stay inside their voxel's y and z range), so
  the error is |OQ| (X_exit - X_w) / D.

Every prediction stays inside the volume, so nothing is clamped and nothing escapes.
A swapped sign of the ego motion, a wrong reference frame, a mount left out or rays
shuffled against their time steps would all move these figures.
"""
from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from occ_forecast_ros.io.bags import BagWriter
from occ_forecast_ros.cli import main as cli_main
from occ_forecast_ros.config import Config, GridConfig, HorizonConfig
from occ_forecast_ros.evaluation.evaluate import evaluate
from occ_forecast_ros.evaluation.predictors import (Prediction, RayTracingPredictor,
                                                    VoxelRayTracingPredictor)
from occ_forecast_ros.io.transforms import invert, make_transform, transform_points

WALL_X = 10.6
SPEED = 4.0
PERIOD_S = 0.1
MOUNT_Z = 1.0
COLUMNS = np.array([-3.4, -2.2, -1.0, 0.2, 1.4, 2.6, 3.4])  # voxel centres (lower -16, 0.4 m)
ROWS = np.array([0.2, -0.2])  # above / below the sensor
OFFSETS = (0.5, 1.0)  # the offset predictor's error at step 0 / step 1
CONFIG = Config(name="wall", grid=GridConfig((-16.0, 16.0), (-16.0, 16.0), (-2.4, 2.4), 0.4),
                horizon=HorizonConfig(2, 2, PERIOD_S, PERIOD_S, 0.02))


def wall_points_sensor(i: int) -> np.ndarray:
    """Return the 14 returns of frame i in the LiDAR frame."""
    y, z = np.meshgrid(COLUMNS - 0.1 + 0.05 * i, ROWS)
    return np.stack([np.full(y.size, WALL_X - SPEED * PERIOD_S * i), y.ravel(), z.ravel()], 1)


def write_wall_bag(path, mount_rotation=np.eye(3)):
    """Write the wall drive; the LiDAR 1 m above base_link, rotated by ``mount_rotation``."""
    start = 1_000_000_000_000
    mount = make_transform(mount_rotation, (0.0, 0.0, MOUNT_Z))
    level = make_transform(np.eye(3), (0.0, 0.0, MOUNT_Z))
    with BagWriter(path) as bag:
        bag.write_tf_static(start, [("base_link", "lidar", mount)])
        for i in range(5):
            stamp = start + int(i * PERIOD_S * 1e9)
            pose = np.eye(4)
            pose[0, 3] = SPEED * PERIOD_S * i
            bag.write_odometry("/odom", stamp, pose, linear_velocity=(SPEED, 0, 0))
            # The points as a level LiDAR sees them, expressed in the rotated LiDAR's frame.
            pts = transform_points(invert(mount) @ level, wall_points_sensor(i))
            bag.write_cloud("/points", stamp, "lidar", {"xyz": pts.astype(np.float32)})
    return path


@pytest.fixture(scope="module")
def wall_bag(tmp_path_factory):
    return write_wall_bag(tmp_path_factory.mktemp("wall") / "wall.mcap")


def frame_rays(i: int, k: int):
    """(|OQ|, D, y_q, z) of the 14 rays of sample t0 = frame i, future step k, by hand."""
    x_wall = WALL_X - SPEED * PERIOD_S * i
    d = x_wall - SPEED * PERIOD_S * (k + 1)
    q = wall_points_sensor(i + k + 1)
    y_q, z = q[:, 1], q[:, 2]
    return np.sqrt(d ** 2 + y_q ** 2 + z ** 2), d, y_q, z, x_wall


def expected(method: str) -> dict[str, dict[str, float]]:
    """{"0.1": {"l1", "absrel"}, "0.2": ..., "mean": ...} under the paper protocol."""
    per_step: dict[int, list[tuple[float, float]]] = {0: [], 1: []}
    for i in (1, 2):
        for k in (0, 1):
            oq, d, y_q, z, x_wall = frame_rays(i, k)
            if method == "perfect":
                err = np.zeros_like(oq)
            elif method == "offset":
                err = np.full_like(oq, OFFSETS[k])
            elif method == "ray_tracing":
                y_p = y_q - 0.05 * (k + 1)
                err = np.abs(np.sqrt(d ** 2 + y_p ** 2 + z ** 2) - oq)
            else:
                x_exit = 10.4 if i == 1 else 10.0
                err = oq * (x_exit - x_wall) / d
            per_step[k].append((float(err.mean()), float((err / oq).mean())))
    out = {key: {"l1": float(np.mean([f[0] for f in per_step[k]])),
                 "absrel": float(np.mean([f[1] for f in per_step[k]]))}
           for key, k in (("0.1", 0), ("0.2", 1))}
    frames = per_step[0] + per_step[1]
    out["mean"] = {"l1": float(np.mean([f[0] for f in frames])),
                   "absrel": float(np.mean([f[1] for f in frames]))}
    return out


class WallPredictor:
    """Intersects each query ray with the wall plane the test knows (plus an offset)."""

    def __init__(self, name: str, offsets=(0.0, 0.0)):
        self.name = name
        self.offsets = offsets

    def predict(self, sample) -> Prediction:
        origins, ends, t_index = sample.output_rays()
        i = round(sample.stamp_ns * 1e-9 / PERIOD_S) - 10_000  # frames from the start
        x_wall = WALL_X - SPEED * PERIOD_S * i
        direction = ends - origins
        direction = direction / np.linalg.norm(direction, axis=1, keepdims=True)
        depth = (x_wall - origins[:, 0]) / direction[:, 0]
        return Prediction(depth + np.asarray(self.offsets)[t_index])


def test_hand_computed_figures(wall_bag, tmp_path):
    methods = [WallPredictor("perfect"), WallPredictor("offset", OFFSETS),
               RayTracingPredictor(), VoxelRayTracingPredictor(CONFIG)]
    report = evaluate([wall_bag], CONFIG, tmp_path, methods=methods, n_plots=0, progress=False)
    assert report["samples"] == 2 and report["protocol"] == "paper"
    for method in ("perfect", "offset", "ray_tracing", "voxel_ray_tracing"):
        want = expected(method)
        for key in ("0.1", "0.2", "mean"):
            row = report[method][key]
            assert row["l1"] == pytest.approx(want[key]["l1"], abs=2e-5), (method, key)
            assert row["absrel"] == pytest.approx(want[key]["absrel"], abs=2e-6), (method, key)
            assert row["rays"] == row["rays_total"] and row["escaped"] == 0.0
        assert report[method]["mean"]["frames"] == 4 and report[method]["mean"]["rays"] == 56
    # The figures are not trivially close to one another.
    assert expected("ray_tracing")["mean"]["l1"] > 1e-3
    assert expected("voxel_ray_tracing")["mean"]["l1"] > 0.2
    assert report["offset"]["mean"]["l1"] == pytest.approx(0.75, abs=2e-5)


@pytest.mark.parametrize("poses", ["gt", "constant-velocity"])
def test_baselines_through_the_command(wall_bag, tmp_path, poses):
    """
    The same figures come from `occ-forecast evaluate --baseline-only`.

    At constant speed the extrapolated poses are the logged ones.
    """
    cfg = tmp_path / "wall.yaml"
    CONFIG.save_yaml(cfg)
    out = tmp_path / "eval"
    assert cli_main(["evaluate", "--baseline-only", "--config", str(cfg), "--poses", poses,
                     "--out", str(out), "--plots", "1", "--no-progress", str(wall_bag)]) == 0
    report = json.loads((out / "metrics.json").read_text())
    assert report["protocol"] == "paper" and report["poses"] == poses
    for method in ("ray_tracing", "voxel_ray_tracing"):
        want = expected(method)
        for key in ("0.1", "0.2", "mean"):
            assert report[method][key]["l1"] == pytest.approx(want[key]["l1"], abs=2e-5)
            assert report[method][key]["absrel"] == pytest.approx(want[key]["absrel"], abs=2e-6)
    assert (out / "bev_0.png").stat().st_size > 0
    assert math.isfinite(report["voxel_ray_tracing"]["mean"]["chamfer_near_field"])


@pytest.mark.parametrize("frame", ["level", "level_base"])
def test_level_frame_scores_a_yawed_and_tilted_mount_the_same(tmp_path, frame):
    """
    The LiDAR is yawed 90 deg and tilted 10 deg on its mount.

    In the level reference frames (grid.frame = "level": level, along base_link's heading,
    at the LiDAR; "level_base": the same, on base_link's plane, its z range raised by the
    mount height so it holds the same voxels) the wall is the same plane x = X_w and every
    figure is the hand-computed one; in the LiDAR frame it is not.
    """
    c, s = np.cos(np.deg2rad(10)), np.sin(np.deg2rad(10))
    tilt = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    yaw = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])
    bag = write_wall_bag(tmp_path / "turned.mcap", yaw @ tilt)
    z_lo, z_hi = CONFIG.grid.z_range
    raise_by = MOUNT_Z if frame == "level_base" else 0.0
    level = CONFIG.replace(grid=replace(CONFIG.grid, frame=frame,
                                        z_range=(z_lo + raise_by, z_hi + raise_by)))
    methods = [WallPredictor("perfect"), RayTracingPredictor(), VoxelRayTracingPredictor(level)]
    report = evaluate([bag], level, tmp_path / "level", methods=methods, n_plots=0,
                      progress=False)
    for method in ("perfect", "ray_tracing", "voxel_ray_tracing"):
        for key in ("0.1", "0.2", "mean"):
            assert report[method][key]["l1"] == pytest.approx(expected(method)[key]["l1"], abs=2e-5)
    sensor = evaluate([bag], CONFIG, tmp_path / "sensor", methods=methods[:1], n_plots=0,
                      progress=False)
    assert sensor["perfect"]["mean"]["l1"] > 1.0  # the wall plane is not x = X_w there
