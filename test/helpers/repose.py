"""The same log with other poses: its odometry frame tilted, or base_link moved to the LiDAR."""
from __future__ import annotations

import heapq
from pathlib import Path

import numpy as np

from occ_forecast_ros.io.bags import (ODOM_TYPE, TF_STATIC_TOPIC, TF_TOPIC, TF_TYPE, BagReader,
                                      BagWriter, odometry_msg, tf_msg)
from occ_forecast_ros.io.pointcloud2 import stamp_to_ns
from occ_forecast_ros.io.transforms import (invert, make_transform, odometry_to_matrix,
                                            transform_to_matrix)

from .poses import rot_x, rot_z


def tilt(deg: float, azimuth_deg: float = 30.0) -> np.ndarray:
    """(4, 4) a rotation by deg about a level axis at azimuth_deg: roll and pitch both."""
    a = np.radians(azimuth_deg)
    return make_transform(rot_z(a) @ rot_x(np.radians(deg)) @ rot_z(-a))


def repose_bag(src: Path, dst: Path, *, tilt_deg: float = 0.0, base_yaw_deg: float | None = None,
               max_frames: int | None = None, skip_topics: tuple[str, ...] = (),
               T_new_odom: np.ndarray | None = None) -> Path:
    """
    Write src's messages to dst with other poses; the clouds stay as they are.

    tilt_deg: the odometry frame turned by tilt(tilt_deg), as a SLAM that started on a
    slope or a pitched LiDAR's odometry would have it. base_yaw_deg: base_link moved to
    the LiDAR and yawed by that much about its z (T_base_lidar = Rz(-yaw)), as a SLAM tool
    whose LiDAR x does not face forward writes it; None: the mount as it is.
    max_frames: only the messages up to the stamp of that many clouds. The sensor's pose
    in the world (T_world_sensor) is unchanged up to the tilt. T_new_odom: (4, 4) the
    odometry frame's rotation instead of tilt(tilt_deg).
    """
    reader = BagReader(src)
    T_base_lidar = reader.T_base_lidar
    base, lidar = reader.base_frame, reader.lidar_frame
    R = tilt(tilt_deg) if T_new_odom is None else np.asarray(T_new_odom, np.float64)
    if base_yaw_deg is None:
        T_move = np.eye(4)  # base_link' = base_link
        mount = T_base_lidar
    else:  # base_link' at the LiDAR, yawed: T_base_base' = T_base_lidar @ Rz(yaw)
        T_move = T_base_lidar @ make_transform(rot_z(np.radians(base_yaw_deg)))
        mount = invert(T_move) @ T_base_lidar
    end_ns = None
    if max_frames is not None:
        stamps = [stamp_to_ns(c.header.stamp) for _, c in reader.messages(reader.cloud_topic)]
        end_ns = stamps[min(max_frames, len(stamps)) - 1]
    streams = []
    for topic, (msgtype, _) in reader.topics().items():
        if topic in skip_topics:
            continue
        streams.append(_tagged(reader, topic, msgtype))
    with BagWriter(dst, overwrite=True, compress=True) as out:
        for t, _, topic, msgtype, msg in heapq.merge(*streams, key=lambda m: (m[0], m[2], m[1])):
            if end_ns is not None and t > end_ns and topic != TF_STATIC_TOPIC:
                continue
            if msgtype == ODOM_TYPE:
                msg = odometry_msg(stamp_to_ns(msg.header.stamp),
                                   R @ odometry_to_matrix(msg) @ T_move, msg.header.frame_id,
                                   msg.child_frame_id)
            elif msgtype == TF_TYPE:
                msg = _tf(msg, topic, R, T_move, mount, base, lidar)
            out.write(topic, msgtype, msg, t)
    return dst


def _tagged(reader: BagReader, topic: str, msgtype: str):
    for i, (t, msg) in enumerate(reader.messages(topic)):
        yield t, i, topic, msgtype, msg


def _tf(msg, topic: str, R: np.ndarray, T_move: np.ndarray, mount: np.ndarray, base: str,
        lidar: str):
    entries = []
    for ts in msg.transforms:
        parent, child = ts.header.frame_id, ts.child_frame_id
        T = transform_to_matrix(ts.transform)
        if topic == TF_TOPIC and child.lstrip("/") == base:
            T = R @ T @ T_move
        elif topic == TF_STATIC_TOPIC and (parent.lstrip("/"), child.lstrip("/")) == (base, lidar):
            T = mount
        entries.append((parent, child, T))
    return tf_msg(stamp_to_ns(msg.transforms[0].header.stamp) if msg.transforms else 0, entries)
