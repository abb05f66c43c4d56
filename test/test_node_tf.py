"""
The node takes its LiDAR mount from /tf_static and (optionally) its pose from /tf.

Over real DDS: `occ-forecast replay` publishes a bag's TF into a node started with no
extrinsic parameters, and this process records what comes out.
"""
from __future__ import annotations

import subprocess
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from helpers.bags import LIDAR_HEIGHT, write_street_bag
from helpers.checkpoints import make_checkpoint
from helpers.configs import node_config
from helpers.node import PATIENT_WAITS, all_forecasts_in, node_command, replay
from helpers.processes import start, stop
from helpers.ros_env import isolated_ros_env, ros_context, spin_until, wait_until_active
from occ_forecast_ros.io.bags import BagReader
from occ_forecast_ros.convert.argoverse2 import convert_argoverse2
from occ_forecast_ros.convert.kitti import convert_kitti
from occ_forecast_ros.ros.lifecycle_client import LifecycleClient
from occ_forecast_ros.ros.recorder import ForecastRecorder
from occ_forecast_ros.io.transforms import make_transform, matrix_to_quat, rotation_exp, yaw_only

SPEED = 5.0  # m/s along x in odom, as write_street_bag drives
START_NS = 1_700_000_000_000_000_000
# A mount reached through two static links, neither the default lidar frame: base_link
# -> roof_rack (forward, up, turned left) -> os_sensor (a little further up, turned back).
MOUNT = [("base_link", "roof_rack", make_transform(rotation_exp([0, 0, 0.3]), (0.8, 0.1, 1.2))),
         ("roof_rack", "os_sensor", make_transform(rotation_exp([0, 0, -0.1]), (0.1, -0.05, 0.45)))]
T_BASE_SENSOR = MOUNT[0][2] @ MOUNT[1][2]


@contextmanager
def recording(env: dict[str, str], node: subprocess.Popen, node_log: Path, n_output: int):
    """
    Wait for the node to be active and yield (client node, executor, recorder of its outputs).

    Once the node is active, the outputs matched.
    """
    assert wait_until_active(env, node, 90), node_log.read_text()
    with ros_context(env) as (client, executor):
        recorder = ForecastRecorder(client, "/forecaster", n_output)
        spin_until(executor, lambda: client.count_publishers("/forecaster/output/bev/horizon"), 30)
        yield client, executor, recorder


def replay_through_node(tmp_path: Path, ckpt: Path, bag: Path, n_clouds: int, n_output: int,
                        *params: str):
    """
    Replay ``bag`` into a node (TF mount, reliable input) and record every forecast.

    Returns (the recorder's snapshot, the replay's output, the node's log file), after the
    node has stopped cleanly.
    """
    env = isolated_ros_env()
    node_log = tmp_path / "node.log"
    extra = [a for p in params for a in ("-p", p)]
    node = start(node_command(ckpt, *extra, "-p", "input_qos:=reliable", *PATIENT_WAITS,
                              extrinsic="tf"), env, node_log)
    try:
        with recording(env, node, node_log, n_output) as (_, executor, recorder):
            out = replay(env, bag, executor)
            spin_until(executor, lambda: all_forecasts_in(recorder, n_clouds), 60)
            rec = recorder.snapshot()
        assert node.poll() is None, node_log.read_text()
    finally:
        code = stop(node)
    assert code == 0, node_log.read_text()
    return rec, out, node_log


def last_input_status(recorder: ForecastRecorder) -> dict:
    diags = recorder.snapshot().diagnostics
    return diags[-1]["forecaster: input"] if diags else {}


def buffer_status(recorder: ForecastRecorder) -> dict:
    diags = recorder.snapshot().diagnostics
    return diags[-1]["forecaster: buffer"] if diags else {}


def mount_values(text: str) -> tuple[np.ndarray, np.ndarray]:
    """'xyz X Y Z quat_xyzw QX QY QZ QW' (the node's mount_<frame> diagnostic) -> (xyz, q)."""
    words = text.split()
    assert words[0] == "xyz" and words[4] == "quat_xyzw", text
    return np.array(words[1:4], float), np.array(words[5:9], float)


def check_grids_placed(grids, stamps: list[int], T_base_lidar: np.ndarray, grid,
                       road_below_lidar: float | None = None, atol: float = 1e-4) -> None:
    """
    Check that each grid's origin is the level pose of its reference frame at its stamp.

    Each grid's origin = the level pose of the reference frame at its stamp, times the
    grid's lower corner: at odometry x mount, turned by the LiDAR's yaw (grid.frame
    "sensor") or by base_link's heading ("level"; "level_base" also lowered by the
    LiDAR's height above the road: road_below_lidar, default the mount's height above
    base_link).
    """
    assert grids
    for g in grids:
        assert g.stamp_ns in stamps and g.frame_id == "odom"
        T_odom_base = make_transform(t=(SPEED * (g.stamp_ns - START_NS) * 1e-9, 0.0,
                                        0.0 if road_below_lidar is None else road_below_lidar))
        T_ref = yaw_only(T_odom_base @ T_base_lidar)
        if grid.frame in ("level", "level_base"):
            T_ref = make_transform(yaw_only(T_odom_base)[:3, :3], T_ref[:3, 3])
        if grid.frame == "level_base":
            T_ref[2, 3] -= T_base_lidar[2, 3] if road_below_lidar is None else road_below_lidar
        expected = T_ref @ make_transform(t=(grid.x_range[0], grid.y_range[0], 0.0))
        np.testing.assert_allclose(g.origin_xyz, expected[:3, 3], atol=atol)
        q = matrix_to_quat(expected[:3, :3])
        assert (np.allclose(g.origin_quat_xyzw, q, atol=1e-5)
                or np.allclose(g.origin_quat_xyzw, -q, atol=1e-5))


@pytest.mark.parametrize("frame", ["sensor", "level", "level_base"])
def test_mount_through_a_static_chain_from_the_replayed_tf_static(tmp_path: Path, frame: str):
    config = node_config()
    config = config.replace(grid=replace(config.grid, frame=frame))
    ckpt = make_checkpoint(tmp_path / "tiny.pt", config)
    bag = tmp_path / "chain"
    stamps = write_street_bag(bag, n_frames=20, lidar_frame="os_sensor", mount=MOUNT)
    rec, out, node_log = replay_through_node(tmp_path, ckpt, bag, len(stamps),
                                             config.horizon.n_output, "occupancy_threshold:=0.1")
    assert "/tf_static" in out and "/tf" in out
    assert len(rec.horizon) >= 5, node_log.read_text()
    for k in (1, 2):
        check_grids_placed(rec.bev[k], stamps, T_BASE_SENSOR, config.grid)
    check_grids_placed(rec.horizon, stamps, T_BASE_SENSOR, config.grid)
    # The horizon grid is the cell-wise maximum of the per-step grids (no discount), -1
    # where nothing was observed, on the same level plane.
    per_step = {k: {g.stamp_ns: g.data for g in rec.bev[k]} for k in (1, 2)}
    compared = 0
    for h in rec.horizon:
        if h.stamp_ns in per_step[1] and h.stamp_ns in per_step[2]:
            np.testing.assert_array_equal(h.data, np.maximum(per_step[1][h.stamp_ns],
                                                             per_step[2][h.stamp_ns]))
            compared += 1
        assert (h.data == -1).any() and (h.data > 0).any()
    assert compared >= 4
    inp = rec.diagnostics[-1]["forecaster: input"]
    assert inp["extrinsic_source"] == "tf base_link -> cloud frame_id"
    assert inp["pose_source"] == "topic ~/input/odometry"
    assert int(inp["bad_transform_missing"]) == 0 and int(inp["bad_unknown_frame"]) == 0
    xyz, _ = mount_values(inp["mount_os_sensor"])
    np.testing.assert_allclose(xyz, T_BASE_SENSOR[:3, 3], atol=1e-4)
    if frame == "level_base":  # base_link is on the road: the mount is kept
        assert inp["sensor_height"] == f"{T_BASE_SENSOR[2, 3]:.2f} m (tf)"


def test_base_link_at_the_lidar_puts_the_grid_on_the_estimated_road(tmp_path: Path):
    """SLAM-style TF (base_link = the LiDAR): the level_base grid still sits on the road."""
    config = node_config()
    config = config.replace(grid=replace(config.grid, frame="level_base"))
    ckpt = make_checkpoint(tmp_path / "tiny.pt", config)
    bag = tmp_path / "slam"
    stamps = write_street_bag(bag, n_frames=20, mount=[("base_link", "lidar", np.eye(4))],
                              base_z=LIDAR_HEIGHT)
    rec, _, node_log = replay_through_node(tmp_path, ckpt, bag, len(stamps),
                                           config.horizon.n_output)
    inp = rec.diagnostics[-1]["forecaster: input"]
    height, _, source = inp["sensor_height"].partition(" m ")
    assert source == "(ground estimate)" and float(height) == pytest.approx(LIDAR_HEIGHT, abs=0.05)
    assert inp["sensor_height_tf"] == "0.00 m"
    assert float(inp["road_fraction"]) > 0.1  # the grid holds the street's road
    assert "the grid counts z from the road" in node_log.read_text()
    # The grids lie on the road (odom z = 0), not at base_link (1.7 m up).
    check_grids_placed(rec.horizon, stamps, np.eye(4), config.grid,
                       road_below_lidar=LIDAR_HEIGHT, atol=0.05)


def test_base_link_facing_backwards_turns_the_grid_to_the_travel(tmp_path: Path):
    """SLAM-style TF with the LiDAR's x backwards: the grids face the direction of travel."""
    config = node_config()
    config = config.replace(grid=replace(config.grid, frame="level_base"))
    ckpt = make_checkpoint(tmp_path / "tiny.pt", config)
    bag = tmp_path / "backwards"
    stamps = write_street_bag(bag, n_frames=20, speed=-SPEED, base_z=LIDAR_HEIGHT,
                              mount=[("base_link", "lidar", np.eye(4))])
    rec, _, node_log = replay_through_node(tmp_path, ckpt, bag, len(stamps),
                                           config.horizon.n_output)
    inp = rec.diagnostics[-1]["forecaster: input"]
    assert (inp["grid_up"], inp["grid_heading"]) == ("odometry", "travel")
    assert abs(float(inp["heading_offset"].split()[0])) == pytest.approx(180.0)
    assert abs(float(inp["travel_vs_base_link"].split()[0])) == pytest.approx(180.0, abs=0.5)
    assert float(inp["odometry_tilt"].split()[0]) < 0.25
    assert "base_link's x does not point forward" in node_log.read_text()
    # Once the motion is known, each grid is turned half a turn from base_link, on the road.
    late = [g for g in rec.horizon if g.stamp_ns >= stamps[10]]
    assert late
    for g in late:
        T_ref = make_transform(rotation_exp([0.0, 0.0, np.pi]),
                               (-SPEED * (g.stamp_ns - START_NS) * 1e-9, 0.0, 0.0))
        expected = T_ref @ make_transform(t=(config.grid.x_range[0], config.grid.y_range[0], 0.0))
        np.testing.assert_allclose(g.origin_xyz, expected[:3, 3], atol=0.05)
        q = matrix_to_quat(expected[:3, :3])
        assert (np.allclose(g.origin_quat_xyzw, q, atol=1e-4)
                or np.allclose(g.origin_quat_xyzw, -q, atol=1e-4))


def test_pose_from_tf_only_and_a_mount_that_never_comes(tmp_path: Path):
    config = node_config()
    ckpt = make_checkpoint(tmp_path / "tiny.pt", config)
    tf_only = tmp_path / "tf_only"
    stamps = write_street_bag(tf_only, n_frames=20, odom_topic=None)
    # Later on the same road: clouds in a frame that no transform ever names.
    ghost = tmp_path / "ghost"
    write_street_bag(ghost, n_frames=10, odom_topic=None, lidar_frame="ghost_lidar",
                     mount=MOUNT, start_ns=START_NS + 10_000_000_000)
    env = isolated_ros_env()
    node_log = tmp_path / "node.log"
    node = start(node_command(ckpt, "-p", "odometry_source:=tf", "-p", "occupancy_threshold:=0.1",
                              "-p", "input_qos:=reliable", *PATIENT_WAITS, extrinsic="tf"),
                 env, node_log)
    try:
        with recording(env, node, node_log, config.horizon.n_output) as (_, executor, recorder):
            out = replay(env, tf_only, executor)
            assert "/odom" not in out  # the bag has none
            spin_until(executor, lambda: all_forecasts_in(recorder, len(stamps)), 60)
            forecasts = len(recorder.snapshot().horizon)
            replay(env, ghost, executor)
            assert spin_until(executor, lambda: int(last_input_status(recorder).get(
                "bad_transform_missing", 0)) >= 10, 60), last_input_status(recorder)
            rec = recorder.snapshot()
        assert node.poll() is None, "the node died:\n" + node_log.read_text()
        with ros_context(env) as (client, executor):
            assert LifecycleClient(client, executor).get_state() == "active"
    finally:
        code = stop(node)
    log = node_log.read_text()
    assert code == 0, log
    assert forecasts >= 5, log
    check_grids_placed(rec.horizon, stamps, make_transform(t=(0.0, 0.0, LIDAR_HEIGHT)), config.grid)
    inp = rec.diagnostics[-1]["forecaster: input"]
    assert inp["pose_source"] == "tf odom -> base_link"
    assert int(inp["bad_transform_missing"]) == 10  # every ghost cloud, none of the others
    assert int(inp["bad_no_odometry"]) == 0
    assert len(rec.horizon) == forecasts  # nothing came of the ghost clouds
    # Throttled: ten skipped clouds within a second, one or two lines.
    assert 1 <= log.count("no mount base_link -> ghost_lidar") <= 3, log


@pytest.fixture(scope="module")
def converted_bags(tmp_path_factory, shared_data) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("converted")
    convert_kitti(shared_data / "kitti_odometry_seq00", out / "kitti.mcap", progress=False)
    convert_argoverse2(shared_data / "argoverse2_sensor_log", out / "av2.mcap", progress=False)
    return {"velodyne": out / "kitti.mcap", "up_lidar": out / "av2.mcap"}


def test_converted_kitti_and_argoverse2_mounts_resolve_from_tf_static(tmp_path, converted_bags):
    ckpt = make_checkpoint(tmp_path / "tiny.pt")
    env = isolated_ros_env()
    node_log = tmp_path / "node.log"
    node = start(node_command(ckpt, "-p", "input_qos:=reliable", *PATIENT_WAITS, extrinsic="tf"),
                 env, node_log)
    try:
        with recording(env, node, node_log, 2) as (_, executor, recorder):
            mounts = {}
            for frame, bag in converted_bags.items():
                replay(env, bag, executor)
                key = f"mount_{frame}"
                assert spin_until(executor, lambda: key in last_input_status(recorder), 30), \
                    node_log.read_text()
                mounts[frame] = last_input_status(recorder)[key]
            spin_until(executor, lambda: int(buffer_status(recorder)["frames_buffered"]) >= 8, 30)
            rec = recorder.snapshot()
        assert node.poll() is None, node_log.read_text()
    finally:
        code = stop(node)
    assert code == 0, node_log.read_text()
    buffered = int(rec.diagnostics[-1]["forecaster: buffer"]["frames_buffered"])
    bad = {k: v for k, v in rec.diagnostics[-1]["forecaster: input"].items()
           if k.startswith("bad_")}
    assert buffered == 6 + 2, bad  # every KITTI scan and AV2 sweep got its pose and mount
    assert int(rec.diagnostics[-1]["forecaster: input"]["bad_transform_missing"]) == 0
    for frame, bag in converted_bags.items():
        # The node's look-up of the replayed /tf_static against bagio's reading of the bag.
        T = BagReader(bag).T_base_lidar
        xyz, q_got = mount_values(mounts[frame])
        np.testing.assert_allclose(xyz, T[:3, 3], atol=1e-4)
        q = matrix_to_quat(T[:3, :3])
        assert np.allclose(q_got, q, atol=1e-4) or np.allclose(q_got, -q, atol=1e-4)
    assert mounts["velodyne"].startswith("xyz 0.0000 0.0000 1.7300")
