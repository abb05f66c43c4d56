"""
Novel views of a forecast made at one sweep of a bag (``occ-forecast render``).

One way through, the online forecaster's: the bag's posed frames (core/samples.frames_from_bag,
with the LiDAR height the mount rule chose for the log, as ``evaluate`` takes them) go into a
Forecaster up to the chosen sweep t0, and Forecaster.forecast gives the density of every
future step. Rays cast from viewpoints through it (core/views.render_rays, the renderer of
the node's future scans) give

  a LiDAR model (sensors.get_sensor)      Forecaster.render_scans: the rendered future scan
                                          seen from each viewpoint;
  a pinhole camera (core/camera)          a dense depth image per step (distance along each
                                          pixel's ray) and its back-projected cloud.

Viewpoints are poses in the forecast's reference frame, the grid's frame at t0
(io/viewpoints: ``--pose``, ``--trajectory``); by default the vehicle's own future LiDAR
poses, from the log where it has sweeps at those times (else the Forecaster's motion model).
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from .. import sensors
from ..core import views
from ..core.camera import PinholeCamera
from ..core.samples import LogOptions, frames_from_bag, nearest_frames
from ..errors import OccForecastError
from .forecaster import Forecast, Forecaster


class RenderError(OccForecastError, ValueError):
    """A sweep or view that cannot be rendered; the message names the value and the range."""


@dataclass
class BagForecast:
    """
    The forecast at one sweep of a bag.

    forecast: the Forecast (density, reference frame, future poses). sweep_index: the
    sweep t0 among the bag's posed sweeps (0 = the first); n_sweeps: how many there are.
    log_note: where the poses and LiDAR height came from. future_poses: "log" (the bag's
    own sweeps at the future times) or the motion model that extrapolated them.
    """

    forecast: Forecast
    bag: Path
    sweep_index: int
    n_sweeps: int
    log_note: str
    future_poses: str

    @property
    def T_ref_future(self) -> np.ndarray:
        """(T, 4, 4) the vehicle's future LiDAR poses in the reference frame."""
        return self.forecast.T_ref_future


def parse_at(text: str) -> int:
    """Return the integer of ``--at`` (a sweep index or a stamp in nanoseconds)."""
    try:
        return int(str(text).strip())
    except ValueError:
        raise RenderError(f"--at {text!r}: expected a sweep index or an integer stamp in "
                          "nanoseconds") from None


def choose_sweep(stamps: list[int], at: int, forecaster: Forecaster, source: str) -> int:
    """
    Return the index of the sweep ``at`` names among ``stamps`` (increasing, ns).

    A value below len(stamps) is an index; any other is a stamp, which takes the nearest
    sweep within horizon.tolerance_s. The sweep must have the history of a forecast (the
    model's n_input sweeps at its input period); errors name the valid ranges.
    """
    h = forecaster.config.horizon
    n = len(stamps)
    if n == 0:
        raise RenderError(f"{source}: no posed sweeps")
    if 0 <= at < n:
        index = at
    else:
        j = bisect.bisect_left(stamps, at)
        near = [i for i in (j - 1, j) if 0 <= i < n]
        index = min(near, key=lambda i: abs(stamps[i] - at))
        if abs(stamps[index] - at) > h.tolerance_ns:
            raise RenderError(f"--at {at}: neither a sweep index of {source} (0..{n - 1}) nor "
                              f"the stamp of one of its sweeps ({stamps[0]}..{stamps[-1]} ns, "
                              f"within {h.tolerance_s:g} s)")
    usable = [i for i in range(n) if nearest_frames(
        stamps, [stamps[i] + off for off in h.input_offsets_ns], h.tolerance_ns) is not None]
    if index in usable:
        return index
    need = (f"the model takes {h.n_input} sweeps {h.input_period_s:g} s apart "
            f"(within {h.tolerance_s:g} s)")
    if not usable:
        raise RenderError(f"{source}: no sweep has the history of a forecast: {need}")
    span = f"sweeps {usable[0]}..{usable[-1]}"
    if len(usable) != usable[-1] - usable[0] + 1:
        span += f" ({len(usable)} of them)"
    raise RenderError(f"--at {at}: sweep {index} ({stamps[index]} ns) of {source} has too little "
                      f"history for a forecast: {need}; {span} have it "
                      f"(stamps {stamps[usable[0]]}..{stamps[usable[-1]]} ns)")


def forecast_at(forecaster: Forecaster, bag: str | Path, at: int,
                log: LogOptions | None = None) -> BagForecast:
    """
    Return the forecast at sweep ``at`` of ``bag`` (choose_sweep says how ``at`` is read).

    The Forecaster takes the log's LiDAR height and grid orientation (its sensor_height_m
    and log_orientation are set to them), the
    sweeps before t0 as history, and the logged future LiDAR poses where the bag has
    sweeps within tolerance of every future time.
    """
    bag = Path(bag)
    h = forecaster.config.horizon
    frames = frames_from_bag(bag, log, forecaster.config.grid)
    forecaster.sensor_height_m = frames.mount.height_m
    forecaster.log_orientation = frames.orientation
    posed = list(frames.reader.frames(points=False))
    stamps = [f.stamp_ns for f in posed]
    index = choose_sweep(stamps, at, forecaster, str(bag))
    t0 = stamps[index]
    oldest = t0 - forecaster.history_span_ns
    forecaster.reset()
    for i, frame in enumerate(frames):
        if frame.stamp_ns >= oldest:
            forecaster.add_frame(frame)
        if i >= index:
            break
    picked = nearest_frames(stamps, [t0 + off for off in h.output_offsets_ns], h.tolerance_ns)
    future_world = None if picked is None else np.stack([posed[j].T_world_sensor for j in picked])
    fc = forecaster.forecast(t0, future_world, render_future=False, visibility=False)
    return BagForecast(fc, bag, index, len(stamps), frames.describe(),
                       "log" if picked is not None else forecaster.motion_model)


def _sigma(forecaster: Forecaster, fc: Forecast) -> torch.Tensor:
    return torch.from_numpy(fc.sigma)[None].to(forecaster.device)


def _check_views(fc: Forecast, T_ref_views: np.ndarray) -> np.ndarray:
    T = np.asarray(T_ref_views, dtype=np.float64)
    if T.shape != (len(fc.times_s), 4, 4):
        raise RenderError(f"{T.shape[0] if T.ndim == 3 else T.shape} viewpoints for "
                          f"{len(fc.times_s)} future steps")
    return T


@dataclass
class CameraViews:
    """
    Depth images of one camera, one per future step.

    depth: (T, H, W) float32 metres along each pixel's ray; escaped pixels keep the
    renderer's depth (with the median estimate: where the ray leaves the grid), pixels
    whose ray never enters the grid are NaN. status: (T, H, W) uint8 core/views codes
    (0 surface, 1 escaped, 2 outside). points: (T, H, W, 3) back-projected, reference frame.
    """

    camera: PinholeCamera
    T_ref_views: np.ndarray
    depth: np.ndarray
    status: np.ndarray
    points: np.ndarray

    def cloud(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """(N, 3) points and (N,) depths of step k's surface pixels (the dense cloud)."""
        keep = self.status[k] == views.SURFACE
        return self.points[k][keep], self.depth[k][keep]


def render_camera(forecaster: Forecaster, fc: Forecast, camera: PinholeCamera,
                  T_ref_views: np.ndarray) -> CameraViews:
    """Render the camera at T_ref_views (T, 4, 4) through the forecast's future steps."""
    T = _check_views(fc, T_ref_views)
    origins, dirs = views.pose_rays(T, camera.origins(), camera.directions())
    res = views.render_rays(_sigma(forecaster, fc), origins, dirs, forecaster.config.grid,
                            forecaster.depth_estimate)
    return CameraViews(camera, T, camera.image(res.depth).astype(np.float32),
                       camera.image(res.status()),
                       res.points().reshape(len(T), camera.height, camera.width, 3))


@dataclass
class SensorViews:
    """
    Rendered future scans of one LiDAR model, one per future step (reference frame).

    points / ranges: per step the (N, 3) returns and their depths along the ray.
    counts: per step the rays, the returns, the escaped rays, those that never enter the
    grid, and the surfaces outside the sensor's range.
    """

    sensor: sensors.SensorModel
    T_ref_views: np.ndarray
    points: list[np.ndarray]
    ranges: list[np.ndarray]
    counts: list[dict[str, int]]


def render_sensor(forecaster: Forecaster, fc: Forecast, sensor: sensors.SensorModel,
                  T_ref_views: np.ndarray) -> SensorViews:
    """Render the LiDAR model's sweep from T_ref_views (T, 4, 4) through the future steps."""
    T = _check_views(fc, T_ref_views)
    res, keep = forecaster.render_scans(_sigma(forecaster, fc), T, sensor)
    pts = res.points()
    points, ranges, counts = [], [], []
    for k in range(len(T)):
        points.append(pts[k][keep[k]].astype(np.float32))
        ranges.append(res.depth[k][keep[k]].astype(np.float32))
        counts.append({"rays": int(res.depth.shape[1]), "returns": int(keep[k].sum()),
                       "escaped": int(res.escaped[k].sum()),
                       "outside": int((~res.entered[k]).sum()),
                       "out_of_range": int((res.surface[k] & ~keep[k]).sum())})
    return SensorViews(sensor, T, points, ranges, counts)


def outside_note(T_ref_view: np.ndarray, grid, n_outside: int, n_rays: int) -> str | None:
    """
    Return a line saying that rays of a view never enter the grid, or None when all do.

    It says where the viewpoint is when it lies outside the grid, and that the depth of
    those rays is NaN.
    """
    if n_outside == 0:
        return None
    p = np.asarray(T_ref_view, dtype=np.float64)[:3, 3]
    lower, upper = np.asarray(grid.lower), np.asarray(grid.upper)
    where = ("lies outside the grid" if np.any(p < lower) or np.any(p >= upper)
             else "lies inside the grid")
    box = ", ".join(f"{a} {lo:g}..{hi:g}" for a, lo, hi in zip("xyz", lower, upper))
    what = ("no ray enters the grid (it looks away from it)" if n_outside == n_rays
            else f"{n_outside} of {n_rays} rays ({100 * n_outside / n_rays:.1f} %) never enter "
                 "the grid")
    return (f"the viewpoint at ({p[0]:.2f}, {p[1]:.2f}, {p[2]:.2f}) m {where} ({box} m): "
            f"{what}; their depth is NaN")


def pose_numbers(T_ref_view: np.ndarray) -> dict[str, float]:
    """x, y, z (m), yaw and pitch (degrees) of a viewpoint made by io/viewpoints.view_pose."""
    T = np.asarray(T_ref_view, dtype=np.float64)
    fwd = T[:3, 0]
    return {"x": float(T[0, 3]), "y": float(T[1, 3]), "z": float(T[2, 3]),
            "yaw": math.degrees(math.atan2(fwd[1], fwd[0])),
            "pitch": math.degrees(math.asin(float(np.clip(-fwd[2], -1.0, 1.0))))}


def world_poses(fc: Forecast, T_ref_views: np.ndarray) -> np.ndarray:
    """(T, 4, 4) the viewpoints in the world frame."""
    return fc.T_world_ref @ np.asarray(T_ref_views, dtype=np.float64)
