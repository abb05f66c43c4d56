"""Shared pieces of the node tests: a tiny checkpoint, a synthetic street bag, and
starting / stopping ROS processes with bounded waits (never leaving one behind)."""
from __future__ import annotations

import functools
import json
import os
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from occ_forecast_ros.ros.session import stop_process

REPO = Path(__file__).resolve().parents[1]
PYTHON = str(REPO / ".venv" / "bin" / "python") if (REPO / ".venv" / "bin" / "python").exists() \
    else sys.executable
FORECASTER = [PYTHON, "-m", "occ_forecast_ros.ros.node"]
# The lidar sits 1.7 m above base_link; the street's ground is z = 0 in odom.
LIDAR_HEIGHT = 1.7
# On a loaded machine big clouds over UDP loopback can push a reliable odometry or TF
# sample out of the socket buffer; Fast DDS repairs it at its next heartbeat (up to 3 s).
# Tests that count every cloud let a cloud wait that long for its pose and mount.
PATIENT_WAITS = ("-p", "odom_wait_s:=5.0", "-p", "tf_timeout_s:=5.0")


def tiny_config():
    from occ_forecast_ros.config import Config, GridConfig, HorizonConfig, ModelConfig

    return Config(name="tiny-e2e", grid=GridConfig((-12.0, 12.0), (-12.0, 12.0), (-2.0, 2.0), 0.5),
                  horizon=HorizonConfig(3, 2, 0.1, 0.1, 0.03),
                  model=ModelConfig(encoder_widths=(4, 4, 4, 4, 4), encoder_layers=(1, 1, 1, 1, 1),
                                    decoder_widths=(4, 4)))


def make_checkpoint(path: Path, config=None, density_bias: float = 0.2) -> Path:
    """An untrained OccupancyNet of a tiny config, saved like a trained one. The output
    biases are raised to density_bias so that the untrained net predicts some density
    everywhere (rays stop, voxels pass the threshold) instead of ReLU zeros."""
    import torch

    from occ_forecast_ros.checkpoint import save_checkpoint
    from occ_forecast_ros.model import OccupancyNet

    torch.manual_seed(0)
    config = config or tiny_config()
    model = OccupancyNet(config)
    with torch.no_grad():
        model.skip.bias.fill_(density_bias)
    save_checkpoint(path, model, config)
    return path


def street_scan(T_odom_lidar: np.ndarray, azimuth_count: int = 450,
                half_width: float = 6.0) -> np.ndarray:
    """(N, 3) float32 returns, lidar frame, of a VLP-16 pattern in a straight street
    (ground z = 0, walls at y = +-half_width in odom); rays hitting nothing are dropped."""
    from occ_forecast_ros import sensors

    vlp = sensors.get_sensor("vlp16")
    elev = vlp.elevations_rad
    az = np.arange(azimuth_count) * 2 * np.pi / azimuth_count
    e, a = np.meshgrid(elev, az, indexing="ij")
    d_l = np.stack([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)], -1).reshape(-1, 3)
    R, o = T_odom_lidar[:3, :3], T_odom_lidar[:3, 3]
    d = d_l @ R.T
    with np.errstate(divide="ignore", invalid="ignore"):
        t_ground = np.where(d[:, 2] < 0, -o[2] / d[:, 2], np.inf)
        t_wall = np.where(d[:, 1] > 0, (half_width - o[1]) / d[:, 1],
                          np.where(d[:, 1] < 0, (-half_width - o[1]) / d[:, 1], np.inf))
    t = np.minimum(t_ground, t_wall)
    keep = np.isfinite(t) & (t < 60.0) & (t > 0.5)
    return (d_l[keep] * t[keep, None]).astype(np.float32)


def T_base_lidar() -> np.ndarray:
    T = np.eye(4)
    T[2, 3] = LIDAR_HEIGHT
    return T


def write_street_bag(path: Path, n_frames: int = 30, rate_hz: float = 10.0, speed: float = 5.0,
                     start_ns: int = 1_700_000_000_000_000_000, lidar_frame: str = "lidar",
                     mount: list | None = None, odom_topic: str | None = "/odom") -> list[int]:
    """A rosbag2 (mcap) of a car driving along the street: /points, the pose (2x the cloud
    rate) on odom_topic and /tf (odom -> base_link), and the mount on /tf_static.
    mount: the static chain (parent, child, T_parent_child) from base_link to lidar_frame,
    in order; default one link base_link -> lidar_frame, LIDAR_HEIGHT up. odom_topic None:
    the pose is on /tf only. Returns the cloud stamps."""
    from occ_forecast_ros.bagio import BagWriter

    mount = mount or [("base_link", lidar_frame, T_base_lidar())]
    T_mount = functools.reduce(np.matmul, [T for _, _, T in mount], np.eye(4))
    stamps = []
    with BagWriter(path, overwrite=True) as bag:
        bag.write_tf_static(start_ns, mount)
        period_ns = int(1e9 / rate_hz)
        for k in range(2 * n_frames):
            stamp = start_ns + k * period_ns // 2
            T = np.eye(4)
            T[0, 3] = speed * (stamp - start_ns) * 1e-9
            bag.write_pose(odom_topic, stamp, T, linear_velocity=(speed, 0, 0))
            if k % 2 == 0:
                pts = street_scan(T @ T_mount)
                bag.write_cloud("/points", stamp, lidar_frame,
                                {"x": pts[:, 0], "y": pts[:, 1], "z": pts[:, 2]})
                stamps.append(stamp)
    return stamps


def node_command(checkpoint: Path, *ros_args: str, params_file: str | None = None,
                 extrinsic: str = "parameters") -> list[str]:
    """The node with these test settings; a params_file goes first so -p overrides it.
    extrinsic "parameters": the mount given as lidar_xyz for clouds in frame `lidar`
    (what node_publish.py sends, without TF); "tf": no mount parameters at all."""
    first = ["--params-file", params_file] if params_file else []
    mount = (["-p", "extrinsic_source:=parameters", "-p", "lidar_frame:=lidar",
              "-p", f"lidar_xyz:=[0.0, 0.0, {LIDAR_HEIGHT}]"] if extrinsic == "parameters"
             else ["-p", "extrinsic_source:=tf"])
    return [*FORECASTER, "--ros-args", *first, "-p", f"checkpoint:={checkpoint}", "-p", "device:=cpu",
            *mount, "-r", "~/input/pointcloud:=/points", "-r", "~/input/odometry:=/odom",
            *ros_args]


@contextmanager
def ros_context(env: dict[str, str], name: str = "test_client"):
    """An rclpy node (and its executor) in this process on the ROS graph of `env` (the
    isolated domain of the processes under test)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    keys = ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID", "RMW_IMPLEMENTATION")
    saved = {k: os.environ.get(k) for k in keys}
    os.environ.update({k: env[k] for k in keys})
    context = rclpy.context.Context()
    rclpy.init(context=context)
    node = rclpy.create_node(name, context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        yield node, executor
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def wait_until_active(env: dict[str, str], proc: subprocess.Popen, timeout: float) -> bool:
    """Whether the node reaches the lifecycle state `active` (asked through ~/get_state)."""
    from occ_forecast_ros.ros.lifecycle_client import LifecycleClient

    with ros_context(env, "wait_active") as (node, executor):
        return LifecycleClient(node, executor).wait_for_state(
            "active", timeout, alive=lambda: proc.poll() is None)


def start(cmd: list[str], env: dict[str, str], log: Path) -> subprocess.Popen:
    """Start a process in its own process group, output to `log`."""
    fh = open(log, "w")
    return subprocess.Popen(cmd, env=env, stdout=fh, stderr=subprocess.STDOUT, cwd=REPO,
                            start_new_session=True)


def stop(proc: subprocess.Popen, timeout: float = 10.0) -> int | None:
    """SIGINT (clean rclpy shutdown), then SIGKILL after timeout; returns the exit code."""
    return stop_process(proc, timeout)


def wait_for_file(path: Path, proc: subprocess.Popen, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if path.exists():
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.1)
    return False


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError(f"no VmRSS for pid {pid}")


def read_json(path: Path) -> dict:
    return json.loads(path.read_text())
