"""
How a level grid stands in the world: up from the road, ahead from the motion.

The level grids (``grid.frame`` "level" and "level_base", the CPU presets) put their z
along up and their x along the vehicle's heading. Both used to come from the odometry
alone, its z as up and base_link's x as ahead, and neither holds on every real log:

- **Up.** SLAM and LiDAR-odometry tools often start their frame at the first pose
  (KISS-ICP at the first scan's sensor frame), so a pitched LiDAR gives a tilted odometry
  frame, and a SLAM's frame drifts. Each ground fit (estimation/ground.fit_ground) gives
  the road's normal in the sensor frame; turned into the odometry frame with the sweep's
  pose, it is the odometry frame's up at that time: the frame's z for a level odometry
  (within the road's own slope), a fixed vector for one tilted at its start, a slowly
  moving one for a drifting SLAM. ``RoadUp`` keeps the fits and gives the median of those
  nearest in time. Where it lies within ``AGREE_DEG`` of the odometry's z (the fits'
  own scatter is about 0.02 deg on a real HDL-64E drive, so the two cannot be told
  apart), the odometry's z is kept and the grid is exactly what it was; beyond, the grid
  is levelled on the road, and past ``WARN_DEG`` the tools and the node warn with the
  angle. A grid levelled on the road has z counting from the road's own plane, so a
  tilted odometry frame and a level one give the same grid.
- **Ahead.** Where base_link sits at the LiDAR (SLAM output, a folder of scans), its x is
  the LiDAR's, which many mounts point backwards or sideways. The direction of travel is
  in the poses: ``TravelHeading`` measures the angle from base_link's x to the sensor's
  velocity on every sweep taken while moving faster than ``MIN_SPEED_MPS``, and its
  circular median is the mount's yaw. An offset within ``HEADING_AGREE_DEG`` of zero
  keeps base_link's x (a vehicle whose base_link faces forward, reversing now and then);
  a larger one turns the grid's heading by it, snapped to a quarter turn where it lies
  within ``SNAP_DEG`` of one (the mounts that occur). One offset for the log, not one per
  sweep: the grid's heading then follows base_link's rotation without the velocity's
  noise, and keeps it while standing still.

Offline (core/samples.LogFrames) the whole log's fits and poses decide; online
(online/forecaster.Forecaster) the running ones do, with the same rules.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

AGREE_DEG = 0.25         # the odometry's z is kept where the road's up lies within this
WARN_DEG = 2.0           # an odometry frame leaning more than this is warned about
UP_WINDOW = 9            # ground fits, nearest in time, whose median is up
MIN_SPEED_MPS = 1.0      # slower than this, a sweep says nothing about the heading
VELOCITY_SPAN_S = 0.3    # the velocity is the motion over at least this much time
MIN_MOVING = 5           # moving sweeps needed before the travel may turn the heading
HEADING_WINDOW = 200     # moving sweeps whose circular median is the mount's yaw (online)
HEADING_AGREE_DEG = 30.0  # a smaller offset keeps base_link's x
SNAP_DEG = 5.0           # an offset this near a quarter turn is that quarter turn

UP_ODOMETRY = "odometry"
UP_ROAD = "road"
HEADING_BASE = "base_link"
HEADING_TRAVEL = "travel"

_Z = np.array([0.0, 0.0, 1.0])


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    c = float(a @ b / (np.linalg.norm(a) * np.linalg.norm(b)))
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def _wrap(a):
    return (np.asarray(a, np.float64) + np.pi) % (2 * np.pi) - np.pi


def circular_median(angles_rad) -> float:
    """Return the angle (rad) with the least summed angular distance to the given angles."""
    a = np.asarray(angles_rad, np.float64)
    cost = np.abs(_wrap(a[:, None] - a[None, :])).sum(axis=1)
    return float(_wrap(a[int(np.argmin(cost))]))


@dataclass(frozen=True)
class Orientation:
    """
    How the level grid stands at a frame, and why.

    up_world: (3,) the grid's up in the odometry frame; None: the odometry's z.
    tilt_deg: the angle between the odometry's z and the road's normal; None: no road
        seen yet.
    heading_offset_rad: the grid's x is base_link's x turned by this about up.
    travel_offset_deg: the measured angle from base_link's x to the direction of travel
        (the circular median); None: too few moving sweeps.
    road_fits / moving_sweeps: the evidence behind each.
    """

    up_world: np.ndarray | None = None
    tilt_deg: float | None = None
    heading_offset_rad: float = 0.0
    travel_offset_deg: float | None = None
    road_fits: int = 0
    moving_sweeps: int = 0

    @property
    def up_source(self) -> str:
        return UP_ODOMETRY if self.up_world is None else UP_ROAD

    @property
    def heading_source(self) -> str:
        return HEADING_BASE if self.heading_offset_rad == 0.0 else HEADING_TRAVEL

    @property
    def corrected(self) -> bool:
        """Whether the grid differs from the odometry's own level frame along base_link."""
        return self.up_world is not None or self.heading_offset_rad != 0.0

    @property
    def warning(self) -> bool:
        """Whether a user should hear of it: a leaning odometry frame or a turned heading."""
        return ((self.tilt_deg is not None and self.tilt_deg > WARN_DEG)
                or self.heading_offset_rad != 0.0)

    @property
    def note(self) -> str:
        """One line for a user: which way the grid's up and x point, and why."""
        if self.tilt_deg is None:
            up = "up: the odometry's z (no road seen to check it)"
        elif self.up_world is None:
            up = (f"up: the odometry's z, {self.tilt_deg:.1f} deg from the road's normal "
                  f"({self.road_fits} ground fits)")
        else:
            up = (f"up: the road's normal; the odometry's z leans {self.tilt_deg:.1f} deg from "
                  f"it ({self.road_fits} ground fits)"
                  + (": the odometry frame is not level" if self.tilt_deg > WARN_DEG else ""))
        if self.travel_offset_deg is None:
            ahead = "ahead: base_link's x (too little motion to check it)"
        elif self.heading_offset_rad == 0.0:
            ahead = (f"ahead: base_link's x, {abs(self.travel_offset_deg):.0f} deg from the "
                     f"direction of travel ({self.moving_sweeps} moving sweeps)")
        else:
            ahead = (f"ahead: the direction of travel, base_link's x turned "
                     f"{np.degrees(self.heading_offset_rad):+.0f} deg (travel measured "
                     f"{self.travel_offset_deg:+.1f} deg from it over {self.moving_sweeps} "
                     "moving sweeps): base_link's x does not point forward")
        return f"{up}; {ahead}"

    def as_dict(self) -> dict:
        """JSON-ready record (metrics.json, info --json)."""
        return {"up": self.up_source,
                "odometry_tilt_deg": None if self.tilt_deg is None else round(self.tilt_deg, 3),
                "up_world": None if self.up_world is None else
                [round(float(v), 6) for v in self.up_world],
                "road_fits": self.road_fits, "heading": self.heading_source,
                "heading_offset_deg": round(float(np.degrees(self.heading_offset_rad)), 3),
                "travel_offset_deg": (None if self.travel_offset_deg is None
                                      else round(self.travel_offset_deg, 3)),
                "moving_sweeps": self.moving_sweeps, "note": self.note}


class RoadUp:
    """The road's up in the odometry frame from ground fits, the median of the nearest."""

    def __init__(self, window: int = UP_WINDOW, max_fits: int | None = None) -> None:
        self.window = int(window)
        self._stamps: deque[int] = deque(maxlen=max_fits)
        self._normals: deque[np.ndarray] = deque(maxlen=max_fits)

    def __len__(self) -> int:
        return len(self._stamps)

    def add(self, stamp_ns: int, normal_sensor: np.ndarray, T_world_sensor: np.ndarray) -> None:
        """One ground fit's normal (sensor frame) at the sweep's pose."""
        n = np.asarray(T_world_sensor, np.float64)[:3, :3] @ np.asarray(normal_sensor, np.float64)
        self._stamps.append(int(stamp_ns))
        self._normals.append(n / np.linalg.norm(n))

    def at(self, stamp_ns: int | None = None) -> tuple[np.ndarray | None, int]:
        """(up, fits used): the median of the ``window`` fits nearest stamp_ns (None: the last)."""
        if not self._stamps:
            return None, 0
        normals = np.asarray(self._normals)
        if stamp_ns is None:
            return _median_direction(normals[-self.window:])
        order = np.argsort(np.abs(np.asarray(self._stamps, np.int64) - int(stamp_ns)),
                           kind="stable")
        return _median_direction(normals[order[:self.window]])

    def overall(self) -> tuple[np.ndarray | None, int]:
        """(up, fits used): the median of every fit kept."""
        return _median_direction(np.asarray(self._normals)) if self._stamps else (None, 0)


def _median_direction(normals: np.ndarray) -> tuple[np.ndarray, int]:
    up = np.median(normals, axis=0)
    return up / np.linalg.norm(up), len(normals)


class TravelHeading:
    """The angle from base_link's x to the direction of travel, over the moving sweeps."""

    def __init__(self, max_sweeps: int | None = HEADING_WINDOW) -> None:
        self._recent: deque[tuple[int, np.ndarray]] = deque()
        self._offsets: deque[float] = deque(maxlen=max_sweeps)

    def __len__(self) -> int:
        return len(self._offsets)

    def add(self, stamp_ns: int, T_world_sensor: np.ndarray, T_base_sensor: np.ndarray,
            up_world: np.ndarray | None = None) -> None:
        """One sweep's pose: where it moved since VELOCITY_SPAN_S ago, against base_link's x."""
        T = np.asarray(T_world_sensor, np.float64)
        here = T[:3, 3].copy()
        while self._recent and self._recent[0][0] >= stamp_ns:  # out of order: start over
            self._recent.popleft()
        span_ns = VELOCITY_SPAN_S * 1e9
        while len(self._recent) > 1 and stamp_ns - self._recent[1][0] >= span_ns:
            self._recent.popleft()
        self._recent.append((int(stamp_ns), here))
        then, there = self._recent[0]
        dt = (stamp_ns - then) * 1e-9
        if dt < VELOCITY_SPAN_S or dt > 4 * VELOCITY_SPAN_S:
            return
        up = _Z if up_world is None else np.asarray(up_world, np.float64)
        v = here - there
        v -= (v @ up) * up
        if np.linalg.norm(v) / dt < MIN_SPEED_MPS:
            return
        x_base = (T @ np.linalg.inv(np.asarray(T_base_sensor, np.float64)))[:3, 0]
        x_base = x_base - (x_base @ up) * up
        if np.linalg.norm(x_base) < 1e-6:
            return
        angle = np.arctan2(np.cross(x_base, v) @ up, x_base @ v)
        self._offsets.append(float(angle))

    def offset(self) -> tuple[float, float | None]:
        """Return the offset to use (rad) and the measured one (deg; None: too few sweeps)."""
        if len(self._offsets) < MIN_MOVING:
            return 0.0, None
        measured = circular_median(list(self._offsets))
        deg = float(np.degrees(measured))
        if abs(deg) <= HEADING_AGREE_DEG:
            return 0.0, deg
        quarter = round(deg / 90.0) * 90.0
        use = quarter if abs(deg - quarter) <= SNAP_DEG else deg
        return float(_wrap(np.radians(use))), deg


def decide(road_up: np.ndarray | None, road_fits: int, heading: TravelHeading) -> Orientation:
    """Apply the module's rule: the grid's up and heading offset from the evidence at hand."""
    tilt = None if road_up is None else _angle_deg(road_up, _Z)
    up = road_up if tilt is not None and tilt > AGREE_DEG else None
    offset, measured = heading.offset()
    return Orientation(up_world=None if up is None else np.asarray(up, np.float64).copy(),
                       tilt_deg=tilt, heading_offset_rad=offset, travel_offset_deg=measured,
                       road_fits=road_fits, moving_sweeps=len(heading))
