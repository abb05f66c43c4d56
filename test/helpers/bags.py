"""Small bags written by hand, and checks of the bags the simulator and converters write."""
from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from occ_forecast_ros import sensors
from occ_forecast_ros.io.bags import BagReader, BagWriter
from occ_forecast_ros.io.pointcloud2 import stamp_to_ns
from occ_forecast_ros.io.transforms import (make_transform, matrix_to_quat, odometry_to_matrix,
                                            transform_to_matrix)

# The lidar sits 1.7 m above base_link; the street's ground is z = 0 in odom.
LIDAR_HEIGHT = 1.7


def T_base_lidar() -> np.ndarray:
    """Return the default mount: LIDAR_HEIGHT straight above base_link."""
    return make_transform(t=(0.0, 0.0, LIDAR_HEIGHT))


def street_scan(T_odom_lidar: np.ndarray, azimuth_count: int = 450,
                half_width: float = 6.0) -> np.ndarray:
    """
    Return (N, 3) float32 returns, lidar frame, of a VLP-16 pattern in a straight street.

    Ground z = 0, walls at y = +-half_width in odom; rays hitting nothing are dropped.
    """
    elev = sensors.get_sensor("vlp16").elevations_rad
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


def write_street_bag(path: Path, n_frames: int = 30, rate_hz: float = 10.0, speed: float = 5.0,
                     start_ns: int = 1_700_000_000_000_000_000, lidar_frame: str = "lidar",
                     mount: list | None = None, odom_topic: str | None = "/odom",
                     base_z: float = 0.0) -> list[int]:
    """
    Write a rosbag2 (mcap) of a car driving along the street.

    It holds /points, the pose (2x the cloud rate) on odom_topic and /tf
    (odom -> base_link), and the mount on /tf_static.
    mount: the static chain (parent, child, T_parent_child) from base_link to lidar_frame,
    in order; default one link base_link -> lidar_frame, LIDAR_HEIGHT up. odom_topic None:
    the pose is on /tf only. base_z: base_link's height above the road (LIDAR_HEIGHT with an
    identity mount: base_link at the LiDAR, as SLAM tools put it). Returns the cloud stamps.
    """
    mount = mount or [("base_link", lidar_frame, T_base_lidar())]
    T_mount = functools.reduce(np.matmul, [T for _, _, T in mount], np.eye(4))
    stamps = []
    with BagWriter(path, overwrite=True) as bag:
        bag.write_tf_static(start_ns, mount)
        period_ns = int(1e9 / rate_hz)
        for k in range(2 * n_frames):
            stamp = start_ns + k * period_ns // 2
            T = make_transform(t=(speed * (stamp - start_ns) * 1e-9, 0.0, base_z))
            bag.write_pose(odom_topic, stamp, T, linear_velocity=(speed, 0, 0))
            if k % 2 == 0:
                pts = street_scan(T @ T_mount)
                bag.write_cloud("/points", stamp, lidar_frame,
                                {"x": pts[:, 0], "y": pts[:, 1], "z": pts[:, 2]})
                stamps.append(stamp)
    return stamps


def assert_tf_carries_odometry(reader: BagReader) -> None:
    """
    Assert that /tf carries the same vehicle pose as /odom.

    odom -> base_link, one transform per odometry message, same stamps (what the
    simulator and every converter write).
    """
    odom = {stamp_to_ns(m.header.stamp): (m.header.frame_id, m.child_frame_id,
                                          odometry_to_matrix(m))
            for _, m in reader.messages(reader.odom_topic)}
    tf = {}
    for _, msg in reader.messages("/tf"):
        for ts in msg.transforms:
            tf[stamp_to_ns(ts.header.stamp)] = (ts.header.frame_id, ts.child_frame_id,
                                                transform_to_matrix(ts.transform))
    assert sorted(tf) == sorted(odom) and odom
    for stamp, (parent, child, T) in odom.items():
        assert tf[stamp][:2] == (parent, child) == ("odom", "base_link")
        np.testing.assert_allclose(tf[stamp][2], T, atol=1e-9)


def odometry_message(types, header, child_frame_id: str, T: np.ndarray):
    """Build a nav_msgs/Odometry of pose ``T`` (4x4, at rest) from a rosbags typestore's types."""
    q = matrix_to_quat(T[:3, :3])
    zero = types["geometry_msgs/msg/Vector3"](0.0, 0.0, 0.0)
    return types["nav_msgs/msg/Odometry"](
        header=header, child_frame_id=child_frame_id,
        pose=types["geometry_msgs/msg/PoseWithCovariance"](
            pose=types["geometry_msgs/msg/Pose"](
                position=types["geometry_msgs/msg/Point"](*T[:3, 3]),
                orientation=types["geometry_msgs/msg/Quaternion"](*q)),
            covariance=np.zeros(36)),
        twist=types["geometry_msgs/msg/TwistWithCovariance"](
            twist=types["geometry_msgs/msg/Twist"](linear=zero, angular=zero),
            covariance=np.zeros(36)))
