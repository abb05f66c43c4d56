"""Bad input never kills the node; bad start-up fails clearly; parameters and help."""
from __future__ import annotations

import dataclasses
import subprocess
from pathlib import Path

from helpers.checkpoints import make_checkpoint
from helpers.configs import node_config
from helpers.node import FORECASTER, node_command, start_probe
from helpers.processes import REPO, read_json, script_command, start, stop
from helpers.ros_env import isolated_ros_env, wait_until_active
from occ_forecast_ros.ros.node import with_default_params_file
from occ_forecast_ros.ros.outputs import bev_layers


def test_malformed_input_between_good_clouds(tmp_path: Path):
    ckpt = make_checkpoint(tmp_path / "tiny.pt")
    env = isolated_ros_env()
    probe_out, sent_out = tmp_path / "probe.json", tmp_path / "sent.json"
    node_log = tmp_path / "node.log"
    procs = []
    try:
        node = start(node_command(ckpt, "-p", "occupancy_threshold:=0.1"), env, node_log)
        procs.append(node)
        assert wait_until_active(env, node, 90), node_log.read_text()
        probe = start_probe(env, probe_out, tmp_path / "probe.log", 120, procs)
        pub = subprocess.run(script_command("node_publish", "bad", "--out", str(sent_out)),
                             env=env, capture_output=True, text=True, timeout=120, cwd=REPO)
        assert pub.returncode == 0, pub.stdout + pub.stderr
        assert probe.wait(timeout=60) == 0, (tmp_path / "probe.log").read_text()
        assert node.poll() is None, "the node died:\n" + node_log.read_text()
    finally:
        codes = [stop(p) for p in procs]
    log = node_log.read_text()
    assert codes[0] == 0, log

    sent, rec = read_json(sent_out), read_json(probe_out)
    forecast_stamps = {m["stamp_ns"] for m in rec["occupancy"]}
    # An empty cloud, and clouds whose points are (partly or all) NaN, still forecast.
    for case in ("empty", "some_nan", "all_nan"):
        assert sent[case][0] in forecast_stamps, f"no forecast for the {case} cloud"
    # Malformed clouds and clouds in an unknown frame give no forecast at their stamp.
    for case in ("missing_z", "truncated_data", "bad_point_step", "field_past_point",
                 "unknown_frame"):
        assert sent[case][0] not in forecast_stamps, case
    # Forecasts go on after every bad case, right to the end.
    assert max(forecast_stamps) >= sent["good"][-3]
    after_gap = [s for s in forecast_stamps if s > sent["odometry_gap"][-1]]
    assert len(after_gap) >= 3

    inp = rec["diagnostics"][-1]["forecaster: input"]
    buf = rec["diagnostics"][-1]["forecaster: buffer"]
    assert int(inp["bad_malformed_cloud"]) == 4
    assert int(inp["bad_unknown_frame"]) == 1
    assert int(inp["bad_stamp_backwards"]) == 1 and int(buf["history_resets"]) == 1
    assert int(inp["bad_odometry_late"]) >= 3  # the clouds of the 1 s odometry gap
    assert int(inp["bad_no_odometry"]) >= 1  # the NaN pose
    assert int(inp["bad_forecast_failed"]) == 0
    # Warnings are throttled: four malformed clouds within 5 s, fewer lines than that.
    assert 1 <= log.count("malformed cloud") < 4, log
    assert "history reset" in log and "'camera_front' skipped" in log


def test_checkpoint_that_does_not_load_fails_at_start_up(tmp_path: Path):
    env = isolated_ros_env()
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(b"this is not a checkpoint")
    for path, expect in ((garbage, "cannot load checkpoint"),
                         (tmp_path / "missing.pt", "does not exist")):
        r = subprocess.run([*FORECASTER, "--ros-args", "-p", f"checkpoint:={path}"], env=env,
                           capture_output=True, text=True, timeout=60, cwd=REPO)
        assert r.returncode != 0
        assert expect in r.stderr and str(path) in r.stderr, r.stderr


def test_out_of_range_parameter_fails_at_start_up(tmp_path: Path):
    ckpt = make_checkpoint(tmp_path / "tiny.pt")
    env = isolated_ros_env()
    int8 = ("precision int8 needs samples to calibrate on: name a bag of the sensor's drives "
            "(node parameter calibration_bag")
    for arg, name in (("occupancy_threshold:=1.5", "occupancy_threshold"),
                      ("device:=tpu", "device"), ("lidar_rotation:=[0.0, 1.0]", "lidar_rotation"),
                      ("precision:=int8", int8)):
        extra = ["-p", "backend:=auto"] if arg == "precision:=int8" else []
        r = subprocess.run(node_command(ckpt, "-p", arg, *extra), env=env, capture_output=True,
                           text=True, timeout=60, cwd=REPO)
        assert r.returncode != 0 and name in r.stderr, (arg, r.stderr)


def test_help_exits_zero():
    r = subprocess.run([str(REPO / ".venv" / "bin" / "forecaster"), "--help"], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 0
    assert "~/input/pointcloud" in r.stdout and "occupancy_threshold" in r.stdout


def test_default_params_file_goes_first_so_arguments_override_it():
    argv = with_default_params_file(["forecaster", "--ros-args", "-p", "device:=cpu"])
    assert argv[1:3] == ["--ros-args", "--params-file"] and argv[4] == "--"
    assert argv[-3:] == ["--ros-args", "-p", "device:=cpu"]
    given = ["forecaster", "--ros-args", "--params-file", "mine.yaml"]
    assert with_default_params_file(given) == given


def test_bev_columns_use_the_obstacle_band():
    grid = node_config().grid  # z from -2 to 2 m in 0.5 m layers, lidar 1.7 m above base
    mask = bev_layers(grid, 1.7, (0.3, 3.0))
    assert mask.tolist() == [False, True, True, True, True, True, True, False]
    assert bev_layers(grid, 1.7, (-100.0, 100.0)).all()
    assert not bev_layers(grid, 1.7, (10.0, 20.0)).any()
    # In a level_base grid z is already height above base: the band is read as it is.
    base = dataclasses.replace(grid, frame="level_base")
    assert bev_layers(base, 1.7, (0.3, 3.0)).tolist() == [False] * 5 + [True] * 3
    assert bev_layers(base, 1.7, (0.3, 3.0)).tolist() == bev_layers(base, 0.5, (0.3, 3.0)).tolist()
