"""
LiDAR odometry (KISS-ICP) for logs without poses: a simulated drive, real KITTI scans, errors.

The simulated drive is scored against the simulator's exact poses; the six KITTI scans
only against what their approximate ground truth supports (heading, step direction).
Accuracy over longer drives is measured by tools/measure_odometry.py (docs/data.md).
"""
from __future__ import annotations

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer

from helpers.bags import assert_tf_carries_odometry, street_scan
from occ_forecast_ros.cli import main
from occ_forecast_ros.convert import kitti
from occ_forecast_ros.convert.odometry import add_lidar_odometry
from occ_forecast_ros.estimation.lidar_odometry import (MIN_POINTS, LidarOdometry, OdometryError,
                                                        lidar_poses)
from occ_forecast_ros.io.bags import CLOUD_TYPE, BagReader, BagWriter
from occ_forecast_ros.io.pointcloud2 import jazzy_typestore
from occ_forecast_ros.io.transforms import invert, make_transform, rotation_log
from occ_forecast_ros.sim.simulate import simulate

# A cheap drive KISS-ICP can follow: 3 s at 10 Hz, an HDL-64E at 450 firings a revolution
# (about 25,000 returns a sweep), about 9.5 m/s in the mixed world.
DRIVE = dict(seed=5, duration_s=3.0, sensor="hdl64e", azimuth_count=450, world="mixed")
POSE_TOPICS = ("/odom", "/tf")


def copy_without(src, dst, topics=POSE_TOPICS) -> None:
    """Copy the bag src to dst without the given topics (a log that carries no poses)."""
    reader = BagReader(src, require_odometry=False)
    with BagWriter(dst, overwrite=True) as out:
        for topic, (msgtype, _) in sorted(reader.topics().items()):
            if topic not in topics:
                for stamp, msg in reader.messages(topic):
                    out.write(topic, msgtype, msg, stamp)


def write_clouds(path, n: int = 6, step_m: float = 0.5, static=None, tf=None,
                 empty_from: int | None = None) -> None:
    """
    Clouds only (no poses): a VLP-16 in a straight street, in frame "lidar", 10 Hz.

    static / tf: (parent, child, T) entries for one /tf_static and one /tf message;
    clouds from index empty_from on have no points.
    """
    start = 1_700_000_000_000_000_000
    with BagWriter(path, overwrite=True) as bag:
        if static:
            bag.write_tf_static(start, static)
        if tf:
            bag.write_tf(start, tf)
        for k in range(n):
            stamp = start + k * 100_000_000
            pts = street_scan(make_transform(t=(k * step_m, 0.0, 1.7)))
            if empty_from is not None and k >= empty_from:
                pts = pts[:0]
            bag.write_cloud("/points", stamp, "lidar", {"xyz": pts})


def heading_deg(T: np.ndarray) -> np.ndarray:
    return np.degrees(np.arctan2(T[..., 1, 0], T[..., 0, 0]))


@pytest.fixture(scope="module")
def drive(tmp_path_factory):
    """Simulate a drive; return it, it without /odom and /tf, that with KISS-ICP poses, summary."""
    folder = tmp_path_factory.mktemp("odometry")
    sim, stripped, out = folder / "sim.mcap", folder / "stripped.mcap", folder / "out.mcap"
    simulate(sim, progress=False, **DRIVE)
    copy_without(sim, stripped)
    return sim, stripped, out, add_lidar_odometry(stripped, out, progress=False)


def test_the_trajectory_follows_the_simulator(drive):
    """
    base_link from KISS-ICP against the simulator's exact poses, both from the first frame.

    Measured on this drive (30 frames, 28.4 m): at most 0.13 m per frame, 0.084 m at the
    end (0.30 % of the path), heading and rotation within 0.1 deg. The bounds are two to
    three times that for the position, five to six times for the angles.
    They are not met by every drive: of 8 seeds x 2 worlds of 3 s (LiDAR poses), 9 stay
    within them and the others end 0.34-5.45 m off. The worst start at speed while
    KISS-ICP's map holds one or few sweeps, and the ground rings (which move with the
    sensor) pull the registration towards standing still (tools/measure_odometry.py,
    docs/data.md).
    """
    sim, _, out, summary = drive
    truth = [f.T_world_sensor @ invert(f.T_base_sensor) for f in BagReader(sim).frames(False)]
    reader = BagReader(out)
    est = np.array([f.T_world_sensor @ invert(f.T_base_sensor) for f in reader.frames(False)])
    assert reader.stats["skipped_no_pose"] == 0 and len(est) == len(truth) == 30
    np.testing.assert_allclose(est[0], np.eye(4), atol=1e-9)  # base_link starts at odom's origin
    true = invert(truth[0]) @ np.array(truth)
    error = np.linalg.norm(est[:, :3, 3] - true[:, :3, 3], axis=1)
    path_m = np.linalg.norm(np.diff(true[:, :3, 3], axis=0), axis=1).sum()
    assert 25.0 < path_m < 32.0
    assert error.max() < 0.3
    assert error[-1] < 0.01 * path_m
    heading_error = (heading_deg(est) - heading_deg(true) + 180.0) % 360.0 - 180.0
    assert np.abs(heading_error).max() < 0.5
    rotation = [np.degrees(np.linalg.norm(rotation_log(t[:3, :3].T @ e[:3, :3])))
                for t, e in zip(true, est)]
    assert max(rotation) < 0.5
    assert summary["clouds"] == 30 and summary["T_base_lidar_source"] == "/tf_static"
    assert summary["path_length_m"] == pytest.approx(path_m, rel=0.02)


def test_the_output_keeps_every_message_and_gains_poses(drive):
    _, stripped, out, _ = drive
    before, after = BagReader(stripped, require_odometry=False), BagReader(out)
    topics = before.topics()
    n = topics["/points"][1]
    assert after.topics() == {**topics, "/odom": ("nav_msgs/msg/Odometry", n),
                              "/tf": ("tf2_msgs/msg/TFMessage", n)}
    store = jazzy_typestore()
    for topic, (msgtype, _) in topics.items():
        old = [(t, bytes(store.serialize_cdr(m, msgtype))) for t, m in before.messages(topic)]
        new = [(t, bytes(store.serialize_cdr(m, msgtype))) for t, m in after.messages(topic)]
        assert new == old, topic
    assert_tf_carries_odometry(after)
    assert len(list(after.frames(points=False))) == n
    assert after.odom_topic == "/odom" and after.T_base_lidar_source == "/tf_static"
    # the twist is the step since the previous cloud: about the simulator's speed
    sim_speed = [m.twist.twist.linear.x for _, m in BagReader(drive[0]).messages("/odom")]
    speed = [m.twist.twist.linear.x for _, m in after.messages("/odom")]
    np.testing.assert_allclose(speed[10:], sim_speed[10:], rtol=0.1)


def test_kitti_scans_against_their_approximate_ground_truth(kitti_dir):
    """
    Six real HDL-64E scans: heading and step direction agree with KITTI's poses.

    The ground truth steps a constant 0.86 m per scan; KISS-ICP measures 0.69-0.74 m
    (0.80-0.86 of it), as plain scan-to-scan registration does (shared data README), so
    the step length is only bounded. Measured: heading within 0.60 deg of the ground truth
    after 5 steps (it turns 0.12 deg a step, KISS-ICP 0.16-0.27), step directions within
    3.5 deg.
    """
    scans = [kitti.read_scan(p)[:, :3] for p in sorted((kitti_dir / "velodyne").glob("*.bin"))]
    truth = kitti.lidar_poses(kitti.read_poses(kitti_dir / "poses.txt")[:len(scans)],
                              kitti.read_calib_tr(kitti_dir / "calib.txt"))
    truth = invert(truth[0]) @ truth
    est = lidar_poses(scans)
    assert est.shape == (6, 4, 4) and est.dtype == np.float64
    np.testing.assert_array_equal(est[0], np.eye(4))
    rotation = [np.degrees(np.linalg.norm(rotation_log(t[:3, :3].T @ e[:3, :3])))
                for t, e in zip(truth, est)]
    assert max(rotation) < 1.0
    true_steps, steps = np.diff(truth[:, :3, 3], axis=0), np.diff(est[:, :3, 3], axis=0)
    cos = (true_steps * steps).sum(1) / np.linalg.norm(true_steps, axis=1) / np.linalg.norm(
        steps, axis=1)
    assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max() < 5.0
    np.testing.assert_allclose(np.linalg.norm(true_steps, axis=1), 0.86, atol=0.01)
    assert np.all((np.linalg.norm(steps, axis=1) > 0.6) & (np.linalg.norm(steps, axis=1) < 0.8))


def test_poses_are_deterministic_and_ignore_non_finite_points(kitti_dir):
    scans = [kitti.read_scan(p)[:, :3] for p in sorted((kitti_dir / "velodyne").glob("*.bin"))]
    scans = [s[::4] for s in scans[:3]]  # a quarter of the points: fast enough
    first = lidar_poses(scans)
    np.testing.assert_array_equal(lidar_poses(scans), first)  # one thread: bit-identical
    holey = [np.concatenate([s, np.full((50, 3), np.nan), [[np.inf, 0, 0]]]) for s in scans]
    np.testing.assert_array_equal(lidar_poses(holey), first)
    # one time for every point is no deskewing; per-point times are used when they vary
    same_time = [(s, np.full(len(s), 0.5)) for s in scans]
    np.testing.assert_array_equal(lidar_poses(same_time), first)
    azimuth = [(s, np.arctan2(s[:, 1], s[:, 0])) for s in scans]
    assert not np.array_equal(lidar_poses(azimuth), first)
    assert np.array_equal(lidar_poses(azimuth, deskew=False), first)


def test_odometry_errors_name_the_sweep():
    good = street_scan(make_transform(t=(0.0, 0.0, 1.7))).astype(np.float64)
    cases = [
        (np.zeros((0, 3)), "sweep 1: no finite points (an empty sweep)"),
        (np.full((7, 3), np.nan), "sweep 1: no finite points (all 7 are NaN or infinite)"),
        (good[:MIN_POINTS - 1], f"sweep 1: {MIN_POINTS - 1} of its {MIN_POINTS - 1} finite "
                                "points lie within the range limits (0-100 m); registration "
                                f"needs at least {MIN_POINTS}"),
        (good[:, :2], "sweep 1: points of shape (%d, 2); expected (N, 3)" % len(good)),
    ]
    for bad, message in cases:
        with pytest.raises(OdometryError) as err:
            lidar_poses([good, bad])
        assert str(err.value) == message
    with pytest.raises(OdometryError, match="sweep 0: 3 timestamps for"):
        LidarOdometry().register(good, np.zeros(3))
    with pytest.raises(OdometryError, match="no sweeps to register"):
        lidar_poses(iter([]))
    with pytest.raises(OdometryError, match="min range 5.0 m must be >= 0 and below"):
        LidarOdometry(max_range_m=5.0, min_range_m=5.0)
    # a refused sweep leaves the odometry as it was: the next one goes on
    odometry = LidarOdometry()
    odometry.register(good)
    with pytest.raises(OdometryError, match="sweep 1: "):
        odometry.register(good[:3])
    np.testing.assert_allclose(odometry.register(good)[:3, 3], 0.0, atol=0.05)
    assert odometry.count == 3


def test_the_command_writes_the_mount_it_is_given(tmp_path, capsys):
    bag, out = tmp_path / "clouds.mcap", tmp_path / "posed.mcap"
    write_clouds(bag)
    assert main(["odometry", str(bag), "--out", str(out), "--quiet",
                 "--T-base-lidar", "0.5,0,1.7,0,0,0,1"]) == 0
    line = capsys.readouterr().out
    assert line.startswith(f"{out}: 6 clouds, KISS-ICP path ") and line.count("\n") == 1
    assert "on /odom and /tf, T_base_lidar from argument" in line
    reader = BagReader(out)
    np.testing.assert_allclose(reader.T_base_lidar, make_transform(t=(0.5, 0.0, 1.7)))
    assert reader.T_base_lidar_source == "/tf_static"
    assert len(list(reader.frames(points=False))) == 6


def test_without_a_mount_base_link_sits_at_the_lidar(tmp_path):
    bag, out = tmp_path / "clouds.mcap", tmp_path / "posed.mcap"
    write_clouds(bag)
    summary = add_lidar_odometry(bag, out, progress=False)
    assert summary["T_base_lidar_source"].startswith("identity")
    reader = BagReader(out)
    np.testing.assert_array_equal(reader.T_base_lidar, np.eye(4))
    assert reader.base_frame == "base_link" and reader.lidar_frame == "lidar"


def run_cli(capsys, *args: str) -> str:
    """Run `occ-forecast odometry ARGS`, expecting exit status 2; return its one stderr line."""
    assert main(["odometry", "--quiet", *args]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1
    assert captured.err.startswith("occ-forecast odometry: error: ")
    return captured.err[len("occ-forecast odometry: error: "):-1]


def test_a_bag_that_has_poses_is_refused(drive, tmp_path, capsys):
    sim = drive[0]
    out = str(tmp_path / "out.mcap")
    assert run_cli(capsys, str(sim), "--out", out) == (
        f"{sim}: '/odom' already holds 30 nav_msgs/msg/Odometry messages (the bag has "
        "odometry); write the LiDAR odometry to another topic with odom_topic= (command "
        "line: --odom-topic)")
    tf_only = tmp_path / "tf_only.mcap"
    copy_without(sim, tf_only, topics=("/odom",))
    assert run_cli(capsys, str(tf_only), "--out", out) == (
        f"{tf_only}: /tf already carries odom -> base_link (the bag has poses); name other "
        "frames with odom_frame= and base_frame= (command line: --odom-frame, --base-frame)")
    assert not (tmp_path / "out.mcap").exists()


def test_a_base_frame_with_a_parent_is_refused(tmp_path, capsys):
    bag = tmp_path / "clouds.mcap"
    up = make_transform(t=(0.0, 0.0, 0.3))
    write_clouds(bag, static=[("base_footprint", "base_link", up), ("base_link", "lidar", up)])
    assert run_cli(capsys, str(bag), "--out", str(tmp_path / "o.mcap")) == (
        f"{bag}: 'base_link' already hangs below 'base_footprint' on /tf_static; name the top "
        "of the vehicle's frames with base_frame= (command line: --base-frame base_footprint)")
    write_clouds(bag, tf=[("map", "base_link", up)])
    assert run_cli(capsys, str(bag), "--out", str(tmp_path / "o.mcap")) == (
        f"{bag}: 'base_link' already has the parent 'map' on /tf; name another vehicle frame "
        "with base_frame= (command line: --base-frame)")


def test_empty_clouds_are_named(tmp_path, capsys):
    empty_topic = tmp_path / "empty_topic"
    writer = Writer(empty_topic, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    writer.add_connection("/points", CLOUD_TYPE, typestore=jazzy_typestore())
    writer.close()
    assert run_cli(capsys, str(empty_topic), "--out", str(tmp_path / "o.mcap")) == (
        f"{empty_topic}: cloud topic '/points' has no messages: no sweeps to register")
    bag = tmp_path / "clouds.mcap"
    write_clouds(bag, empty_from=3)
    assert run_cli(capsys, str(bag), "--out", str(tmp_path / "o.mcap")) == (
        f"{bag}: cloud 3 on '/points' (stamp 1700000000300000000 ns): no finite points (an "
        "empty sweep)")
    assert not (tmp_path / "o.mcap").exists()
