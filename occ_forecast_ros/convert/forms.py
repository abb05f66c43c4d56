"""
The same log in the other forms real logs come in: fewer sweeps, thinner sweeps, other poses.

A real drive reaches the package as a LiDAR driver records it (every sweep at 10 Hz, in
the sensor's own density, base_link on the road) or as a SLAM tool leaves it: keyframes
every few sweeps, voxel-downsampled, base_link at the LiDAR with its x wherever the LiDAR's
points, in an odometry frame that starts at the first pose. ``rewrite_bag`` writes a bag in
any of those forms from one recording, so that a checkpoint or a design is scored on each
(tools/real_forms.py, ``make real-forms``) and the tests can show that a form changes
nothing it should not (test/test_orientation.py).

Every message is copied in time order; the clouds keep their stamps and frame; only what
a form names changes:

- ``cloud_every``: keep every k-th cloud (keyframes); the poses stay at their rate.
- ``thin_to``: voxel-downsample each kept cloud to about that many returns
  (``voxel_thin``: the first return of each occupied cube, the cube's edge chosen per
  cloud), as a SLAM keyframe's map is.
- ``T_new_odom``: the odometry frame turned by this rotation, as a SLAM that started on a
  slope or a pitched LiDAR's odometry would have it (the sensor's pose in the world is
  unchanged up to it).
- ``base_yaw_deg``: base_link moved to the LiDAR and turned by that much about its z (so
  T_base_lidar = Rz(-yaw)), as a SLAM tool whose LiDAR's x does not face forward writes it.
"""
from __future__ import annotations

import heapq
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from ..core.thinning import voxel_thin
from ..io.bags import (CLOUD_TYPE, ODOM_TYPE, TF_STATIC_TOPIC, TF_TOPIC, TF_TYPE, BagReader,
                       BagWriter, odometry_msg, tf_msg)
from ..io.pointcloud2 import read_points, stamp_to_ns, to_rosbags_cloud
from ..io.transforms import invert, make_transform, odometry_to_matrix, transform_to_matrix


def rotation_z(yaw_rad: float) -> np.ndarray:
    """(4, 4) a rotation by yaw_rad about z."""
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    return make_transform(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]))


def rewrite_bag(src: str | Path, dst: str | Path, *, cloud_every: int = 1,
                thin_to: int | None = None, T_new_odom: np.ndarray | None = None,
                base_yaw_deg: float | None = None, max_clouds: int | None = None,
                skip_topics: tuple[str, ...] = (), overwrite: bool = True,
                compress: bool = False) -> Path:
    """
    Write src's messages to dst in another form (see the module docstring); returns dst.

    max_clouds: only the messages up to the stamp of the max_clouds-th cloud (of src, before
    cloud_every). skip_topics: topics left out (ground truth, say). compress: zstd chunks
    (a third of the size, several times the time to write).
    """
    if cloud_every < 1:
        raise ValueError(f"cloud_every = {cloud_every} must be >= 1")
    reader = BagReader(src)
    T_base_lidar = reader.T_base_lidar
    base, lidar = reader.base_frame, reader.lidar_frame
    R = np.eye(4) if T_new_odom is None else np.asarray(T_new_odom, np.float64)
    if base_yaw_deg is None:
        T_move, mount = np.eye(4), T_base_lidar
    else:  # base_link' at the LiDAR, turned: T_base_base' = T_base_lidar @ Rz(yaw)
        T_move = T_base_lidar @ rotation_z(np.radians(base_yaw_deg))
        mount = invert(T_move) @ T_base_lidar
    end_ns = None
    if max_clouds is not None:
        stamps = [stamp_to_ns(c.header.stamp) for _, c in reader.messages(reader.cloud_topic)]
        end_ns = stamps[min(max_clouds, len(stamps)) - 1]
    streams = [_tagged(reader, topic, msgtype) for topic, (msgtype, _) in reader.topics().items()
               if topic not in skip_topics]
    clouds_seen = 0
    with BagWriter(dst, overwrite=overwrite, compress=compress) as out:
        for t, _, topic, msgtype, msg in heapq.merge(*streams, key=lambda m: (m[0], m[2], m[1])):
            if end_ns is not None and t > end_ns and topic != TF_STATIC_TOPIC:
                continue
            if topic == reader.cloud_topic and msgtype == CLOUD_TYPE:
                clouds_seen += 1
                if (clouds_seen - 1) % cloud_every:
                    continue
                if thin_to is not None:
                    msg = _thinned(msg, thin_to)
            elif msgtype == ODOM_TYPE:
                msg = odometry_msg(stamp_to_ns(msg.header.stamp),
                                   R @ odometry_to_matrix(msg) @ T_move, msg.header.frame_id,
                                   msg.child_frame_id)
            elif msgtype == TF_TYPE:
                msg = _tf(msg, topic, R, T_move, mount, base, lidar)
            out.write(topic, msgtype, msg, t)
    return Path(dst)


def _tagged(reader: BagReader, topic: str, msgtype: str
            ) -> Iterator[tuple[int, int, str, str, Any]]:
    for i, (t, msg) in enumerate(reader.messages(topic)):
        yield t, i, topic, msgtype, msg


def _thinned(cloud, target: int):
    names = [f.name for f in cloud.fields if f.name not in ("x", "y", "z")]
    xyz, fields = read_points(cloud, names)
    keep = voxel_thin(xyz, target)
    columns = {"x": xyz[keep, 0], "y": xyz[keep, 1], "z": xyz[keep, 2]}
    columns.update({name: np.asarray(v)[keep] for name, v in fields.items()})
    return to_rosbags_cloud(stamp_to_ns(cloud.header.stamp), cloud.header.frame_id, columns)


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
