"""
A folder of LiDAR sweeps (.pcd or KITTI .bin files) -> rosbag2: /points, /odom, /tf, /tf_static.

Input: one sweep per file in the sensor frame, in natural name order (io/scans.py), at a
known rate; optionally a pose file with one pose per sweep (io/pose_files.py: KITTI 3x4
rows or TUM lines), read as T_odom_lidar. Without one, the poses come from the sweeps
themselves (estimation/lidar_odometry.lidar_poses, KISS-ICP: the odom frame is the first
sweep's LiDAR frame). Each sweep is taken as instantaneous: per-point times are not used
for deskewing, so the poses belong to the points as they are written.

Frames written:
  odom -> base_link   /odom (nav_msgs/Odometry) and /tf, one message each per sweep at
      the sweep's stamp: T_odom_base = T_odom_lidar @ inv(T_base_lidar)
  base_link -> frame_id   /tf_static: base_link lies on the road straight below the
      LiDAR, so T_base_lidar is a pure translation (0, 0, h). h is the mount height
      given, else the height above the road estimated from the sweeps
      (estimation/ground.estimate_sensor_height); where the sweeps show too little road
      for an estimate, ConvertError asks for --mount-height.
/points holds x, y, z (float32, the finite points of the file) and, where the file has
one, intensity (as float32), in frame_id.
Stamps: start_stamp_ns + round(k / rate_hz * 1e9) for sweep k. A TUM pose file's stamps
are used instead: as they are, or, when they start before start_stamp_ns (times
relative to the start of the recording), with start_stamp_ns added to each.

The folder is read once per step that needs the sweeps (odometry when there is no pose
file, the ground estimate when there is no mount height, then the writing), one sweep at
a time: memory stays that of one sweep (plus the odometry's local map) however long the
folder is, for the price of reading the files up to three times (a few ms a binary PCD
file; the odometry costs far more).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Iterator

import numpy as np
from tqdm import tqdm

from ..errors import OccForecastError
from ..io.bags import DEFAULT_CLOUD_TOPIC, DEFAULT_ODOM_TOPIC, BagWriter
from ..io.pose_files import read_pose_file
from ..io.scans import read_scan, scan_files
from ..io.transforms import invert, make_transform

BASE_FRAME = "base_link"
ODOM_FRAME = "odom"
DEFAULT_FRAME_ID = "lidar"
DEFAULT_START_STAMP_NS = 1_000_000_000
POSES_FROM_FILE = "file"
POSES_FROM_ODOMETRY = "lidar odometry"
HEIGHT_GIVEN = "given"


class ConvertError(OccForecastError, RuntimeError):
    """The sweeps cannot be converted as asked; the message says why and what to give."""


def _check_options(rate_hz: float, frame_id: str, mount_height_m: float | None) -> None:
    if not (math.isfinite(rate_hz) and rate_hz > 0):
        raise ConvertError(f"rate {rate_hz} Hz must be a positive number")
    if not frame_id or frame_id.strip() != frame_id or frame_id in (BASE_FRAME, ODOM_FRAME):
        raise ConvertError(f"frame id {frame_id!r} must be a name other than {BASE_FRAME!r} "
                           f"and {ODOM_FRAME!r}, without spaces around it")
    if mount_height_m is not None and not (math.isfinite(mount_height_m) and mount_height_m > 0):
        raise ConvertError(f"mount height {mount_height_m} m must be a positive number (the "
                           "LiDAR's height above the road)")


def _sweeps(files: list[Path], desc: str, progress: bool
            ) -> Iterator[tuple[np.ndarray, dict[str, np.ndarray]]]:
    """(xyz, fields) of each file in turn, with a progress bar."""
    for path in tqdm(files, desc=desc, unit="sweep", disable=not progress):
        xyz, fields = read_scan(path)
        if len(xyz) == 0:
            raise ConvertError(f"{path}: no finite points (an empty sweep)")
        yield xyz, fields


def _odometry_poses(files: list[Path], desc: str, progress: bool) -> np.ndarray:
    # Imported here: kiss-icp loads only when the poses come from the sweeps.
    from ..estimation.lidar_odometry import OdometryError, lidar_poses

    current: list[Path] = []

    def points() -> Iterator[np.ndarray]:
        for k, (xyz, _) in enumerate(_sweeps(files, desc, progress)):
            current[:] = [files[k]]
            yield xyz  # no per-point times: the sweeps are written as they are, not deskewed

    try:
        poses = np.asarray(lidar_poses(points(), progress=False), dtype=np.float64)
    except OdometryError as exc:
        where = f"{current[0]}: " if current else ""
        raise ConvertError(f"{where}LiDAR odometry: {exc} (give the poses with "
                           "--poses FILE)") from None
    if poses.shape != (len(files), 4, 4):
        raise ConvertError(f"LiDAR odometry gave poses of shape {poses.shape} for "
                           f"{len(files)} sweeps")
    return poses


def _estimated_height(files: list[Path], T_odom_lidar: np.ndarray, desc: str,
                      progress: bool) -> tuple[float, str]:
    # Imported here: scipy loads only when the height is estimated.
    from ..estimation.ground import estimate_sensor_height

    estimate = estimate_sensor_height(
        (xyz, T_odom_lidar[k]) for k, (xyz, _) in enumerate(_sweeps(files, desc, progress)))
    if estimate.height_m is None:
        raise ConvertError(f"{files[0].parent}: the sweeps show too little road to estimate "
                           f"the LiDAR's height above it ({estimate.source}); give it with "
                           "--mount-height M")
    return float(estimate.height_m), estimate.source


def _stamps(n: int, rate_hz: float, start_stamp_ns: int, tum_stamps: np.ndarray | None
            ) -> tuple[list[int], str]:
    if tum_stamps is None:
        return [int(start_stamp_ns) + int(round(k / rate_hz * 1e9)) for k in range(n)], "rate"
    stamps = [int(round(float(t) * 1e9)) for t in tum_stamps]
    if stamps[0] < start_stamp_ns:
        return [int(start_stamp_ns) + s for s in stamps], "pose file (+ start stamp)"
    return stamps, "pose file"


def convert_scans(folder, out_path, rate_hz: float, *, poses=None,
                  frame_id: str = DEFAULT_FRAME_ID, mount_height_m: float | None = None,
                  start_stamp_ns: int = DEFAULT_START_STAMP_NS, overwrite: bool = False,
                  progress: bool = True) -> dict:
    """
    Convert a folder of .pcd or KITTI .bin sweeps to a rosbag2 at out_path.

    out_path: a bag folder, or a single file if it ends in .mcap. poses: a KITTI or TUM
    pose file of T_odom_lidar, one pose per sweep (None: LiDAR odometry). mount_height_m:
    the LiDAR's height above the road (None: estimated from the sweeps). Returns a
    summary: sweeps, rate_hz, stamps, duration_s, pose_source, mount_height_m,
    mount_height_source, path_length_m, frame_id, out.
    """
    rate_hz = float(rate_hz)
    mount_height_m = None if mount_height_m is None else float(mount_height_m)
    _check_options(rate_hz, frame_id, mount_height_m)
    folder = Path(folder)
    files = scan_files(folder)
    name = folder.resolve().name or str(folder)
    tum_stamps = None
    if poses is not None:
        T_odom_lidar, tum_stamps = read_pose_file(poses, n_expected=len(files))
        pose_source = POSES_FROM_FILE
    else:
        T_odom_lidar = _odometry_poses(files, f"odometry {name}", progress)
        pose_source = POSES_FROM_ODOMETRY
    if mount_height_m is not None:
        height, height_source = mount_height_m, HEIGHT_GIVEN
    else:
        height, height_source = _estimated_height(files, T_odom_lidar, f"ground {name}",
                                                  progress)
    stamps, stamp_source = _stamps(len(files), rate_hz, start_stamp_ns, tum_stamps)

    T_base_lidar = make_transform(t=(0.0, 0.0, height))
    T_lidar_base = invert(T_base_lidar)
    with BagWriter(out_path, overwrite=overwrite) as bag:
        bag.write_tf_static(stamps[0], [(BASE_FRAME, frame_id, T_base_lidar)])
        for k, (xyz, fields) in enumerate(_sweeps(files, f"writing {name}", progress)):
            bag.write_pose(DEFAULT_ODOM_TOPIC, stamps[k], T_odom_lidar[k] @ T_lidar_base,
                           frame_id=ODOM_FRAME, child_frame_id=BASE_FRAME)
            columns = {"xyz": xyz}
            if "intensity" in fields and fields["intensity"].ndim == 1:
                columns["intensity"] = fields["intensity"].astype(np.float32, copy=False)
            bag.write_cloud(DEFAULT_CLOUD_TOPIC, stamps[k], frame_id, columns)

    steps = np.linalg.norm(np.diff(T_odom_lidar[:, :3, 3], axis=0), axis=1)
    return {"sweeps": len(files), "rate_hz": rate_hz, "stamps": stamp_source,
            "duration_s": (stamps[-1] - stamps[0]) / 1e9, "pose_source": pose_source,
            "mount_height_m": height, "mount_height_source": height_source,
            "path_length_m": float(steps.sum()), "frame_id": frame_id, "out": str(out_path)}
