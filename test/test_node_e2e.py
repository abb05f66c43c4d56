"""
End to end over Fast DDS: a replayed bag through a running forecaster node.

`occ-forecast replay` feeds a bag to a running forecaster node while a separate
subscriber process checks every output topic.
"""
from __future__ import annotations

import json
import os
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from rcl_interfaces.srv import DescribeParameters, GetParameters
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import PointCloud2

from helpers.bags import write_street_bag
from helpers.checkpoints import make_checkpoint
from helpers.configs import node_config
from helpers.node import node_command, start_probe
from helpers.processes import PYTHON, read_json, start, stop
from helpers.ros_env import isolated_ros_env, ros_context, wait_until_active
from occ_forecast_ros.ros.conversions import stamp_to_ns
from occ_forecast_ros.ros.replay import parse_remaps

FLOAT32 = 7


def field_names(fields) -> list[str]:
    return [f[0] for f in fields]


def check_declared_parameters(env: dict[str, str]) -> None:
    """
    Ask the running node (parameter services) for descriptors and values.

    Ranges and descriptions are declared, the parameter file is loaded and -p overrides it.
    """
    with ros_context(env, "param_check") as (node, executor):
        def call(srv_type, name, request):
            client = node.create_client(srv_type, f"/forecaster/{name}")
            assert client.wait_for_service(timeout_sec=30), name
            future = client.call_async(request)
            executor.spin_until_future_complete(future, timeout_sec=30)
            assert future.done(), name
            return future.result()

        names = ["occupancy_threshold", "max_rays", "lidar_xyz", "device", "checkpoint"]
        desc = call(DescribeParameters, "describe_parameters",
                    DescribeParameters.Request(names=names))
        by_name = {d.name: d for d in desc.descriptors}
        thr = by_name["occupancy_threshold"]
        assert thr.read_only and thr.description
        fp_range = thr.floating_point_range[0]
        assert (fp_range.from_value, fp_range.to_value) == (0.0, 1.0)
        assert by_name["max_rays"].integer_range[0].to_value == 10_000_000
        assert "auto" in by_name["device"].additional_constraints
        values = call(GetParameters, "get_parameters", GetParameters.Request(names=names)).values
        got = dict(zip(names, values))
        assert got["occupancy_threshold"].double_value == pytest.approx(0.1)  # -p over the file
        assert got["max_rays"].integer_value == 20000  # from the parameter file
        assert list(got["lidar_xyz"].double_array_value) == [0.0, 0.0, 1.7]


def test_replayed_bag_gives_every_output(tmp_path: Path):
    config = node_config()
    ckpt = make_checkpoint(tmp_path / "tiny.pt", config)
    bag = tmp_path / "street"
    stamps = write_street_bag(bag, n_frames=30)
    env = isolated_ros_env()
    probe_out = tmp_path / "probe.json"
    procs = []
    try:
        node_log = tmp_path / "node.log"
        # An explicit parameter file (the node then loads no default one); -p after it wins.
        node = start(node_command(ckpt, "-p", "occupancy_threshold:=0.1", "-p", "backend:=auto",
                                  params_file="config/forecaster.param.yaml"), env, node_log)
        procs.append(node)
        assert wait_until_active(env, node, 90), node_log.read_text()
        check_declared_parameters(env)
        probe = start_probe(env, probe_out, tmp_path / "probe.log", 90, procs)
        replay = subprocess.run(
            [PYTHON, "-m", "occ_forecast_ros.cli", "replay", str(bag), "--wait-subscribers", "30"],
            env=env, capture_output=True, text=True, timeout=90, cwd=Path(__file__).parents[1])
        assert replay.returncode == 0, replay.stderr
        # 30 clouds, 60 odometry and as many /tf, 1 /tf_static
        assert "published 151 messages" in replay.stdout, replay.stdout
        assert probe.wait(timeout=90) == 0, (tmp_path / "probe.log").read_text()
        assert node.poll() is None, node_log.read_text()
    finally:
        codes = [stop(p) for p in procs]
    assert codes[0] == 0, node_log.read_text()  # clean shutdown on SIGINT

    rec = read_json(probe_out)
    bag_stamps = set(stamps)
    assert sorted(rec["input_stamps_ns"]) == stamps  # the probe saw every replayed cloud
    occ = rec["occupancy"]
    assert len(occ) >= 10, f"only {len(occ)} forecasts from 30 clouds"
    occ_stamps = [m["stamp_ns"] for m in occ]
    per_topic = {"occupancy": occ_stamps,
                 "future_points": [m["stamp_ns"] for m in rec["future_points"]],
                 **{f"bev/t_{k}": [g["stamp_ns"] for g in v] for k, v in rec["bev"].items()}}
    forecast_stamps = set().union(*map(set, per_topic.values()))
    assert forecast_stamps <= bag_stamps  # every output carries the stamp of an input cloud
    assert min(forecast_stamps) >= stamps[2]  # three inputs needed
    for topic, got in per_topic.items():
        # One message per forecast and topic, in order. Outputs are keep-last-1: on a busy
        # machine a subscriber may miss one, never more than that here.
        assert got == sorted(set(got)), topic
        assert len(got) >= len(forecast_stamps) - 1, (topic, len(got), len(forecast_stamps))
    times = {round(t, 4) for t in config.horizon.output_times_s}
    for m in occ:
        assert m["frame_id"] == "odom"
        assert field_names(m["fields"]) == ["x", "y", "z", "t", "probability"]
        assert all(f[2] == FLOAT32 and f[3] == 1 for f in m["fields"])
        assert m["n"] > 0 and m["finite"]
        assert set(m["t_values"]) <= times
        assert 0.1 < m["probability_min"] and m["probability_max"] <= 1.0

    pts = rec["future_points"]
    for m in pts:
        assert m["frame_id"] == "odom"
        assert field_names(m["fields"]) == ["x", "y", "z", "t"]
        assert all(f[2] == FLOAT32 for f in m["fields"])
        assert m["n"] > 0 and m["finite"] and set(m["t_values"]) <= times

    z, y, x = config.grid.shape_zyx
    assert sorted(rec["bev"]) == ["1", "2"]
    for k, grids in rec["bev"].items():
        for g in grids:
            assert g["frame_id"] == "odom"
            assert (g["width"], g["height"], g["n"]) == (x, y, x * y)
            assert g["resolution"] == pytest.approx(config.grid.voxel_size)
            assert -1 <= g["min"] and g["max"] <= 100
            # Beyond the street walls (|y| > 6 m) nothing was observed; the street was.
            assert 0 < g["unknown"] < x * y
            qx, qy, qz, qw = g["origin_quat_xyzw"]
            assert abs(qz) < 1e-6 and abs(qw) == pytest.approx(1.0)  # driving along +x
            assert g["origin_xyz"][1] == pytest.approx(-12.0)
            t0 = (g["stamp_ns"] - stamps[0]) * 1e-9
            assert g["origin_xyz"][0] == pytest.approx(5.0 * t0 - 12.0, abs=1e-3)

    assert len(rec["processing_ms"]) >= len(occ) - 1
    assert all(np.isfinite(rec["processing_ms"])) and min(rec["processing_ms"]) > 0
    assert rec["n_diagnostics"] >= 2
    diag = rec["diagnostics"][-1]
    # The bag's stamps (2023) replayed without /clock are not the node's clock's: no
    # latency is told from them, and /diagnostics says why instead of years of latency.
    latency = diag["forecaster: latency"]
    assert rec["latency_ms"] == []
    assert latency["_message"] == ("n/a: input stamps are not this clock's (replay without "
                                   "/clock?)") and latency["_level"] == "1"
    assert latency["latency_ms_p95"] == "" and float(latency["clock_offset_s"]) > 3e7
    assert int(latency["stamps_off_clock"]) >= 1 and latency["sim_time"] == "False"
    # backend / precision auto (the parameter file's defaults): the engine it measured, the CPU
    assert latency["engine"].split()[0] in ("torch", "openvino", "onnxruntime")
    assert latency["engine_reason"].startswith(latency["engine"])
    assert "ms" in latency["engine_times"] and latency["cpu"]
    assert set(diag) == {"forecaster: latency", "forecaster: input", "forecaster: buffer",
                         "forecaster: self-check"}
    # Each arriving sweep scored the forecast made for its time (0.1 or 0.2 s before) on
    # its own rays, beside the paper's ray tracing over that forecast's past sweeps.
    check = diag["forecaster: self-check"]
    assert int(check["checks"]) >= 5 and 0.1 <= float(check["horizon_s"]) <= 0.2
    assert np.isfinite(float(check["model_l1_m"])) and np.isfinite(float(check["ratio"]))
    assert 0.0 <= float(check["ray_tracing_l1_m"]) < 2.0  # a static street, 0.5 m per sweep
    assert ("worse than the past scans" in check["_message"]) == (float(check["ratio"]) > 1)
    # Best-effort input (the default sensor-data QoS) may lose a few clouds of ~90 kB
    # (two UDP fragments each) on a busy machine; the probe's reliable copy saw all 30.
    assert 24 <= int(diag["forecaster: input"]["clouds"]) <= 30
    assert int(diag["forecaster: input"]["forecasts"]) == len(forecast_stamps)
    assert int(diag["forecaster: input"]["bad_malformed_cloud"]) == 0


def test_replay_remap_loop_and_clock(tmp_path: Path):
    with pytest.raises(ValueError, match="FROM:=TO"):
        parse_remaps(["/points=/x"])
    bag = tmp_path / "short"
    stamps = write_street_bag(bag, n_frames=5)  # 0.5 s of bag time
    env = isolated_ros_env()
    clouds, clocks = [], []
    qos = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
    with ros_context(env, "replay_check") as (node, executor):
        node.create_subscription(PointCloud2, "/lidar/points",
                                 lambda m: clouds.append((time.monotonic(),
                                                          stamp_to_ns(m.header.stamp))), qos)
        node.create_subscription(Clock, "/clock", lambda m: clocks.append(stamp_to_ns(m.clock)),
                                 qos)
        replay = start([PYTHON, "-m", "occ_forecast_ros.cli", "replay", str(bag), "--rate", "2",
                        "--loop", "--clock", "--remap", "/points:=/lidar/points",
                        "--wait-subscribers", "30"], env, tmp_path / "replay.log")
        try:
            end = time.monotonic() + 60
            while len(clouds) < 16 and time.monotonic() < end and replay.poll() is None:
                executor.spin_once(timeout_sec=0.05)
        finally:
            stop(replay)
    assert len(clouds) >= 16, (tmp_path / "replay.log").read_text()
    got = [s for _, s in clouds]
    assert got[:5] == stamps and got[5:10] == stamps  # looped, stamps as in the bag
    # /clock follows bag time (odometry runs 0.05 s past the last cloud).
    assert len(clocks) > 10 and min(clocks) >= stamps[0] and max(clocks) <= stamps[-1] + 50_000_000
    assert "deprecated" not in (tmp_path / "replay.log").read_text()


def test_replay_restamps_and_writes_its_summary(tmp_path: Path):
    """What ros/session.py reads back from the replay process: counts, shift, play time."""
    bag = tmp_path / "short"
    stamps = write_street_bag(bag, n_frames=5)
    env = isolated_ros_env()
    clouds = []
    qos = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
    summary = tmp_path / "replay.json"
    with ros_context(env, "restamp_check") as (node, executor):
        node.create_subscription(PointCloud2, "/points",
                                 lambda m: clouds.append(stamp_to_ns(m.header.stamp)), qos)
        replay = start([PYTHON, "-m", "occ_forecast_ros.cli", "replay", str(bag), "--restamp",
                        "--wait-subscribers", "30", "--summary", str(summary)], env,
                       tmp_path / "replay.log")
        try:
            end = time.monotonic() + 60
            while replay.poll() is None and time.monotonic() < end:
                executor.spin_once(timeout_sec=0.05)
            for _ in range(20):  # what is still in flight
                executor.spin_once(timeout_sec=0.05)
        finally:
            stop(replay)
    assert replay.returncode == 0, (tmp_path / "replay.log").read_text()
    result = json.loads(summary.read_text())
    assert result["published"]["/points"] == 5 and result["subscribed"] is True
    assert [s - result["stamp_offset_ns"] for s in clouds] == stamps
    # Restamped: the first cloud reads as the wall time it went out at, not the bag's.
    assert abs(clouds[0] - time.time_ns()) < 120e9 and abs(stamps[0] - time.time_ns()) > 1e9
    assert 0.3 < result["play_s"] < 30  # 0.45 s of bag time at 1x
    assert 0 < result["play_cpu_s"] < result["play_s"] * (os.cpu_count() or 1)
