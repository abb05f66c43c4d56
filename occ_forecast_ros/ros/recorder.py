"""
Subscribes to every output of a forecaster node and keeps them as numpy records.

Used by `make demo`, the node benchmark and the end-to-end tests (through
test/node_probe.py). Arrival times are wall-clock (time.time_ns) so that, with
restamped input (`occ-forecast replay --restamp`), arrival - stamp is the true
input-stamp-to-delivery latency.
"""
from __future__ import annotations

import threading
import time
from collections import defaultdict
from dataclasses import dataclass, field

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import OccupancyGrid
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import Float64

from ..io import pointcloud2
from .conversions import stamp_to_ns
from .diagnostics import parse_diagnostics


@dataclass
class CloudRecord:
    stamp_ns: int
    arrival_ns: int
    frame_id: str
    fields: list[tuple[str, int, int, int]]  # name, offset, datatype, count
    columns: dict[str, np.ndarray]


@dataclass
class GridRecord:
    stamp_ns: int
    arrival_ns: int
    frame_id: str
    width: int
    height: int
    resolution: float
    origin_xyz: tuple[float, float, float]
    origin_quat_xyzw: tuple[float, float, float, float]
    data: np.ndarray  # (height, width) int8


@dataclass
class Recording:
    occupancy: list[CloudRecord] = field(default_factory=list)
    future_points: list[CloudRecord] = field(default_factory=list)
    bev: dict[int, list[GridRecord]] = field(default_factory=lambda: defaultdict(list))
    processing_ms: list[float] = field(default_factory=list)
    latency_ms: list[float] = field(default_factory=list)
    diagnostics: list[dict] = field(default_factory=list)
    input_stamps_ns: list[int] = field(default_factory=list)
    horizon: list[GridRecord] = field(default_factory=list)  # ~/output/bev/horizon


# What a recorder can subscribe to (the node builds only what someone subscribes to).
OUTPUTS = ("occupancy", "future_points", "bev", "horizon", "debug")


class ForecastRecorder:
    """
    Records the outputs of the node `node_name` (e.g. "/forecaster") on `node`.

    keep_points: store the point columns (False keeps only the stamps and sizes, for
    long runs). input_topic: also record the stamps of the clouds the node is fed.
    outputs: the ones to subscribe to (OUTPUTS; /diagnostics always); `subscribe` adds
    more later.
    """

    def __init__(self, node, node_name: str = "/forecaster", n_output: int = 5,
                 keep_points: bool = True, input_topic: str | None = None,
                 outputs: tuple[str, ...] = OUTPUTS):
        self.keep_points = keep_points
        self.rec = Recording()
        self._lock = threading.Lock()
        self.last_output_monotonic: float | None = None
        self._node, self._base, self._n_output = node, node_name.rstrip("/"), n_output
        self.subscriptions: dict[str, list] = {}
        self.subscribe(*outputs)
        node.create_subscription(DiagnosticArray, "/diagnostics", self._diag, 10)
        if input_topic:
            node.create_subscription(PointCloud2, input_topic, self._input, qos_profile_sensor_data)

    def subscribe(self, *outputs: str) -> None:
        """Subscribe to more outputs (names of OUTPUTS; those already subscribed are kept)."""
        unknown = set(outputs) - set(OUTPUTS)
        if unknown:
            raise ValueError(f"unknown outputs {sorted(unknown)}; known: {', '.join(OUTPUTS)}")
        qos = QoSProfile(depth=20, reliability=ReliabilityPolicy.RELIABLE)
        node, base, r = self._node, self._base, self.rec
        topics = {
            "occupancy": [(PointCloud2, "output/occupancy",
                           lambda m: self._cloud(m, r.occupancy, ("t", "probability")))],
            "future_points": [(PointCloud2, "output/future_points",
                               lambda m: self._cloud(m, r.future_points, ("t",)))],
            "bev": [(OccupancyGrid, f"output/bev/t_{k}", lambda m, k=k: self._grid(m, r.bev[k]))
                    for k in range(1, self._n_output + 1)],
            "horizon": [(OccupancyGrid, "output/bev/horizon", lambda m: self._grid(m, r.horizon))],
            "debug": [(Float64, "debug/processing_time_ms",
                       lambda m: self._append(r.processing_ms, m.data)),
                      (Float64, "debug/pipeline_latency_ms",
                       lambda m: self._append(r.latency_ms, m.data))],
        }
        for name in outputs:
            if name not in self.subscriptions:
                self.subscriptions[name] = [node.create_subscription(t, f"{base}/{topic}", cb, qos)
                                            for t, topic, cb in topics[name]]

    def _touch(self) -> None:
        self.last_output_monotonic = time.monotonic()

    def _append(self, target: list, value) -> None:
        with self._lock:
            target.append(value)

    def _input(self, msg) -> None:
        with self._lock:
            self.rec.input_stamps_ns.append(stamp_to_ns(msg.header.stamp))

    def _cloud(self, msg, target: list, extras: tuple[str, ...]) -> None:
        arrival = time.time_ns()
        fields = [(f.name, f.offset, f.datatype, f.count) for f in msg.fields]
        columns: dict[str, np.ndarray] = {}
        if self.keep_points:
            xyz, extra = pointcloud2.read_points(msg, extra_fields=extras)
            columns = {"xyz": xyz, **extra}
        else:
            columns = {"n": np.array([msg.width * msg.height])}
        with self._lock:
            target.append(CloudRecord(stamp_to_ns(msg.header.stamp), arrival, msg.header.frame_id,
                                      fields, columns))
        self._touch()

    def _grid(self, msg, target: list) -> None:
        arrival = time.time_ns()
        data = np.array(msg.data, dtype=np.int8)
        if self.keep_points:
            data = data.reshape(msg.info.height, msg.info.width).copy()
        else:
            data = np.array([data.min(initial=0), data.max(initial=0), data.size], dtype=np.int64)
        p, q = msg.info.origin.position, msg.info.origin.orientation
        with self._lock:
            target.append(GridRecord(
                stamp_to_ns(msg.header.stamp), arrival, msg.header.frame_id, msg.info.width,
                msg.info.height, msg.info.resolution, (p.x, p.y, p.z), (q.x, q.y, q.z, q.w), data))
        self._touch()

    def _diag(self, msg) -> None:
        parsed = parse_diagnostics(msg)
        if any(name.startswith("forecaster") for name in parsed):
            self._append(self.rec.diagnostics, parsed)

    def snapshot(self) -> Recording:
        with self._lock:
            r = self.rec
            return Recording(list(r.occupancy), list(r.future_points),
                             {k: list(v) for k, v in r.bev.items()}, list(r.processing_ms),
                             list(r.latency_ms), list(r.diagnostics), list(r.input_stamps_ns),
                             list(r.horizon))


def delivery_ns(rec: Recording) -> dict[int, int]:
    """
    Map input stamp -> arrival of that forecast's last recorded output (clouds and grids).

    That is when a subscriber of everything it subscribed to has the whole forecast.
    """
    last: dict[int, int] = {}
    records = [*rec.occupancy, *rec.future_points, *rec.horizon,
               *(g for grids in rec.bev.values() for g in grids)]
    for r in records:
        last[r.stamp_ns] = max(last.get(r.stamp_ns, 0), r.arrival_ns)
    return last


def latencies_ms(rec: Recording, delivered: dict[int, int] | None = None) -> np.ndarray:
    """Each forecast's input stamp -> delivery latency in ms (delivery_ns), by stamp."""
    delivered = delivery_ns(rec) if delivered is None else delivered
    stamps = np.array(sorted(delivered), dtype=np.int64)
    arrivals = np.array([delivered[s] for s in stamps], dtype=np.int64)
    return (arrivals - stamps) * 1e-6


def latency_figures(rec: Recording) -> dict[str, float]:
    """
    Summarise input stamp -> delivery latency over the recording.

    Latency in ms (delivery_ns: the forecast's last recorded output): p50, p95, count and
    forecasts per second over the recording.
    """
    delivered = delivery_ns(rec)
    if not delivered:
        return {"latency_ms_p50": float("nan"), "latency_ms_p95": float("nan"),
                "forecasts": 0, "forecasts_per_s": 0.0}
    lat = latencies_ms(rec, delivered)
    span = (max(delivered.values()) - min(delivered.values())) * 1e-9
    return {"latency_ms_p50": float(np.percentile(lat, 50)),
            "latency_ms_p95": float(np.percentile(lat, 95)),
            "forecasts": int(len(lat)),
            "forecasts_per_s": float((len(lat) - 1) / span) if span > 0 else 0.0}
