"""
Online self-check: past forecasts scored against the sweeps that arrive at their horizon.

A forecast made at t0 predicts a density for t0 + T, T its horizon (the last future
time). When a real sweep arrives at about that time, its returns are query rays from
the sweep's real origin: rendered through the forecast's density for T they give the
model's depths, and the paper's nearest-angle ray tracing over the forecast's own past
returns gives the baseline's, both scored like a frame of the paper protocol
(near-field L1 = sum of the clamped errors / the frame's ray count,
``metrics.paper_ray_errors``). Over a window of recent checks the running means and
their ratio tell a planner, online and without labels, whether the forecast is doing
worse than the past scans would (ratio > 1).

Cost is bounded: at most ``max_waiting`` forecasts wait at a time, spread evenly over
the horizon (a faster forecaster has some of its forecasts skipped), each keeping only
its density for T; a check thins the sweep evenly to ``max_rays`` query rays, renders one
time slice (early stop) and builds one k-d tree over the forecast's past returns, thinned
evenly to at most ``MAX_PAST_POINTS`` (about 15 ms with 1024 rays on the 2-core CPU for a
VLP-16, BENCHMARKS.md "Node"; 24 ms for an HDL-64E instead of 72 unthinned).
"""
from __future__ import annotations

import threading
import time
from collections import deque
from dataclasses import dataclass

import numpy as np
import torch

from ..evaluation.baseline import nearest_angle_ranges
from ..config import Config
from ..io.frames import Frame
from ..evaluation.metrics import paper_ray_errors
from ..core.rays import points_along_rays
from ..core.render import render
from ..core.samples import remove_ego
from ..io.transforms import invert, transform_points

__all__ = ["SelfCheck", "CheckResult", "MAX_PAST_POINTS", "BUSY_PERIOD_S"]

#: The past returns a check's baseline searches, evenly thinned to at most this many: on
#: the real HDL-64E drive (5 sweeps, 600k returns) 200k move its near-field L1 by 0.005 m
#: (0.4 %; the checks scatter by 0.13 m) and cost 24 ms a check instead of 72.
MAX_PAST_POINTS = 200_000
#: Under load (the next forecast computing or waiting), at most one check per this much
#: sensor time: on a dense LiDAR the checks, up to 6 a second at 24 ms each, took the cores
#: the forecasts needed (BENCHMARKS.md "Dense LiDARs").
BUSY_PERIOD_S = 1.0


@dataclass
class CheckResult:
    """One forecast step scored against a real sweep."""

    forecast_stamp_ns: int
    sweep_stamp_ns: int
    horizon_s: float
    rays: int
    model_l1: float
    baseline_l1: float


@dataclass
class _Waiting:
    stamp_ns: int
    horizon_stamp_ns: int       # t0 + T
    sigma: np.ndarray           # (Z, Y, X) float32, the density for t0 + T
    T_ref_world: np.ndarray
    past_points: np.ndarray     # (M, 3) float32, reference frame


class SelfCheck:
    """
    Scores of recent forecasts against the sweeps that arrive at their horizons.

    Remembers recent forecasts (``remember``) and scores each against the sweep that
    arrives at its horizon (``check``); ``summary`` gives the running figures. Thread-safe.

    Args:
    ----
        config: the forecaster's config (grid, horizon, ego box).
        max_rays: query rays per check (the sweep is thinned evenly to this many).
        window: how many recent checks the running means cover.
        max_waiting: forecasts waiting at most (memory: one density slice each).
        depth_estimate: the forecast's depth per ray, as the Forecaster renders it.

    """

    def __init__(self, config: Config, max_rays: int = 2048, window: int = 50,
                 max_waiting: int = 6, depth_estimate: str = "median"):
        if max_rays < 1 or window < 1 or max_waiting < 1:
            raise ValueError(f"self-check max_rays = {max_rays}, window = {window} and "
                             f"max_waiting = {max_waiting} must be >= 1")
        self.config = config
        self.max_rays = int(max_rays)
        self.depth_estimate = depth_estimate
        h = config.horizon
        self.horizon_s = h.output_span_s
        self.horizon_ns = h.output_offsets_ns[-1]
        self.tolerance_ns = h.tolerance_ns
        # Forecasts closer together than this share a check: the waiting ones then span
        # the horizon evenly however fast the forecaster runs.
        self.spacing_ns = self.horizon_ns // max_waiting
        self._waiting: deque[_Waiting] = deque(maxlen=max_waiting)
        self._results: deque[CheckResult] = deque(maxlen=window)
        self._checks = 0
        self._skipped = 0
        self._last_checked_ns: int | None = None  # the sweep stamp of the newest check
        self._last_ms = float("nan")
        self._lock = threading.Lock()

    def remember(self, stamp_ns: int, sigma: np.ndarray, T_world_ref: np.ndarray,
                 past_points: np.ndarray) -> bool:
        """
        Remember a new forecast.

        The arguments are Forecast fields; sigma (T, Z, Y, X); past_points = its input
        returns, reference frame. False when it is skipped (too close to the last one).
        """
        stamp_ns = int(stamp_ns)
        with self._lock:
            if self._waiting and stamp_ns - self._waiting[-1].stamp_ns < self.spacing_ns \
                    and stamp_ns >= self._waiting[-1].stamp_ns:
                return False
        past = np.asarray(past_points, dtype=np.float32).reshape(-1, 3)
        if len(past) > MAX_PAST_POINTS:
            past = past[np.linspace(0, len(past) - 1, MAX_PAST_POINTS).astype(np.int64)]
        item = _Waiting(stamp_ns, stamp_ns + self.horizon_ns,
                        np.array(sigma[-1], dtype=np.float32),  # a copy: the rest can go
                        invert(np.asarray(T_world_ref, np.float64)),
                        np.array(past, dtype=np.float32))
        with self._lock:
            self._waiting.append(item)
        return True

    def forget(self) -> None:
        """Drop the waiting forecasts (the forecaster's history was reset); keep the figures."""
        with self._lock:
            self._waiting.clear()

    def check(self, frame: Frame, busy: bool = False) -> CheckResult | None:
        """
        Score the waiting forecast whose horizon is ``frame``'s stamp, once.

        The stamp matches within the horizon's tolerance; None when none is. ``busy``: the
        next forecast is being computed or waits, so this check would take cores from it;
        then a check runs only when the last one is ``BUSY_PERIOD_S`` of sensor time old,
        and the matching forecast is dropped otherwise (counted as skipped): under load
        the diagnostic yields to the forecasts, and still reports once a second.
        """
        stamp = int(frame.stamp_ns)
        with self._lock:
            # Forecasts whose horizon is already past can no longer be checked.
            while self._waiting and self._waiting[0].horizon_stamp_ns < stamp - self.tolerance_ns:
                self._waiting.popleft()
            item = next((w for w in self._waiting
                         if abs(w.horizon_stamp_ns - stamp) <= self.tolerance_ns), None)
            if item is not None:
                self._waiting.remove(item)  # scored once
                last = self._last_checked_ns
                if busy and last is not None and 0 <= stamp - last < BUSY_PERIOD_S * 1e9:
                    self._skipped += 1
                    item = None
        if item is None:
            return None
        t_start = time.perf_counter()
        result = self._score(item, frame)
        if result is not None:
            with self._lock:
                self._results.append(result)
                self._checks += 1
                self._last_checked_ns = stamp
                self._last_ms = (time.perf_counter() - t_start) * 1e3
        return result

    def _score(self, item: _Waiting, frame: Frame) -> CheckResult | None:
        grid = self.config.grid
        pts = np.asarray(frame.points, np.float32).reshape(-1, 3)
        pts = pts[remove_ego(pts, self.config.samples)]
        if len(pts) == 0:
            return None
        if len(pts) > self.max_rays:  # even thinning keeps every beam's share
            pts = pts[np.linspace(0, len(pts) - 1, self.max_rays).round().astype(np.int64)]
        T_ref_sensor = item.T_ref_world @ np.asarray(frame.T_world_sensor, np.float64)
        ends = transform_points(T_ref_sensor, pts)
        origin = T_ref_sensor[:3, 3]
        origins = np.broadcast_to(origin, ends.shape)
        n = len(ends)
        result = render(torch.from_numpy(item.sigma[None, None]),
                        torch.from_numpy(origins[None].astype(np.float32)),
                        torch.from_numpy(ends[None].astype(np.float32)),
                        torch.zeros(1, n, dtype=torch.int64), torch.ones(1, n, dtype=torch.bool),
                        grid, early_stop_eps=1e-4)
        model_depth = result.estimate(self.depth_estimate)[0].double().numpy()
        model_depth[~result.valid[0].numpy()] = np.nan
        baseline_depth = nearest_angle_ranges(item.past_points, origin, ends, workers=1)
        figures = []
        for depth in (model_depth, baseline_depth):
            l1, _, counted, scored = paper_ray_errors(
                origins, ends, points_along_rays(origins, ends, depth), grid)
            figures.append(float(l1[scored].sum() / counted.sum()) if counted.any() else np.nan)
        if not all(np.isfinite(figures)):
            return None
        return CheckResult(item.stamp_ns, int(frame.stamp_ns), self.horizon_s, n, *figures)

    def summary(self) -> dict[str, float]:
        """
        Return the running means over the window.

        The keys: checks (in all), skipped (forecasts left unchecked while the forecaster
        was busy, ``check``), window, horizon_s (mean), model_l1, baseline_l1 (metres),
        ratio = model_l1 / baseline_l1 (NaN before the first check) and last_check_ms (the
        newest check's cost).
        """
        with self._lock:
            results = list(self._results)
            checks, skipped, last_ms = self._checks, self._skipped, self._last_ms
        if not results:
            return {"checks": checks, "skipped": skipped, "window": 0, "horizon_s": np.nan,
                    "model_l1": np.nan, "baseline_l1": np.nan, "ratio": np.nan,
                    "last_check_ms": last_ms}
        model = float(np.mean([r.model_l1 for r in results]))
        baseline = float(np.mean([r.baseline_l1 for r in results]))
        return {"checks": checks, "skipped": skipped, "window": len(results),
                "horizon_s": float(np.mean([r.horizon_s for r in results])),
                "model_l1": model, "baseline_l1": baseline,
                "ratio": model / baseline if baseline > 0 else np.nan, "last_check_ms": last_ms}
