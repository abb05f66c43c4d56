"""The two records that flow through the pipeline: Frame (one sweep) and Sample (a window)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Frame:
    """
    One LiDAR sweep with its pose.

    stamp_ns: the cloud's header stamp, integer nanoseconds.
    points: (N, 3) float32 returns in the sensor frame (finite, ego box not yet removed).
    T_world_sensor: (4, 4) float64 pose of the sensor in the world (odometry) frame.
    fields: optional extra per-point columns kept from the cloud (intensity, ring, t, ...),
        each an (N,) array aligned with points.
    frame_id: the cloud's frame id (sensor frame name).
    T_base_sensor: (4, 4) float64 the sensor's mount on base_link (the odometry child
        frame); it gives the vehicle's heading for level reference frames. Identity when
        the cloud is already in base_link.
    sensor_height_m: the LiDAR's height above the road under it, which the level_base
        grid counts z from (estimation/ground.choose_sensor_height); None: T_base_sensor's
        z, i.e. base_link taken as the road.
    up_world: (3,) the level grids' up in the world frame where the odometry's z is not
        (the road's normal, estimation/orientation.py); None: the world z.
    heading_offset_rad: the level grids' x is base_link's x turned by this about up (a
        LiDAR-mounted base_link that does not face the direction of travel); 0: base_link's x.
    derived: what is computed from the sweep once and reused by every sample it enters
        (core/samples: its returns outside the ego box); shared by copies of the frame.
    """

    stamp_ns: int
    points: np.ndarray
    T_world_sensor: np.ndarray
    fields: dict[str, np.ndarray] = field(default_factory=dict)
    frame_id: str = ""
    T_base_sensor: np.ndarray = field(default_factory=lambda: np.eye(4))
    sensor_height_m: float | None = None
    up_world: np.ndarray | None = None
    heading_offset_rad: float = 0.0
    derived: dict = field(default_factory=dict, repr=False, compare=False)


@dataclass
class Sample:
    """
    n_input past frames ending at t0 and n_output future frames, in the reference frame.

    The reference frame is the sensor frame at t0 (the last input frame). Time indices
    count from 0: inputs oldest first (n_input-1 is t0), outputs 0 .. n_output-1 for
    t0 + output_period_s * (index + 1).

    input_points: (M, 4) float32 x, y, z, input time index.
    input_origins: (n_input, 3) float32 sensor origin of each input frame.
    output_points: (K, 4) float32 x, y, z, output time index: real future returns, the
        end points of the future query rays.
    output_origins: (n_output, 3) float32 sensor origin at each future time (ray origins).
    T_ref_output: (n_output, 4, 4) float64 future sensor poses in the reference frame.
    T_world_ref: (4, 4) float64 the reference frame in the world frame.
    input_stamps_ns / output_stamps_ns: (n,) int64 stamps of the frames used.
    output_labels: (K,) uint8 class group of each future return (io/labels.py), aligned
        with output_points; None when no future frame carries labels.
    """

    stamp_ns: int
    input_points: np.ndarray
    input_origins: np.ndarray
    output_points: np.ndarray
    output_origins: np.ndarray
    T_ref_output: np.ndarray
    T_world_ref: np.ndarray
    input_stamps_ns: np.ndarray
    output_stamps_ns: np.ndarray
    frame_id: str = ""
    output_labels: np.ndarray | None = None

    @property
    def n_input(self) -> int:
        return len(self.input_origins)

    @property
    def n_output(self) -> int:
        return len(self.output_origins)

    def newest_returns(self) -> np.ndarray:
        """
        Return the t0 sweep's returns (time index n_input - 1), (K, 3) float32.

        make_sample writes each sweep's rows in turn, so they are the rows' tail: a view
        then, where the boolean mask's rows cost 3 ms for 5 sweeps of 123k returns.
        """
        newest = np.flatnonzero(self.input_points[:, 3] == self.n_input - 1)
        if len(newest) and newest[-1] - newest[0] + 1 == len(newest):
            return self.input_points[newest[0]:newest[-1] + 1, :3]
        return self.input_points[newest, :3]

    def output_rays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Future query rays: (origins (K,3), end points (K,3), time index (K,) int64)."""
        t = self.output_points[:, 3].astype(np.int64)
        return self.output_origins[t], self.output_points[:, :3], t
