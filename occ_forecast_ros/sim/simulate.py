"""
Write a simulated drive as a rosbag2.

The bag holds clouds, odometry (/odom and /tf), the LiDAR mount and ground truth.
"""
from __future__ import annotations

import dataclasses
import shutil
import time
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import CompressionFormat, CompressionMode, Reader, StoragePlugin, Writer
from tqdm import tqdm

from ..io.bags import BagError, BagWriter
from ..io.pointcloud2 import jazzy_typestore
from ..io.transforms import invert, make_transform
from ..sensors import SensorModel
from .lidar import GROUND_TRUTH_MARGIN, simulate_sweep
from .markers import (GROUND_TRUTH_STATIC_TOPIC, GROUND_TRUTH_TOPIC, MARKER_ARRAY_TYPE,
                      primitives_to_markers)
from .rig import draw_rig
from .world import BLOCK, Primitives, World

START_STAMP_NS = 1_700_000_000_000_000_000  # 2023-11-14T22:13:20Z: an arbitrary, fixed epoch
LIDAR_FRAME = "lidar"
BASE_FRAME = "base_link"


def simulate(out: str | Path, seed: int = 0, duration_s: float = 60.0,
             sensor: SensorModel | str | None = "vlp32c", rate_hz: float = 10.0,
             max_range: float | None = None, azimuth_count: int | None = None,
             compress: bool = True, overwrite: bool = False, progress: bool = True,
             world: str = "street", mount_height: float | str = 1.85,
             mount_yaw_deg: float | str = 0.0, mount_tilt_deg: float | str = 0.0,
             base_height: float | str = 0.0, ground_relief_m: float = 0.0) -> dict:
    """
    Simulate `duration_s` seconds of driving at `rate_hz` sweeps per second into the bag `out`.

    out: a rosbag2 folder, or a path ending in ".mcap" for a single mcap file.
    world: "street" or "mixed" (World.generate's layout).
    sensor, mount_height (m), mount_yaw_deg, mount_tilt_deg: a value, or "random" to draw it
    from the seed (sim/rig.py); the mount goes on /tf_static.
    base_height: where the bag puts base_link: that high above the road (0: on it, as
    REP 105 has it), or "sensor": at the LiDAR (an identity mount, as SLAM and LiDAR
    odometry tools write it). The sweeps are the same whatever it is; only /odom, /tf
    and /tf_static change.
    ground_relief_m: the ground's height varies by this much (standard deviation,
    World.generate), the ego still driving on z = 0; 0: the plane.
    compress: zstd-compress the mcap chunks (what keeps the bundled bags small).
    Deterministic: the same arguments give a byte-identical bag. Returns a summary dict
    (frames, points, objects, seconds per frame).
    """
    if duration_s <= 0 or rate_hz <= 0:
        raise ValueError(f"duration ({duration_s} s) and rate ({rate_hz} Hz) must be positive")
    model, mount = draw_rig(seed, sensor, mount_height, mount_yaw_deg, mount_tilt_deg)
    if azimuth_count is not None:
        model = dataclasses.replace(model, azimuth_count=int(azimuth_count))
    T_base_lidar = mount.T_base_lidar()
    # base_link as written (base') in the vehicle's base_link on the road (base).
    T_base_written = (T_base_lidar.copy() if base_height == "sensor"
                      else make_transform(t=(0.0, 0.0, float(base_height))))
    layout = world
    world = World.generate(seed, duration_s, rate_hz, layout=layout,
                           ground_relief_m=ground_relief_m)
    period_ns = int(round(1e9 / rate_hz))
    stamps = START_STAMP_NS + period_ns * np.arange(world.n_frames, dtype=np.int64)
    t_start = time.perf_counter()
    n_points = 0
    lo = np.floor(world.ego_xy.min(axis=0) / BLOCK - 3) * BLOCK
    hi = np.ceil(world.ego_xy.max(axis=0) / BLOCK + 3) * BLOCK
    out = Path(out)
    if out.exists() and not overwrite:
        raise BagError(f"{out}: exists already (use --overwrite)")
    # Written uncompressed into a folder first, then rewritten with zstd chunks (BagWriter
    # has no compression option).
    staging = out.with_name(out.name + ".uncompressed") if compress else out
    with BagWriter(staging, overwrite=True if compress else overwrite) as bag:
        bag.write_tf_static(int(stamps[0]), [(BASE_FRAME, LIDAR_FRAME,
                                              invert(T_base_written) @ T_base_lidar)])
        slab = (lo[0], lo[1], hi[0], hi[1]) if world.ground_tiles is None else None
        bag.write(GROUND_TRUTH_STATIC_TOPIC, MARKER_ARRAY_TYPE,
                  primitives_to_markers(world.static, int(stamps[0]), GROUND_TRUTH_MARGIN, slab,
                                        world.ground_tiles, float(world.relief[:, 3].sum())),
                  int(stamps[0]))
        moving = _moving_only(world)
        frames = range(world.n_frames)
        for k in tqdm(frames, desc=f"simulate {Path(out).name}", unit="frame",
                      disable=not progress):
            stamp = int(stamps[k])
            yaw_rate = (float(np.gradient(np.unwrap(world.ego_yaw), world.times_s)[k])
                        if world.n_frames > 1 else 0.0)
            bag.write_pose("/odom", stamp, world.T_odom_base(k) @ T_base_written,
                           child_frame_id=BASE_FRAME,
                           linear_velocity=(world.ego_speed[k], 0.0, 0.0),
                           angular_velocity=(0.0, 0.0, yaw_rate))
            rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x1DA7, k]))
            cols = simulate_sweep(world, k, model, T_base_lidar, rng, max_range=max_range)
            n_points += len(cols["x"])
            bag.write_cloud("/points", stamp, LIDAR_FRAME, cols)
            bag.write(GROUND_TRUTH_TOPIC, MARKER_ARRAY_TYPE,
                      primitives_to_markers(moving(k), stamp, GROUND_TRUTH_MARGIN), stamp)
    if compress:
        compress_bag(staging, out)
    elapsed = time.perf_counter() - t_start
    return {"frames": world.n_frames, "points": n_points, "sensor": model.name,
            "rate_hz": rate_hz, "world": layout,
            "mount_height_m": mount.height, "mount_yaw_deg": mount.yaw_deg,
            "mount_tilt_deg": mount.tilt_deg, "base_height": base_height,
            "seconds_per_frame": elapsed / world.n_frames, **world.info}


def _moving_only(world: World):
    """Return a function k -> Primitives of the moving agents at frame k."""
    empty = np.zeros((0, 5)), np.zeros(0, np.int64), np.zeros(0, np.int64)

    def at(k: int) -> Primitives:
        boxes = np.array([[a.xy[k, 0], a.xy[k, 1], a.size[2] / 2, *a.size, a.yaw[k]]
                          for a in world.agents]).reshape(-1, 7)
        return Primitives(boxes, np.array([a.cls for a in world.agents], np.int64),
                          np.array([a.obj_id for a in world.agents], np.int64), *empty)
    return at


def compress_bag(src: Path, dst: Path) -> None:
    """
    Rewrite the rosbag2 folder src as dst (folder, or single ".mcap" file) with zstd mcap chunks.

    Messages are copied as raw CDR bytes in their recorded order, so the content (and the
    byte-for-byte determinism) is unchanged; src is removed afterwards.
    """
    single = dst.suffix == ".mcap"
    folder = dst.with_name(dst.name + ".partial") if single else dst
    for p in (folder, dst):
        if p.is_dir():
            shutil.rmtree(p)
        elif p.exists():
            p.unlink()
    with Reader(src) as reader:
        writer = Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP)
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        with writer:
            conns = {c.id: writer.add_connection(c.topic, c.msgtype, typestore=jazzy_typestore(),
                                                 offered_qos_profiles=c.ext.offered_qos_profiles)
                     for c in reader.connections}
            for conn, stamp, raw in reader.messages():
                writer.write(conns[conn.id], stamp, raw)
    if single:
        (folder / f"{folder.name}.mcap").rename(dst)
        shutil.rmtree(folder)
    shutil.rmtree(src)
