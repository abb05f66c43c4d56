"""
Counters of the forecaster node and their /diagnostics report.

`PipelineStats` is plain Python (thread-safe, filled from the executor thread and the
inference worker); `diagnostic_array` turns a snapshot into diagnostic_msgs with
WARN / ERROR levels from the node's thresholds. Three statuses are reported:
``forecaster: latency`` (pipeline latency and processing time, the network's engine and
the CPU's features), ``forecaster: input``
(clouds received, dropped by inference, bad input by kind, odometry problems) and
``forecaster: buffer`` (history length, resets, whether a forecast can be made yet).
"""
from __future__ import annotations

import threading
import time
from collections import Counter, deque
from dataclasses import dataclass

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

# Bad-input kinds counted separately (docs/node.md lists them).
BAD_INPUT_KINDS = ("malformed_cloud", "unknown_frame", "no_odometry", "odometry_late",
                   "stamp_backwards", "duplicate_stamp", "odometry_frame_mismatch",
                   "transform_missing", "forecast_failed")
#: Input stamps further than this from the node's clock are not that clock's (a bag
#: replayed without /clock, a sensor on another clock): no latency can be told from them.
CLOCK_MISMATCH_S = 10.0


def pipeline_latency_ms(now_ns: int, stamp_ns: int) -> float | None:
    """Return now - stamp in ms; None when the stamp is not this clock's (CLOCK_MISMATCH_S)."""
    offset_ns = int(now_ns) - int(stamp_ns)
    if abs(offset_ns) > CLOCK_MISMATCH_S * 1e9:
        return None
    return offset_ns * 1e-6


def clock_mismatch_text(sim_time: bool) -> str:
    """Return the latency status text while the input stamps are not the node's clock's."""
    if sim_time:
        return "n/a: input stamps are not the sim clock's (use_sim_time: is /clock the bag's?)"
    return "n/a: input stamps are not this clock's (replay without /clock?)"


@dataclass(frozen=True)
class Thresholds:
    latency_warn_ms: float
    latency_error_ms: float
    drop_warn_ratio: float
    drop_error_ratio: float
    stale_input_s: float


class PipelineStats:
    """Thread-safe counters and rolling windows (last `window` events) of the node."""

    def __init__(self, window: int = 100):
        self._lock = threading.Lock()
        self.clouds = 0
        self.frames_buffered = 0
        self.forecasts = 0
        self.dropped = 0
        self.bad = Counter()
        self.occupancy_truncated = 0
        self.last_cloud_monotonic: float | None = None
        self.history_frames = 0
        self.history_resets = 0
        self.waiting_reason = "no cloud yet"
        self._latency_ms: deque[float] = deque(maxlen=window)
        self._processing_ms: deque[float] = deque(maxlen=window)
        # 1 = the cloud was skipped by inference (a newer one replaced it), 0 = forecast.
        self._drop_events: deque[int] = deque(maxlen=window)
        self._forecast_times: deque[float] = deque(maxlen=window)
        self._callback_ms: deque[float] = deque(maxlen=window)
        self._stage_ms: deque[dict[str, float]] = deque(maxlen=window)  # per forecast
        # Forecasts made without an output because nobody subscribed to it, by output;
        # "all": due forecasts not made at all, as no output had a subscriber.
        self.unheard: Counter = Counter()
        # Where the pose and the extrinsic come from (reported with the input status).
        self.sources: dict[str, str] = {}
        # 1 = the forecast's input stamp was not this clock's (no latency), 0 = it was.
        self._off_clock: deque[int] = deque(maxlen=window)
        self.clock_offset_s: float | None = None  # node clock - input stamp, last forecast
        # The network's engine and why, the CPU's features (reported with the latency).
        self.engine: dict[str, str] = {}

    def set_engine(self, backend: str, precision: str, reason: str, times: str,
                   cpu: str) -> None:
        with self._lock:
            self.engine = {"engine": f"{backend} {precision}", "engine_reason": reason,
                           "engine_times": times, "cpu": cpu}

    def set_sources(self, **sources: str) -> None:
        with self._lock:
            self.sources.update(sources)

    def cloud_received(self) -> None:
        with self._lock:
            self.clouds += 1
            self.last_cloud_monotonic = time.monotonic()

    def frame_buffered(self, history_frames: int, history_resets: int) -> None:
        with self._lock:
            self.frames_buffered += 1
            self.history_frames = history_frames
            self.history_resets = history_resets

    def occupancy_was_truncated(self) -> None:
        with self._lock:
            self.occupancy_truncated += 1

    def bad_input(self, kind: str) -> None:
        with self._lock:
            self.bad[kind] += 1

    def dropped_frame(self) -> None:
        with self._lock:
            self.dropped += 1
            self._drop_events.append(1)

    def outputs_unheard(self, outputs) -> None:
        with self._lock:
            self.unheard.update(outputs)

    def waiting(self, reason: str) -> None:
        with self._lock:
            self.waiting_reason = reason

    def cloud_callback_took(self, ms: float) -> None:
        with self._lock:
            self._callback_ms.append(ms)

    def forecast_published(self, latency_ms: float | None, processing_ms: float,
                           timings_ms: dict[str, float] | None = None,
                           clock_offset_s: float | None = None) -> None:
        """Count a forecast out; latency_ms None: its input stamp was not this clock's."""
        with self._lock:
            if timings_ms is not None:
                self._stage_ms.append(dict(timings_ms))
            self.forecasts += 1
            if latency_ms is not None:
                self._latency_ms.append(latency_ms)
            self._off_clock.append(int(latency_ms is None))
            self.clock_offset_s = clock_offset_s
            self._processing_ms.append(processing_ms)
            self._drop_events.append(0)
            self._forecast_times.append(time.monotonic())
            self.waiting_reason = ""

    def snapshot(self) -> dict:
        """Return a consistent copy of every figure (percentiles over the rolling window)."""
        with self._lock:
            lat = np.array(self._latency_ms, dtype=np.float64)
            proc = np.array(self._processing_ms, dtype=np.float64)
            drops = list(self._drop_events)
            cb = np.array(self._callback_ms, dtype=np.float64)
            stage_rows = list(self._stage_ms)
            times = list(self._forecast_times)
            snap = {
                "clouds": self.clouds, "frames_buffered": self.frames_buffered,
                "forecasts": self.forecasts, "dropped": self.dropped,
                "bad": dict(self.bad), "unheard": dict(self.unheard),
                "occupancy_truncated": self.occupancy_truncated,
                "history_frames": self.history_frames, "history_resets": self.history_resets,
                "waiting_reason": self.waiting_reason, "sources": dict(self.sources),
                "stamps_off_clock": int(sum(self._off_clock)),
                "clock_offset_s": self.clock_offset_s, "engine": dict(self.engine),
                "since_last_cloud_s": (None if self.last_cloud_monotonic is None
                                       else time.monotonic() - self.last_cloud_monotonic),
            }
        snap["latency_ms_p50"] = float(np.percentile(lat, 50)) if lat.size else None
        snap["latency_ms_p95"] = float(np.percentile(lat, 95)) if lat.size else None
        snap["latency_ms_last"] = float(lat[-1]) if lat.size else None
        snap["processing_ms_p50"] = float(np.percentile(proc, 50)) if proc.size else None
        snap["processing_ms_p95"] = float(np.percentile(proc, 95)) if proc.size else None
        snap["cloud_callback_ms_p95"] = float(np.percentile(cb, 95)) if cb.size else None
        # Each stage's median over the window's forecasts that ran it (the render only
        # runs while someone takes the rendered scans).
        names = dict.fromkeys(k for row in stage_rows for k in row)
        snap["stage_ms"] = {k: float(np.median([row[k] for row in stage_rows if k in row]))
                            for k in names}
        snap["drop_ratio"] = float(np.mean(drops)) if drops else 0.0
        snap["forecasts_per_s"] = (float((len(times) - 1) / (times[-1] - times[0]))
                                   if len(times) >= 2 and times[-1] > times[0] else 0.0)
        return snap


def levels(snap: dict, th: Thresholds) -> dict[str, tuple[int, str]]:
    """(level 0 OK / 1 WARN / 2 ERROR, message) of the latency, input and buffer statuses."""
    out = {}
    p95 = snap["latency_ms_p95"]
    off_clock = snap.get("stamps_off_clock", 0)
    if p95 is None and off_clock:
        out["latency"] = (1, clock_mismatch_text(bool(snap.get("sim_time"))))
    elif p95 is None:
        out["latency"] = (0, "no forecast yet")
    elif p95 > th.latency_error_ms:
        out["latency"] = (2, f"p95 pipeline latency {p95:.0f} ms > {th.latency_error_ms:g} ms")
    elif p95 > th.latency_warn_ms:
        out["latency"] = (1, f"p95 pipeline latency {p95:.0f} ms > {th.latency_warn_ms:g} ms")
    else:
        out["latency"] = (0, f"p95 pipeline latency {p95:.0f} ms")
    if p95 is not None and off_clock:
        level, text = out["latency"]
        out["latency"] = (max(level, 1), f"{text}; {off_clock} of the last forecasts' input "
                                         "stamps were not this clock's")

    ratio = snap["drop_ratio"]
    stale = snap["since_last_cloud_s"]
    bad = sum(snap["bad"].values())
    if stale is None:
        out["input"] = (1, "no cloud received yet")
    elif th.stale_input_s > 0 and stale > th.stale_input_s:
        out["input"] = (2, f"no cloud for {stale:.1f} s")
    elif ratio > th.drop_error_ratio:
        out["input"] = (2, f"inference skips {100 * ratio:.0f} % of clouds")
    elif ratio > th.drop_warn_ratio:
        out["input"] = (1, f"inference skips {100 * ratio:.0f} % of clouds (newest win)")
    elif bad:
        out["input"] = (0, f"{bad} bad inputs skipped so far")
    else:
        out["input"] = (0, "ok")

    if snap["waiting_reason"]:
        out["buffer"] = (1, snap["waiting_reason"])
    else:
        out["buffer"] = (0, f"{snap['history_frames']} frames buffered")
    return out


def diagnostic_array(snap: dict, th: Thresholds, stamp, hardware_id: str):
    """
    Build the diagnostic_msgs/DiagnosticArray of the latency, input and buffer statuses.

    The self-check's status is added when ``snap["self_check"]`` holds its summary;
    key-values from `snap`.
    """
    def kv(**items) -> list:
        return [KeyValue(key=k, value=_fmt(v)) for k, v in items.items()]

    lv = levels(snap, th)
    values = {
        "latency": kv(latency_ms_p50=snap["latency_ms_p50"], latency_ms_p95=snap["latency_ms_p95"],
                      latency_ms_last=snap["latency_ms_last"],
                      processing_ms_p50=snap["processing_ms_p50"],
                      processing_ms_p95=snap["processing_ms_p95"],
                      forecasts_per_s=snap["forecasts_per_s"],
                      cloud_callback_ms_p95=snap["cloud_callback_ms_p95"],
                      clock_offset_s=snap.get("clock_offset_s"),
                      stamps_off_clock=snap.get("stamps_off_clock", 0),
                      sim_time=bool(snap.get("sim_time")), **snap.get("engine", {}),
                      **{f"stage_{k}_ms": v for k, v in snap["stage_ms"].items()},
                      warn_ms=th.latency_warn_ms, error_ms=th.latency_error_ms),
        "input": kv(clouds=snap["clouds"], forecasts=snap["forecasts"],
                    dropped_frames=snap["dropped"], drop_ratio=snap["drop_ratio"],
                    since_last_cloud_s=snap["since_last_cloud_s"],
                    occupancy_truncated=snap["occupancy_truncated"], **snap["sources"],
                    **{f"unsubscribed_{k}": v for k, v in sorted(snap["unheard"].items())},
                    **{f"bad_{k}": snap["bad"].get(k, 0) for k in BAD_INPUT_KINDS}),
        "buffer": kv(history_frames=snap["history_frames"], history_resets=snap["history_resets"],
                     frames_buffered=snap["frames_buffered"], waiting=snap["waiting_reason"]),
    }
    statuses = ["latency", "input", "buffer"]
    check = snap.get("self_check")
    if check is not None:
        statuses.append("self-check")
        lv["self-check"] = self_check_level(check)
        values["self-check"] = kv(checks=check["checks"],
                                  skipped_busy=check["skipped"], window=check["window"],
                                  horizon_s=check["horizon_s"], model_l1_m=check["model_l1"],
                                  ray_tracing_l1_m=check["baseline_l1"], ratio=check["ratio"],
                                  last_check_ms=check["last_check_ms"])
    msg = DiagnosticArray()
    msg.header.stamp = stamp
    for key in statuses:
        level, text = lv[key]
        msg.status.append(DiagnosticStatus(level=bytes([level]), name=f"forecaster: {key}",
                                           message=text, hardware_id=hardware_id,
                                           values=values[key]))
    return msg


def self_check_level(check: dict) -> tuple[int, str]:
    """WARN when the forecast does worse than the past scans (the paper's ray tracing)."""
    if not check["window"]:
        return 0, "no forecast checked against its sweep yet"
    text = (f"near-field L1 at {check['horizon_s']:.1f} s: forecast {check['model_l1']:.2f} m, "
            f"past scans (ray tracing) {check['baseline_l1']:.2f} m over the last "
            f"{check['window']} checks")
    if check["ratio"] > 1.0:
        return 1, "forecast worse than the past scans: " + text
    return 0, text


def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.3f}"
    return str(v)


def parse_diagnostics(msg) -> dict[str, dict[str, str]]:
    """{status name: {key: value}} of a DiagnosticArray (for tests, demo and bench)."""
    out = {}
    for st in msg.status:
        d = {kv.key: kv.value for kv in st.values}
        level = st.level[0] if isinstance(st.level, (bytes, bytearray)) else int(st.level)
        d["_level"] = str(level)
        d["_message"] = st.message
        out[st.name] = d
    return out
