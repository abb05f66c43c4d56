"""
Poses for a bag that has none: KISS-ICP LiDAR odometry written beside the original messages.

``add_lidar_odometry`` reads every cloud of a bag in time order, registers it with
estimation/lidar_odometry.LidarOdometry (KISS-ICP) and writes a new bag holding every
original message unchanged (same topics, types, bag timestamps) plus, at each cloud's
header stamp, the vehicle pose both ways a robot publishes it: nav_msgs/Odometry on
odom_topic (twist from the step to the previous cloud, in base_link) and
odom -> base_link on /tf.

Frames. KISS-ICP gives T_odom_lidar with the first sweep at the identity; the pose
written is T_odom_base_k = T_base_lidar @ P_k @ inv(T_base_lidar), so base_link starts
at the odom origin and T_odom_base_k @ T_base_lidar = T_base_lidar @ P_k is the LiDAR's
pose. T_base_lidar is the bag's /tf_static chain from base_frame to the cloud frame
where it has one, else the T_base_lidar argument, else the identity (base_link then
sits at the LiDAR; estimation/ground finds the road height from the scans). In the last
two cases the mount goes on /tf_static too, linking base_frame to the root of the cloud
frame's static tree, so the output has the whole chain.

Each sweep is taken as instantaneous at its stamp (no per-point times are read), the
way the rest of the package treats a sweep. A bag that already has poses (a message on
odom_topic, or odom_frame -> base_frame on /tf) is refused rather than given a second,
conflicting set, as is a base_frame that already has a parent frame.
"""
from __future__ import annotations

import heapq
import logging
import time
from pathlib import Path
from typing import Any, Iterator

import numpy as np
from tqdm import tqdm

from ..estimation.lidar_odometry import LidarOdometry, OdometryError
from ..io.bags import (DEFAULT_ODOM_TOPIC, TF_STATIC_TOPIC, TF_TOPIC, TF_TYPE, BagError,
                       BagReader, BagWriter, _tf_chain)
from ..io.pointcloud2 import PointCloudError, jazzy_typestore, read_points, stamp_to_ns
from ..io.transforms import invert, rotation_log

log = logging.getLogger(__name__)

DEFAULT_ODOM_FRAME = "odom"
DEFAULT_BASE_FRAME = "base_link"
SOURCE_TF_STATIC = TF_STATIC_TOPIC
SOURCE_ARGUMENT = "argument"
SOURCE_IDENTITY = "identity (no mount: base_link at the LiDAR)"
SOURCE_SAME_FRAME = "identity (the cloud frame is base_frame)"


def _root(edges: dict[str, tuple[str, np.ndarray]], frame: str) -> str:
    """Return the top of frame's static tree (frame itself when it has no parent)."""
    seen = {frame}
    while frame in edges and edges[frame][0] not in seen:
        frame = edges[frame][0]
        seen.add(frame)
    return frame


def _refuse_existing_poses(reader: BagReader, odom_topic: str, odom_frame: str,
                           base_frame: str, edges: dict[str, tuple[str, np.ndarray]]) -> None:
    """Raise BagError when the bag already has poses, or base_frame already has a parent."""
    topics = reader.topics()
    msgtype, count = topics.get(odom_topic, ("", 0))
    if count:
        others = sorted(t for t, (typ, n) in topics.items()
                        if typ == msgtype and n and t != odom_topic)
        also = f", also on {', '.join(others)}" if others else ""
        raise BagError(f"{reader.name}: {odom_topic!r} already holds {count} {msgtype} "
                       f"messages (the bag has odometry{also}); write the LiDAR odometry to "
                       "another topic with odom_topic= (command line: --odom-topic)")
    if base_frame in edges:
        parent = edges[base_frame][0]
        raise BagError(f"{reader.name}: {base_frame!r} already hangs below {parent!r} on "
                       f"/tf_static; name the top of the vehicle's frames with base_frame= "
                       f"(command line: --base-frame {_root(edges, base_frame)})")
    tf_type, tf_count = topics.get(TF_TOPIC, ("", 0))
    if tf_type != TF_TYPE or not tf_count:
        return
    for _, msg in reader.messages(TF_TOPIC):
        for ts in msg.transforms:
            parent, child = ts.header.frame_id.lstrip("/"), ts.child_frame_id.lstrip("/")
            if child != base_frame:
                continue
            if parent == odom_frame:
                raise BagError(
                    f"{reader.name}: /tf already carries {odom_frame} -> {base_frame} (the bag "
                    "has poses); name other frames with odom_frame= and base_frame= (command "
                    "line: --odom-frame, --base-frame)")
            raise BagError(f"{reader.name}: {base_frame!r} already has the parent {parent!r} "
                           "on /tf; name another vehicle frame with base_frame= (command "
                           "line: --base-frame)")


def _refuse_unknown_types(reader: BagReader) -> None:
    """Raise BagError naming the topics of types the writer cannot serialize."""
    known = jazzy_typestore().types
    unknown = sorted(f"{topic} ({msgtype})" for topic, (msgtype, count) in reader.topics().items()
                     if count and msgtype not in known)
    if unknown:
        raise BagError(f"{reader.name}: cannot copy messages of types outside ROS 2 Jazzy's "
                       f"standard set: {', '.join(unknown)}")


def _mount(reader: BagReader, edges: dict[str, tuple[str, np.ndarray]], base: str, lidar: str,
           T_base_lidar: np.ndarray | None) -> tuple[np.ndarray, str, tuple | None]:
    """(T_base_lidar, its source, the /tf_static entry to add or None)."""
    if base == lidar:
        return np.eye(4), SOURCE_SAME_FRAME, None
    chain = _tf_chain(edges, base, lidar)
    if chain is not None:
        if T_base_lidar is not None and not np.allclose(chain, T_base_lidar, atol=1e-6):
            log.warning("%s: /tf_static gives T_%s_%s; the T_base_lidar argument, which "
                        "differs, is not used", reader.name, base, lidar)
        return chain, SOURCE_TF_STATIC, None
    T, source = (np.eye(4), SOURCE_IDENTITY) if T_base_lidar is None else \
        (T_base_lidar, SOURCE_ARGUMENT)
    root = _root(edges, lidar)
    T_root_lidar = _tf_chain(edges, root, lidar)
    return T, source, (base, root, T @ invert(T_root_lidar))


def _messages_in_time_order(reader: BagReader) -> Iterator[tuple[int, str, str, Any]]:
    """(bag timestamp ns, topic, type, message) of every message of the bag, oldest first."""
    topics = sorted((t, typ) for t, (typ, n) in reader.topics().items() if n)

    def tagged(topic: str, msgtype: str):
        for stamp, msg in reader.messages(topic):
            yield stamp, topic, msgtype, msg

    # One reader per topic, merged by timestamp (ties keep the topic order).
    return heapq.merge(*(tagged(t, typ) for t, typ in topics), key=lambda item: item[0])


def _twist(T_prev: np.ndarray | None, T: np.ndarray, dt_s: float) -> dict:
    """Linear and angular velocity in the child frame from the step since T_prev."""
    if T_prev is None or dt_s <= 0:
        return {}
    return {"linear_velocity": T[:3, :3].T @ (T[:3, 3] - T_prev[:3, 3]) / dt_s,
            "angular_velocity": rotation_log(T_prev[:3, :3].T @ T[:3, :3]) / dt_s}


def add_lidar_odometry(in_bag, out_bag, *, cloud_topic: str | None = None,
                       odom_topic: str = DEFAULT_ODOM_TOPIC,
                       odom_frame: str = DEFAULT_ODOM_FRAME,
                       base_frame: str = DEFAULT_BASE_FRAME, T_base_lidar=None,
                       overwrite: bool = False, progress: bool = True,
                       **odometry_kwargs) -> dict:
    """
    Write out_bag: every message of in_bag, plus KISS-ICP poses on odom_topic and /tf.

    in_bag: any bag BagReader opens; cloud_topic: its PointCloud2 topic (found when there
    is one). out_bag: a rosbag2 folder, or a path ending in .mcap. T_base_lidar: (4, 4),
    the mount where the bag's /tf_static has no chain base_frame -> cloud frame.
    odometry_kwargs go to LidarOdometry (max_range_m, min_range_m, voxel_size_m, threads).
    Returns a summary: clouds, path length (m, base_link), the T_base_lidar source,
    seconds. Raises BagError for a bag that cannot be read or already has poses, and
    OdometryError naming the cloud that cannot be registered.
    """
    t_start = time.perf_counter()
    odom_frame, base_frame = odom_frame.lstrip("/"), base_frame.lstrip("/")
    if not odom_frame or not base_frame or odom_frame == base_frame:
        raise BagError(f"odom frame {odom_frame!r} and base frame {base_frame!r} must be two "
                       "different, non-empty names")
    if not odom_topic.startswith("/") or odom_topic in (TF_TOPIC, TF_STATIC_TOPIC):
        raise BagError(f"odometry topic {odom_topic!r} must be a topic name such as /odom, "
                       "other than /tf and /tf_static")
    if T_base_lidar is not None:
        T_base_lidar = np.asarray(T_base_lidar, dtype=np.float64).reshape(4, 4)
    # The bag's own odometry is not read (so several Odometry topics do not stop it, nor
    # lead to a hint about --odom-topic, which names the output here); odom_topic holding
    # messages already is refused below.
    reader = BagReader(in_bag, cloud_topic=cloud_topic, read_poses=False)
    out_path = Path(out_bag)
    if any(out_path.resolve() == p.resolve() for p in reader.paths):
        raise BagError(f"{out_path}: the output would replace the bag being read")
    if odom_topic == reader.cloud_topic:
        raise BagError(f"{reader.name}: the odometry topic {odom_topic!r} is the cloud topic")
    if not reader.frame_count:
        raise BagError(f"{reader.name}: cloud topic {reader.cloud_topic!r} has no messages: "
                       "no sweeps to register")
    edges = reader._static_edges()
    _refuse_existing_poses(reader, odom_topic, odom_frame, base_frame, edges)
    _refuse_unknown_types(reader)
    odometry = LidarOdometry(**odometry_kwargs)

    first = reader.messages(reader.cloud_topic)
    try:
        _, cloud = next(first)
    finally:
        first.close()
    lidar_frame = cloud.header.frame_id.lstrip("/")
    first_stamp = stamp_to_ns(cloud.header.stamp)
    T_mount, source, static_entry = _mount(reader, edges, base_frame, lidar_frame, T_base_lidar)
    T_lidar_base = invert(T_mount)

    clouds, path_m = 0, 0.0
    T_prev, stamp_prev = None, 0
    bar = tqdm(total=reader.frame_count, desc=f"KISS-ICP {Path(reader.paths[0]).name}",
               unit="cloud", disable=not progress)
    try:
        with BagWriter(out_path, overwrite=overwrite) as out:
            if static_entry is not None:
                out.write_tf_static(first_stamp, [static_entry])
            for bag_stamp, topic, msgtype, msg in _messages_in_time_order(reader):
                if topic == reader.cloud_topic:
                    stamp = stamp_to_ns(msg.header.stamp)
                    where = f"cloud {clouds} on {topic!r} (stamp {stamp} ns)"
                    if msg.header.frame_id.lstrip("/") != lidar_frame:
                        raise BagError(f"{reader.name}: {where} is in frame "
                                       f"{msg.header.frame_id!r}, earlier clouds in "
                                       f"{lidar_frame!r}")
                    try:
                        xyz, _ = read_points(msg)
                    except PointCloudError as exc:
                        raise BagError(f"{reader.name}: {where}: {exc}") from None
                    try:
                        T_odom_lidar = odometry.register(xyz)
                    except OdometryError as exc:
                        reason = str(exc).partition(": ")[2] or str(exc)
                        raise OdometryError(f"{reader.name}: {where}: {reason}") from None
                    T = T_mount @ T_odom_lidar @ T_lidar_base
                    out.write_pose(odom_topic, stamp, T, frame_id=odom_frame,
                                   child_frame_id=base_frame,
                                   **_twist(T_prev, T, (stamp - stamp_prev) * 1e-9))
                    if T_prev is not None:
                        path_m += float(np.linalg.norm(T[:3, 3] - T_prev[:3, 3]))
                    T_prev, stamp_prev = T, stamp
                    clouds += 1
                    bar.update()
                out.write(topic, msgtype, msg, bag_stamp)
    finally:
        bar.close()
    return {"bag": str(out_path), "clouds": clouds, "cloud_topic": reader.cloud_topic,
            "odom_topic": odom_topic, "path_length_m": path_m, "T_base_lidar_source": source,
            "seconds": time.perf_counter() - t_start}
