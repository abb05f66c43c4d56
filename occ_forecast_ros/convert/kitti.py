"""
KITTI odometry sequence -> rosbag2 (mcap): /points, /odom, /tf, /tf_static.

Input, in the KITTI odometry layout of one sequence folder:
  velodyne/NNNNNN.bin  float32 x, y, z, reflectance per point (Velodyne frame)
  poses.txt            camera-0 pose of each scan in the camera-0 frame of scan 0 (3x4 rows)
  calib.txt            Tr: Velodyne -> camera 0 (3x4)
  times.txt            seconds since the start of the sequence, one line per scan
  labels/NNNNNN.label  optional, SemanticKITTI: uint32 per point, class in the low 16 bits

The Velodyne frame already has ROS axes (x forward, y left, z up), so the LiDAR pose of
scan i is T_odom_velodyne = inv(Tr) @ P_i @ Tr: the odom frame is the Velodyne frame of
scan 0 of the sequence (whatever `start` is), so poses of different excerpts agree.

Frames written:
  odom -> base_link   /odom (nav_msgs/Odometry) and /tf, one message each per scan at
      the scan stamp
  base_link -> velodyne   /tf_static: base_link lies on the ground straight below the
      Velodyne, which KITTI mounts 1.73 m above the road (Geiger et al., 2013), so
      T_base_velodyne is a pure translation (0, 0, 1.73).
Fields: x, y, z, intensity (float32); where a labels/ folder lies beside velodyne/, also
class_group (uint8, io/labels.py: the SemanticKITTI class mapped to the forecasting
classes that `evaluate --by-class` scores), unlabelled for a scan without a .label file.
Stamps: start_stamp_ns + times.txt seconds (rounded to ns). KITTI odometry carries no
absolute time; the default start of 1 s after the epoch keeps every stamp non-zero
(stamp 0 means "latest" to tf) and makes the output reproducible.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..io.bags import DEFAULT_CLOUD_TOPIC, DEFAULT_ODOM_TOPIC, BagWriter
from ..errors import OccForecastError
from ..io.labels import CLASS_FIELD, UNLABELLED, read_semantic_kitti_label
from ..io.transforms import invert, make_transform

VELODYNE_HEIGHT_M = 1.73
T_BASE_VELODYNE = make_transform(t=(0.0, 0.0, VELODYNE_HEIGHT_M))
BASE_FRAME = "base_link"
LIDAR_FRAME = "velodyne"
ODOM_FRAME = "odom"
DEFAULT_START_STAMP_NS = 1_000_000_000


class KittiError(OccForecastError, RuntimeError):
    """The KITTI sequence folder is incomplete or malformed; the message names the file."""


def _require(path: Path, what: str) -> Path:
    if not path.exists():
        raise KittiError(f"KITTI sequence is missing {what}: {path}")
    return path


def read_calib_tr(path: Path) -> np.ndarray:
    """T_camera0_velodyne (4, 4) from calib.txt's `Tr:` (or `Tr_velo_to_cam:`) line."""
    for line in _require(path, "calib.txt").read_text().splitlines():
        key, _, values = line.partition(":")
        if key.strip() in ("Tr", "Tr_velo_to_cam"):
            try:
                m = np.array(values.split(), dtype=np.float64)
            except ValueError:
                raise KittiError(f"{path}: Tr line is not numbers: {line!r}") from None
            if m.size != 12:
                raise KittiError(f"{path}: Tr has {m.size} values, expected 12 (3x4)")
            T = np.eye(4)
            T[:3, :4] = m.reshape(3, 4)
            return T
    raise KittiError(f"{path}: no 'Tr:' line (the Velodyne -> camera 0 transform)")


def read_poses(path: Path) -> np.ndarray:
    """Camera-0 poses (n, 4, 4) from poses.txt (3x4 per line)."""
    try:
        rows = np.loadtxt(_require(path, "poses.txt"), dtype=np.float64, ndmin=2)
    except ValueError as exc:
        raise KittiError(f"{path}: not a table of numbers: {exc}") from None
    if rows.shape[1] != 12:
        raise KittiError(f"{path}: rows have {rows.shape[1]} values, expected 12 (3x4)")
    poses = np.tile(np.eye(4), (len(rows), 1, 1))
    poses[:, :3, :4] = rows.reshape(-1, 3, 4)
    return poses


def read_times(path: Path) -> np.ndarray:
    try:
        times = np.loadtxt(_require(path, "times.txt"), dtype=np.float64, ndmin=1)
    except ValueError as exc:
        raise KittiError(f"{path}: not a column of numbers: {exc}") from None
    return times.reshape(-1)


def read_scan(path: Path) -> np.ndarray:
    """(N, 4) float32 x, y, z, reflectance."""
    size = _require(path, "a scan").stat().st_size
    if size % 16:
        raise KittiError(f"{path}: {size} bytes is not a whole number of 16-byte points")
    return np.fromfile(path, dtype=np.float32).reshape(-1, 4)


def lidar_poses(poses_cam0: np.ndarray, T_cam0_velo: np.ndarray) -> np.ndarray:
    """
    T_odom_velodyne for each scan: inv(Tr) @ P @ Tr.

    Tr as printed in calib.txt is orthonormal only to about 1e-7, so it is inverted as a
    general matrix, exactly as the formula reads.
    """
    return np.linalg.inv(T_cam0_velo) @ poses_cam0 @ T_cam0_velo


def convert_kitti(sequence_dir, out_path, start: int = 0, count: int | None = None,
                  progress: bool = True, *, start_stamp_ns: int = DEFAULT_START_STAMP_NS,
                  overwrite: bool = False) -> int:
    """
    Convert a KITTI odometry sequence's scans to a rosbag2.

    Converts scans start .. start+count-1 (all from start when count is None) of a KITTI
    odometry sequence into a rosbag2 at out_path (a folder, or a single file if it ends
    in .mcap). Returns the number of scans written.
    """
    seq = Path(sequence_dir)
    if not seq.is_dir():
        raise KittiError(f"KITTI sequence folder not found: {seq}")
    velo_dir = _require(seq / "velodyne", "the velodyne/ folder")
    scans = sorted(velo_dir.glob("*.bin"))
    if not scans:
        raise KittiError(f"{velo_dir}: no .bin scans")
    T_cam0_velo = read_calib_tr(seq / "calib.txt")
    poses = read_poses(seq / "poses.txt")
    times = read_times(seq / "times.txt")
    by_index = {}
    for p in scans:
        if not p.stem.isdigit():
            raise KittiError(f"{p}: scan names must be the scan number (e.g. 000000.bin)")
        by_index[int(p.stem)] = p
    if start < 0:
        raise KittiError(f"start = {start} must be >= 0")
    wanted = [i for i in sorted(by_index) if i >= start]
    if count is not None:
        if count < 1:
            raise KittiError(f"count = {count} must be >= 1")
        wanted = wanted[:count]
    if not wanted:
        raise KittiError(f"{velo_dir}: no scans from index {start} on (scans {min(by_index)}.."
                         f"{max(by_index)})")
    last = wanted[-1]
    if last >= len(poses):
        raise KittiError(f"{seq / 'poses.txt'}: {len(poses)} poses, none for scan {last}")
    if last >= len(times):
        raise KittiError(f"{seq / 'times.txt'}: {len(times)} times, none for scan {last}")

    T_odom_velo = lidar_poses(poses[wanted], T_cam0_velo)
    T_velo_base = invert(T_BASE_VELODYNE)
    stamps = [int(start_stamp_ns) + int(round(times[i] * 1e9)) for i in wanted]
    labels_dir = seq / "labels"
    with BagWriter(out_path, overwrite=overwrite) as bag:
        bag.write_tf_static(stamps[0], [(BASE_FRAME, LIDAR_FRAME, T_BASE_VELODYNE)])
        for k, i in enumerate(tqdm(wanted, desc=f"KITTI {seq.name}", unit="scan",
                                   disable=not progress)):
            scan = read_scan(by_index[i])
            bag.write_pose(DEFAULT_ODOM_TOPIC, stamps[k], T_odom_velo[k] @ T_velo_base,
                           frame_id=ODOM_FRAME, child_frame_id=BASE_FRAME)
            columns = {"xyz": scan[:, :3], "intensity": scan[:, 3]}
            if labels_dir.is_dir():
                label = labels_dir / f"{by_index[i].stem}.label"
                columns[CLASS_FIELD] = (read_semantic_kitti_label(label, len(scan))
                                        if label.is_file()
                                        else np.full(len(scan), UNLABELLED, np.uint8))
            bag.write_cloud(DEFAULT_CLOUD_TOPIC, stamps[k], LIDAR_FRAME, columns)
    return len(wanted)
