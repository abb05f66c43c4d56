"""
Sensor poses from the sweeps alone: LiDAR odometry with KISS-ICP (kiss-icp, Vizzo et al., 2023).

``LidarOdometry`` registers one sweep at a time against KISS-ICP's local voxel map
(point-to-point ICP from a constant-velocity guess, adaptive correspondence threshold)
and returns T_odom_sensor, the pose of the sensor in the frame of the first sweep, which
is the identity. ``lidar_poses`` runs it over a sequence of sweeps.

KISS-ICP's defaults apply except where named: the map voxel is max_range / 100 unless
given (what ``kiss_icp.config.parser.load_config`` fills in), and registration runs on one
thread unless told otherwise. With several threads TBB's parallel reduction sums in a
varying order and poses differ run to run in their last digits; on one thread equal
sweeps give bit-identical poses. KISS-ICP sets TBB's thread limit once per process, when
the first odometry is made, so the first ``threads`` of a process holds for it.

Deskewing: given per-point timestamps (any unit: KISS-ICP maps the sweep's earliest to 0
and latest to 1), KISS-ICP moves each point to the time of the sweep's latest point
with the motion of the last step, and the pose it returns is the sensor pose at that
time. Without timestamps (or when they are all equal) the sweep is taken as
instantaneous.

KISS-ICP's C++ core aborts the whole process on a NaN (Sophus checks), so non-finite
points are dropped here, and a sweep with fewer than ``MIN_POINTS`` returns within the
range limits is refused before it gets there (with none KISS-ICP would silently keep
the constant-velocity guess).
"""
from __future__ import annotations

import logging
import math
from typing import Iterable

import numpy as np
from kiss_icp.config import KISSConfig
from kiss_icp.config.config import (AdaptiveThresholdConfig, DataConfig, MappingConfig,
                                    RegistrationConfig)
from kiss_icp.kiss_icp import KissICP
from tqdm import tqdm

from ..errors import OccForecastError

log = logging.getLogger(__name__)

MIN_POINTS = 100           # fewer returns within the range limits: the sweep is refused
VOXELS_PER_RANGE = 100.0   # voxel size = max range / this, KISS-ICP's own default

_process_threads: int | None = None  # TBB's limit, set by the process's first KissICP


class OdometryError(OccForecastError, RuntimeError):
    """LiDAR odometry cannot go on: a sweep without usable points or a failed registration."""


class LidarOdometry:
    """
    KISS-ICP over a stream of sweeps, one ``register`` call per sweep, in time order.

    max_range_m / min_range_m: returns outside (min, max) are not used.
    voxel_size_m: the local map's voxel (default max_range_m / 100).
    deskew: use per-point timestamps where ``register`` is given them.
    threads: TBB threads for KISS-ICP; 0 or 1: one (deterministic), N > 1: N (see the
        module docstring; the process keeps the first count it is given).
    """

    def __init__(self, max_range_m: float = 100.0, min_range_m: float = 0.0,
                 voxel_size_m: float | None = None, deskew: bool = True,
                 threads: int = 0) -> None:
        global _process_threads
        max_range_m, min_range_m = float(max_range_m), float(min_range_m)
        if not (math.isfinite(max_range_m) and max_range_m > 0):
            raise OdometryError(f"max range {max_range_m} m must be a positive number")
        if not (math.isfinite(min_range_m) and 0 <= min_range_m < max_range_m):
            raise OdometryError(f"min range {min_range_m} m must be >= 0 and below the max "
                                f"range {max_range_m} m")
        voxel = max_range_m / VOXELS_PER_RANGE if voxel_size_m is None else float(voxel_size_m)
        if not (math.isfinite(voxel) and voxel > 0):
            raise OdometryError(f"voxel size {voxel} m must be a positive number")
        if int(threads) != threads or threads < 0:
            raise OdometryError(f"threads = {threads} must be a whole number >= 0")
        self.max_range_m, self.min_range_m, self.voxel_size_m = max_range_m, min_range_m, voxel
        self.deskew = bool(deskew)
        self.threads = max(1, int(threads))
        if _process_threads is None:
            _process_threads = self.threads
        elif _process_threads != self.threads:
            log.warning("KISS-ICP keeps the thread count of the process's first odometry "
                        "(%d); threads = %d is not used", _process_threads, self.threads)
        # Every section given explicitly: KISSConfig is a pydantic BaseSettings, and
        # kiss_icp_* environment variables would otherwise fill in what is left out.
        config = KISSConfig(
            data=DataConfig(max_range=max_range_m, min_range=min_range_m, deskew=self.deskew),
            mapping=MappingConfig(voxel_size=voxel),
            registration=RegistrationConfig(max_num_threads=self.threads),
            adaptive_threshold=AdaptiveThresholdConfig())
        self._icp = KissICP(config)
        self.count = 0  # sweeps given to register so far (refused ones included)

    def register(self, points: np.ndarray, timestamps: np.ndarray | None = None) -> np.ndarray:
        """
        Register one sweep (N,3) in the sensor frame; return T_odom_sensor (4,4) float64.

        The first sweep's pose is the identity. timestamps: one time per point (seconds,
        or fractions of the sweep in [0, 1]) for deskewing, or None. Points (and times)
        that are not finite are dropped. Raises OdometryError naming the sweep index when
        the sweep has too few usable points (the odometry is then as it was, and the
        next sweep may follow) or the registration fails (it cannot go on).
        """
        index = self.count
        self.count += 1
        xyz = np.asarray(points)
        if xyz.ndim != 2 or xyz.shape[1] != 3:
            raise OdometryError(f"sweep {index}: points of shape {xyz.shape}; expected (N, 3)")
        xyz = xyz.astype(np.float64)
        keep = np.isfinite(xyz).all(axis=1)
        times = None
        if timestamps is not None:
            times = np.asarray(timestamps, dtype=np.float64).reshape(-1)
            if len(times) != len(xyz):
                raise OdometryError(f"sweep {index}: {len(times)} timestamps for "
                                    f"{len(xyz)} points")
            keep &= np.isfinite(times)
        if not keep.any():
            raise OdometryError(f"sweep {index}: no finite points" + (
                f" (all {len(xyz)} are NaN or infinite)" if len(xyz) else " (an empty sweep)"))
        xyz = xyz[keep]
        ranges = np.linalg.norm(xyz, axis=1)
        usable = int(np.count_nonzero((ranges > self.min_range_m) & (ranges < self.max_range_m)))
        if usable < MIN_POINTS:
            raise OdometryError(
                f"sweep {index}: {usable} of its {len(xyz)} finite points lie within the range "
                f"limits ({self.min_range_m:g}-{self.max_range_m:g} m); registration needs at "
                f"least {MIN_POINTS}")
        if times is not None and self.deskew:
            times = times[keep]
            if not np.ptp(times) > 0:  # one time for every point: nothing to deskew
                times = None
        try:
            self._icp.register_frame(xyz, times if times is not None and self.deskew
                                     else np.empty(0))
        except (RuntimeError, ValueError, TypeError) as exc:
            raise OdometryError(f"sweep {index}: KISS-ICP failed: {exc}") from None
        pose = np.array(self._icp.last_pose, dtype=np.float64)
        if pose.shape != (4, 4) or not np.isfinite(pose).all():
            raise OdometryError(f"sweep {index}: the registration diverged (a non-finite pose)")
        return pose


def lidar_poses(sweeps: Iterable[np.ndarray | tuple[np.ndarray, np.ndarray | None]], *,
                progress: bool = False, **odometry_kwargs) -> np.ndarray:
    """
    (n, 4, 4) T_odom_sensor of every sweep, in order (the first is the identity).

    A sweep is points (N,3), or (points, per-point times in [0,1] or seconds) for
    deskewing. odometry_kwargs go to LidarOdometry (max_range_m, min_range_m,
    voxel_size_m, deskew, threads). Sweeps are consumed one at a time, so a generator
    keeps one sweep in memory. Raises OdometryError for no sweeps at all, and as
    LidarOdometry.register does.
    """
    odometry = LidarOdometry(**odometry_kwargs)
    total = len(sweeps) if hasattr(sweeps, "__len__") else None
    poses = []
    for sweep in tqdm(sweeps, total=total, desc="KISS-ICP", unit="sweep", disable=not progress):
        if isinstance(sweep, tuple):
            if len(sweep) != 2:
                raise OdometryError(f"sweep {len(poses)}: a tuple of {len(sweep)} items; "
                                    "expected (points, timestamps)")
            poses.append(odometry.register(*sweep))
        else:
            poses.append(odometry.register(sweep))
    if not poses:
        raise OdometryError("no sweeps to register")
    return np.stack(poses)
