"""
The LiDAR's height above the road under it, from the sweeps themselves, and the mount rule.

The CPU presets' grid (``grid.frame = "level_base"``) counts z from the road under the
LiDAR. Where a robot follows REP 105, base_link lies on that road and the mount from TF
gives the height; SLAM and LiDAR-odometry tools often put base_link at the LiDAR, and a
folder of scans carries no mount at all. So the height is estimated from the scans, and
``choose_sensor_height`` decides which one the grid uses, the same way offline
(core/samples.LogFrames) and online (online/forecaster.Forecaster).

One sweep (``fit_ground``): the points are levelled with the sweep's roll and pitch
(T_world_sensor without its yaw), the returns 2.5-25 m away are binned into 1 m
bird's-eye cells, and each cell keeps its lowest return: the road where the cell sees
it, something standing on the road (a car's flank, a bush, a wall's foot) where it does
not, never much below the road. The fullest 0.1 m layer of those minima seeds a plane
z = a x + b y + c fitted with a robust loss (scipy's soft-L1 least squares), so curbs,
parked cars and vegetation weigh little and a slope tilts the plane instead of biasing
it; the plane is then refitted to every return near it (the minima lie a little below
the road's surface), and the height is the LiDAR's distance to the plane along its normal.
Where that plane leans more than REFINE_DEG from the levelling (a leaning odometry frame,
a pitched LiDAR), the returns are levelled again with its normal and refitted, the band
of minima then following the plane from a RANSAC seed, so the height and the normal
(``GroundFit.normal_sensor``, estimation/orientation.py) do not depend on the odometry. A sweep
whose plane rests on fewer than ``MIN_GROUND_CELLS`` cells, or slopes more than
``MAX_SLOPE_DEG``, gives no estimate. Over time (``GroundTracker``,
``estimate_sensor_height``) the median of the sweeps' heights is used, and heights
outside ``HEIGHT_BOUNDS_M`` are refused.
"""
from __future__ import annotations

import logging
from collections import deque
from dataclasses import dataclass, field
from typing import Iterable

import numpy as np
from scipy.optimize import least_squares

from ..io.transforms import invert, yaw_only

log = logging.getLogger(__name__)

RANGE_M = (2.5, 25.0)          # horizontal range of the returns that may be road
CELL_M = 1.0                   # bird's-eye cell whose lowest return is a road candidate
SEED_LAYER_M = 0.1             # layer of cell minima whose fullest one seeds the plane
SEED_BAND_M = 0.5              # cell minima this far from the seed enter the fit
INLIER_M = 0.15                # a cell within this of the plane is road
MAX_FIT_POINTS = 40000         # returns of a sweep fitted (evenly strided)
REFIT_POINTS = 4000            # returns (evenly strided) in the final plane fit
MIN_GROUND_CELLS = 30          # fewer road cells than this: no estimate for the sweep
MAX_SLOPE_DEG = 15.0           # a road leaning more than this from the first guess of up
REFINE_DEG = 1.0               # a plane leaning more than this is refitted levelled on itself
REFINE_ROUNDS = 2
FOLLOW_ROUNDS = 3              # refits of a leaning road's band about its plane
SAMPLED_PLANES = 256           # RANSAC draws that seed the fit of a leaning road
HEIGHT_BOUNDS_M = (0.2, 5.0)   # plausible LiDAR heights above the road
TRACKER_WINDOW = 25            # sweeps in the running median
#: Where base_link's plane lies within this of the estimated road, the mount from TF is
#: kept: half a CPU-preset layer (0.4 m), so the road stays in its layer either way.
TF_TOLERANCE_M = 0.2

#: Below this share of a sweep's returns on the road inside the grid, the grid is taken
#: to miss the road (a wrong height), and the tools and the node warn.
MIN_ROAD_FRACTION = 0.02

SOURCE_OVERRIDE = "override"
SOURCE_TF = "tf"
SOURCE_ESTIMATE = "ground estimate"
SOURCE_TF_UNCHECKED = "tf (no ground estimate)"


@dataclass(frozen=True)
class GroundFit:
    """
    One sweep's road plane.

    height_m: the LiDAR's distance to it along its normal; slope_deg: the normal's angle
    to the first guess of up (the odometry's z); road_cells: its support; normal_sensor:
    (3,) its unit normal, pointing up, in the sensor frame.
    """

    height_m: float
    slope_deg: float
    road_cells: int
    normal_sensor: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]),
                                      compare=False)


@dataclass(frozen=True)
class SensorHeight:
    """
    A log's (or a running window's) height estimate.

    height_m: the median of the sweeps' heights, None when no sweep saw enough road.
    sweeps_used / sweeps_seen: sweeps that gave a height / that were tried.
    spread_m: the interquartile range of those heights (0 for one sweep).
    """

    height_m: float | None
    sweeps_used: int
    sweeps_seen: int
    spread_m: float = 0.0

    @property
    def source(self) -> str:
        return (f"ground estimate ({self.sweeps_used} of {self.sweeps_seen} sweeps, "
                f"spread {self.spread_m:.2f} m)" if self.height_m is not None
                else f"no ground estimate (no road seen in {self.sweeps_seen} sweeps)")


@dataclass(frozen=True)
class MountHeight:
    """
    The height the level_base grid counts from, and why (``choose_sensor_height``).

    height_m: the LiDAR's height above the grid's z = 0 plane.
    source: SOURCE_OVERRIDE, SOURCE_TF, SOURCE_ESTIMATE or SOURCE_TF_UNCHECKED.
    tf_height_m: the LiDAR's height above base_link's plane from the mount.
    estimate: the ground estimate it was checked against (None: none made or none found).
    note: one line for a user: what was chosen and why.
    """

    height_m: float
    source: str
    tf_height_m: float
    estimate: SensorHeight | None
    note: str

    def as_dict(self) -> dict:
        """JSON-ready record (metrics.json, info --json)."""
        est = self.estimate
        return {"height_m": round(self.height_m, 4), "source": self.source,
                "tf_height_m": round(self.tf_height_m, 4),
                "estimated_height_m": (None if est is None or est.height_m is None
                                       else round(est.height_m, 4)),
                "estimate_sweeps": None if est is None else est.sweeps_used,
                "estimate_spread_m": None if est is None else round(est.spread_m, 4),
                "note": self.note}


def level_rotation(T_world_sensor: np.ndarray) -> np.ndarray:
    """(3, 3) rotation taking sensor-frame vectors to a level frame (world z up) at the sensor."""
    T = np.asarray(T_world_sensor, dtype=np.float64)
    return (invert(yaw_only(T)) @ T)[:3, :3]


def _cell_minima(points: np.ndarray) -> np.ndarray:
    """(C, 3) the lowest return of each occupied bird's-eye cell: the road candidates."""
    ij = np.floor(points[:, :2] / CELL_M).astype(np.int64)
    key = (ij[:, 0] + 4096) * 8192 + (ij[:, 1] + 4096)
    order = np.lexsort((points[:, 2], key))  # by cell, lowest first within a cell
    key_sorted = key[order]
    first = np.ones(len(order), dtype=bool)
    first[1:] = key_sorted[1:] != key_sorted[:-1]
    return points[order[first]]


def up_rotation(up: np.ndarray) -> np.ndarray:
    """(3, 3) the smallest rotation taking the direction ``up`` to +z (no twist about z)."""
    u = np.asarray(up, dtype=np.float64)
    u = u / np.linalg.norm(u)
    axis = np.array([u[1], -u[0], 0.0])  # u x z
    s, c = float(np.linalg.norm(axis)), float(u[2])
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                  [-axis[1], axis[0], 0.0]])
    return np.eye(3) + K + K @ K * ((1.0 - c) / s ** 2)


def _sampled_plane(cells: np.ndarray) -> np.ndarray:
    """
    Return the plane (a, b, c) through three cell minima that most cell minima lie on.

    RANSAC (SAMPLED_PLANES draws, a fixed seed: the same sweep gives the same plane),
    among planes leaning at most MAX_SLOPE_DEG and below the LiDAR: where the returns are
    levelled with a poor guess of up, the fullest layer of cell minima is only a strip of
    the road, and a fit seeded there can settle on a plane through the road and the
    kerbs. No library here offers a plain RANSAC plane (scikit-learn is not installed).
    """
    rng = np.random.default_rng(0)
    tri = cells[rng.integers(0, len(cells), size=(SAMPLED_PLANES, 3))]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normal *= np.sign(normal[:, 2:3] + 1e-12)
    length = np.linalg.norm(normal, axis=1)
    ok = length > 1e-6
    normal, tri, length = normal[ok], tri[ok], length[ok]
    a, b = -normal[:, 0] / normal[:, 2], -normal[:, 1] / normal[:, 2]
    c = tri[:, 0, 2] - a * tri[:, 0, 0] - b * tri[:, 0, 1]
    plausible = (normal[:, 2] / length >= np.cos(np.radians(MAX_SLOPE_DEG))) & (c < 0.0)
    if not plausible.any():
        return np.array([0.0, 0.0, float(np.median(cells[:, 2]))])
    a, b, c = a[plausible], b[plausible], c[plausible]
    off = np.abs(cells[None, :, 0] * a[:, None] + cells[None, :, 1] * b[:, None] + c[:, None]
                 - cells[None, :, 2])
    best = int(np.argmax((off <= INLIER_M).sum(axis=1)))
    return np.array([a[best], b[best], c[best]])


def _fit_plane(pts: np.ndarray, follow: bool = False) -> tuple[np.ndarray, int] | None:
    """
    Fit the road plane z = a x + b y + c to returns levelled near road-up: (a, b, c), cells.

    None when too few cells look like road (see the module docstring). follow: the band
    of cell minima that enters the fit is taken about the fitted plane again, FOLLOW_ROUNDS
    times, instead of about the seed layer only: on returns levelled with a poor guess of
    up (a road leaning 10 degrees), the seed layer holds only a strip of the road.
    """
    r = np.hypot(pts[:, 0], pts[:, 1])
    pts = pts[(r >= RANGE_M[0]) & (r <= RANGE_M[1]) & (pts[:, 2] < 0.0)]
    if len(pts) < MIN_GROUND_CELLS:
        return None
    cells = _cell_minima(pts)
    if len(cells) < MIN_GROUND_CELLS:
        return None
    z = cells[:, 2]
    if follow:
        x0 = _sampled_plane(cells)
        near = np.abs(cells[:, :2] @ x0[:2] + x0[2] - z) <= SEED_BAND_M
    else:
        layer = np.floor(z / SEED_LAYER_M).astype(np.int64)
        counts = np.bincount(layer - layer.min())
        # A layer and its two neighbours, so a road that straddles two layers is one mode.
        smoothed = np.convolve(counts, np.ones(3), mode="same")
        seed = (layer.min() + int(np.argmax(smoothed)) + 0.5) * SEED_LAYER_M
        x0 = np.array([0.0, 0.0, seed])
        near = np.abs(z - seed) <= SEED_BAND_M
    if near.sum() < MIN_GROUND_CELLS:
        return None
    xs, ys, zs = cells[near, 0], cells[near, 1], z[near]

    def residual(p: np.ndarray) -> np.ndarray:
        return p[0] * xs + p[1] * ys + p[2] - zs

    fit = least_squares(residual, x0=x0, loss="soft_l1", f_scale=INLIER_M / 2)
    for _ in range(FOLLOW_ROUNDS if follow else 0):
        near = np.abs(cells[:, :2] @ fit.x[:2] + fit.x[2] - z) <= SEED_BAND_M
        if near.sum() < MIN_GROUND_CELLS:
            return None
        xs, ys, zs = cells[near, 0], cells[near, 1], z[near]
        fit = least_squares(residual, x0=fit.x, loss="soft_l1", f_scale=INLIER_M / 2)
    road = int(np.count_nonzero(np.abs(residual(fit.x)) <= INLIER_M))
    # Cell minima sit a little below the road (the lowest of noisy returns): refit the
    # plane to every return near it, so the height is that of the road's surface.
    on_plane = np.abs(pts[:, :2] @ fit.x[:2] + fit.x[2] - pts[:, 2]) <= INLIER_M
    near_road = pts[on_plane][::max(1, int(on_plane.sum()) // REFIT_POINTS)]
    xs, ys, zs = near_road[:, 0], near_road[:, 1], near_road[:, 2]
    if road < MIN_GROUND_CELLS or len(zs) < 3:
        return None
    return least_squares(residual, x0=fit.x, loss="soft_l1", f_scale=INLIER_M / 2).x, road


def fit_ground(points_sensor: np.ndarray, T_world_sensor: np.ndarray | None = None
               ) -> GroundFit | None:
    """
    One sweep's road plane below the LiDAR (see the module docstring), or None.

    points_sensor: (N, >= 3) returns in the sensor frame; T_world_sensor gives the first
    guess of up, the odometry's z (None: the sensor's z). The returns are levelled with
    that guess and the plane fitted; where the plane's normal leans more than REFINE_DEG
    from the guess (a tilted odometry frame, a pitched LiDAR), they are levelled again
    with the normal and refitted, so that the height is the LiDAR's distance to the road
    along the road's own normal whatever the odometry frame.
    """
    pts = np.asarray(points_sensor)[:, :3]
    pts = pts[::max(1, len(pts) // MAX_FIT_POINTS)].astype(np.float64)  # evenly thinned
    pts = pts[np.isfinite(pts).all(axis=1)]
    R = np.eye(3) if T_world_sensor is None else level_rotation(T_world_sensor)
    guess_up = R[2]  # the first guess of up in the sensor frame
    for attempt in range(1 + REFINE_ROUNDS):
        # The first pass as on a level sweep; later ones (a leaning road) follow the plane.
        planed = _fit_plane(pts @ R.T, follow=attempt > 0)
        if planed is None and attempt == 0:
            planed = _fit_plane(pts @ R.T, follow=True)
        if planed is None:
            return None
        (a, b, c), road = planed
        normal_level = np.array([-a, -b, 1.0]) / np.sqrt(1.0 + a * a + b * b)
        normal = R.T @ normal_level  # in the sensor frame
        tilt = float(np.degrees(np.arccos(np.clip(normal @ guess_up, -1.0, 1.0))))
        if tilt > MAX_SLOPE_DEG:
            return None
        if np.degrees(np.arccos(min(1.0, normal_level[2]))) <= REFINE_DEG:
            break
        R = up_rotation(normal)  # level the returns with the road itself, and refit
    return GroundFit(height_m=float(-c / np.sqrt(1.0 + a * a + b * b)), slope_deg=tilt,
                     road_cells=road, normal_sensor=normal)


def _summarise(heights: list[float], seen: int) -> SensorHeight:
    if not heights:
        return SensorHeight(None, 0, seen)
    q1, med, q3 = np.percentile(heights, [25, 50, 75])
    return SensorHeight(float(med), len(heights), seen, float(q3 - q1))


def _bounded(fit: GroundFit | None) -> float | None:
    if fit is None:
        return None
    lo, hi = HEIGHT_BOUNDS_M
    return fit.height_m if lo <= fit.height_m <= hi else None


def summarise_fits(fits: Iterable[GroundFit | None]) -> SensorHeight:
    """Summarise a log's height from its sweeps' fits: the median of those in HEIGHT_BOUNDS_M."""
    heights, seen = [], 0
    for fit in fits:
        seen += 1
        h = _bounded(fit)
        if h is not None:
            heights.append(h)
    return _summarise(heights, seen)


def estimate_sensor_height(sweeps: Iterable[tuple[np.ndarray, np.ndarray | None]]
                           ) -> SensorHeight:
    """
    Estimate a log's LiDAR height above the road: the median over (points, T_world_sensor).

    Sweeps without enough road, or whose height falls outside HEIGHT_BOUNDS_M, are left
    out; ``height_m`` is None when none is left.
    """
    return summarise_fits(fit_ground(points, T) for points, T in sweeps)


class GroundTracker:
    """
    The running height estimate of a live stream: the median of the last ``window`` fits.

    update() fits one sweep and returns the current estimate (a SensorHeight); the online
    forecaster calls it every few sweeps, not on each (a fit costs a few ms).
    """

    def __init__(self, window: int = TRACKER_WINDOW) -> None:
        self._heights: deque[float] = deque(maxlen=int(window))
        self._seen = 0

    def update(self, points_sensor: np.ndarray, T_world_sensor: np.ndarray | None
               ) -> SensorHeight:
        self.add_fit(fit_ground(points_sensor, T_world_sensor))
        return self.estimate

    def add_fit(self, fit: GroundFit | None) -> bool:
        """Count one sweep's fit; True when it gave a height (within HEIGHT_BOUNDS_M)."""
        self._seen += 1
        h = _bounded(fit)
        if h is not None:
            self._heights.append(h)
        return h is not None

    @property
    def estimate(self) -> SensorHeight:
        return _summarise(list(self._heights), self._seen)


def choose_sensor_height(tf_height_m: float, estimate: SensorHeight | None,
                         override_m: float | None = None,
                         tolerance_m: float = TF_TOLERANCE_M) -> MountHeight:
    """
    Choose the height the level_base grid counts from: the one rule, offline and online.

    override_m (a flag or parameter) wins. Else, where the mount from TF puts base_link's
    plane within tolerance_m of the estimated road, the mount is kept; where it does not
    (base_link at the LiDAR, say), the estimate is used. Without an estimate the mount is
    kept, unchecked.
    """
    tf_height_m = float(tf_height_m)
    if override_m is not None:
        return MountHeight(float(override_m), SOURCE_OVERRIDE, tf_height_m, estimate,
                           f"LiDAR {float(override_m):.2f} m above the road (set by the user; "
                           f"the mount from TF says {tf_height_m:.2f} m above base_link)")
    if estimate is None or estimate.height_m is None:
        return MountHeight(tf_height_m, SOURCE_TF_UNCHECKED, tf_height_m, estimate,
                           f"LiDAR {tf_height_m:.2f} m above base_link, taken as the road: "
                           "no road was found in the scans to check it against")
    est = estimate.height_m
    if abs(est - tf_height_m) <= tolerance_m:
        return MountHeight(tf_height_m, SOURCE_TF, tf_height_m, estimate,
                           f"LiDAR {tf_height_m:.2f} m above base_link, which lies on the road "
                           f"(estimated {est:.2f} m)")
    return MountHeight(est, SOURCE_ESTIMATE, tf_height_m, estimate,
                       f"LiDAR {est:.2f} m above the road, estimated from the scans: the mount "
                       f"puts it {tf_height_m:.2f} m above base_link, so base_link is "
                       f"{est - tf_height_m:+.2f} m off the road; the grid counts z from the "
                       "road (override: --sensor-height, node parameter sensor_height)")


def road_fraction(points_ref: np.ndarray, z_range: tuple[float, float], band_m: float = 0.3
                  ) -> float:
    """
    Share of a sweep's returns (in a level_base reference frame) that lie on the road.

    The returns within band_m of z = 0 that also fall inside the grid's z_range, over all
    returns: near 0 when the grid misses the road (a wrong mount height), which the
    callers warn about.
    """
    z = np.asarray(points_ref)[:, 2]
    if len(z) == 0:
        return 0.0
    lo, hi = max(-band_m, z_range[0]), min(band_m, z_range[1])
    return float(np.count_nonzero((z >= lo) & (z < hi)) / len(z)) if hi > lo else 0.0
