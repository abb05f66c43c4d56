"""
Another method's point-cloud forecasts, read from a bag or a folder and scored on the query rays.

``occ-forecast evaluate --forecasts [NAME=]PATH`` scores any point-cloud forecaster (SPFNet,
S2Net, your own) beside the model and both baselines, on the same rays and poses. The
format (docs/forecasts.md) is one cloud per (t0, future time):

* a rosbag2 (``.mcap`` / ``.db3`` file or folder): ``sensor_msgs/PointCloud2`` messages
  on topics ``<namespace>/t0_<t0 in integer nanoseconds>`` (any namespace; the last name
  token carries t0); ``header.stamp`` is the future time the cloud forecasts;
  ``header.frame_id`` is the world frame (the frame of the evaluated bag's poses,
  ``odom`` unless ``--odom-frame`` says otherwise) or the evaluated bag's LiDAR frame,
  meaning the LiDAR *at the cloud's stamp* (TF's reading of a frame_id and a stamp).
  Fields x, y, z (FLOAT32 or FLOAT64) and an optional ``confidence`` (any float type).
* a folder: ``frame_id.txt`` (one line, as above) and ``t0_<t0 ns>/t_<future ns>.npy``
  files, each an (N, 3) or (N, 4) float array: x, y, z and optionally confidence.

Why t0 lives in the topic name: every rosbag tool keeps topic names and headers as they
are (``ros2 bag convert``, ``rosbags-convert``, ``ros2 bag play`` + ``record``, mcap
filters), while ``record`` rewrites the bag's log time; the header can carry one stamp,
and a cloud stamped with the time it depicts lines up with the real scan in a viewer;
frame_id stays a real TF frame, so RViz and Foxglove draw the clouds where they belong.

Matching: a forecast's t0 matches a sample whose t0 stamp lies within the horizon's
``tolerance_s`` (at least 1 ms, for exporters that round through float seconds); its
stamp matches the future step whose real sweep stamp, or nominal time t0 + k * period,
lies within that tolerance. Every scored sample must have a cloud for every future
step: a missing one is an error naming the t0 and the missing stamps (a partial export
would otherwise be scored on its easy frames only). Non-finite points are dropped and
counted, points below ``min_confidence`` are dropped before the fit and counted, and an
empty cloud leaves its rays without a prediction (counted by the metrics as
``rays_no_prediction``). Forecasts for t0s that are not scored (``--stride``,
``--max-samples``) are counted as unused.

The surface through a cloud (``surface``):

* ``nearest-angle`` (default): the authors' interpolation among the spherical projections
  of the predicted points (``utils/evaluation.py`` ``compute_ray_errors(...,
  return_interpolated_pcd=True)``, how the paper scores SPFNet and S2Net): each query ray
  takes the range, from the ray's origin, of the predicted point nearest in angle. It is
  the very function of the paper's ray-tracing baseline (baseline.nearest_angle_ranges),
  whose prediction is the aggregated past cloud: written out as forecasts, the past
  clouds score the ``ray_tracing`` figures (test_forecasts.py).
* ``mesh``: the range-image triangle mesh of surface_fit.depths_from_points (how
  ``make demo`` scores the node's rendered points).
"""
from __future__ import annotations

import bisect
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.highlevel import AnyReader

from .baseline import nearest_angle_ranges
from ..config import HorizonConfig
from ..errors import OccForecastError
from ..io.bags import BAG_SUFFIXES, CLOUD_TYPE, BagWriter, _read_errors
from ..io.frames import Sample
from ..io.pointcloud2 import PointCloudError, jazzy_typestore, read_points, stamp_to_ns
from ..io.transforms import invert, transform_points
from .predictors import METHOD_LABELS, Prediction
from .surface_fit import depths_from_points

__all__ = ["ForecastError", "ForecastCloud", "ForecastWriter", "ForecastPredictor",
           "open_forecasts", "forecast_topic", "forecast_predictors", "SURFACES",
           "CONFIDENCE_FIELD",
           "DEFAULT_NAMESPACE", "FRAME_FILE"]

#: How a cloud becomes a depth per query ray (module docstring).
SURFACES = ("nearest-angle", "mesh")
CONFIDENCE_FIELD = "confidence"
DEFAULT_NAMESPACE = "/forecast"
#: The folder format's frame file.
FRAME_FILE = "frame_id.txt"
_T0_TOPIC = re.compile(r"(?:^|/)t0_(\d+)$")
_T0_DIR = re.compile(r"^t0_(\d+)$")
_STAMP_FILE = re.compile(r"^t_(\d+)\.npy$")
_MIN_TOLERANCE_NS = 1_000_000
_SHOWN = 5  # stamps listed in an error message


class ForecastError(OccForecastError, ValueError):
    """Forecasts that cannot be scored: the message names the file, topic, stamp or frame."""


def forecast_topic(t0_ns: int, namespace: str = DEFAULT_NAMESPACE) -> str:
    """Return the topic of the forecasts made at ``t0_ns``: ``<namespace>/t0_<t0_ns>``."""
    if int(t0_ns) < 0:
        raise ForecastError(f"t0 = {t0_ns} ns must not be negative")
    return f"{namespace.rstrip('/')}/t0_{int(t0_ns)}"


@dataclass
class ForecastCloud:
    """
    One forecast as read: the points of one (t0, future time), before any filter.

    points: (N, 3) float64, finite, in ``frame_id``; confidence: (N,) or None;
    not_finite: points dropped because x, y or z was NaN or infinite; where: the file
    and topic or path, for messages.
    """

    t0_ns: int
    stamp_ns: int
    frame_id: str
    points: np.ndarray
    confidence: np.ndarray | None
    not_finite: int
    where: str


def _as_xyz_confidence(arr: np.ndarray, where: str) -> tuple[np.ndarray, np.ndarray | None]:
    arr = np.asarray(arr)
    if arr.ndim != 2 or arr.shape[1] not in (3, 4) or not np.issubdtype(arr.dtype, np.floating):
        raise ForecastError(f"{where}: expected an (N, 3) or (N, 4) float array (x, y, z"
                            f"[, confidence]), got shape {arr.shape} of {arr.dtype}")
    xyz = arr[:, :3].astype(np.float64)
    return xyz, (arr[:, 3].astype(np.float64) if arr.shape[1] == 4 else None)


class _Source:
    """Index of a forecast source: t0 -> [(stamp, key)], and a loader of one t0's clouds."""

    path: Path
    index: dict[int, list[tuple[int, Any]]]

    def t0s(self) -> list[int]:
        return sorted(self.index)

    def load(self, t0_ns: int) -> list[ForecastCloud]:
        raise NotImplementedError


class _BagSource(_Source):
    """Forecasts in a rosbag2: one topic per t0 (``<namespace>/t0_<ns>``)."""

    def __init__(self, path: Path):
        self.path = path
        reader = self._open()
        try:
            topics = {c.topic: c.msgtype for c in reader.connections}
        finally:
            reader.close()
        clouds = sorted(t for t, typ in topics.items() if typ == CLOUD_TYPE)
        if not clouds:
            raise ForecastError(f"{path}: no {CLOUD_TYPE} topic (topics: "
                                f"{', '.join(sorted(topics)) or 'none'}); forecasts are clouds "
                                f"on topics {DEFAULT_NAMESPACE}/t0_<t0 ns> (docs/forecasts.md)")
        unnamed = [t for t in clouds if not _T0_TOPIC.search(t)]
        if unnamed:
            raise ForecastError(f"{path}: topic {unnamed[0]!r} does not name the t0 its clouds "
                                f"were forecast from: forecast topics end in /t0_<t0 in integer "
                                f"nanoseconds>, e.g. {forecast_topic(1700000000100000000)} "
                                f"({len(unnamed)} such topics; docs/forecasts.md)")
        self.index = {}
        self._topic: dict[int, str] = {}
        for topic in clouds:
            t0 = int(_T0_TOPIC.search(topic).group(1))
            if t0 in self._topic:
                raise ForecastError(f"{path}: topics {self._topic[t0]!r} and {topic!r} both hold "
                                    f"forecasts made at t0 = {t0} ns (one method per bag)")
            self._topic[t0] = topic
            self.index[t0] = []

    def _open(self):
        try:
            reader = AnyReader([self.path], default_typestore=jazzy_typestore())
            reader.open()
        except _read_errors() as exc:
            raise ForecastError(f"{self.path}: not a readable bag (truncated or corrupt?): "
                                f"{type(exc).__name__}: {exc}") from None
        return reader

    def load(self, t0_ns: int) -> list[ForecastCloud]:
        topic = self._topic[t0_ns]
        out = []
        reader = self._open()
        try:
            conns = [c for c in reader.connections if c.topic == topic]
            for conn, _, raw in reader.messages(connections=conns):
                msg = reader.deserialize(raw, conn.msgtype)
                out.append(self._cloud(t0_ns, topic, msg))
        except _read_errors() as exc:
            if isinstance(exc, ForecastError):
                raise
            raise ForecastError(f"{self.path}: failed reading {topic!r} (truncated or "
                                f"corrupt?): {type(exc).__name__}: {exc}") from None
        finally:
            reader.close()
        return out

    def _cloud(self, t0_ns: int, topic: str, msg: Any) -> ForecastCloud:
        stamp = stamp_to_ns(msg.header.stamp)
        where = f"{self.path}, topic {topic}, stamp {stamp}"
        names = {str(f.name) for f in msg.fields}
        extra = ("x", "y", "z") + ((CONFIDENCE_FIELD,) if CONFIDENCE_FIELD in names else ())
        try:
            # x, y, z asked again as extra columns keep their own precision (FLOAT64 stays).
            _, cols = read_points(msg, extra_fields=extra)
        except PointCloudError as exc:
            raise ForecastError(f"{where}: {exc}") from None
        xyz = np.stack([cols[n].astype(np.float64).reshape(-1) for n in ("x", "y", "z")], axis=1)
        conf = cols.get(CONFIDENCE_FIELD)
        if conf is not None:
            if not np.issubdtype(conf.dtype, np.floating) or conf.ndim != 1:
                raise ForecastError(f"{where}: field {CONFIDENCE_FIELD!r} must be one float "
                                    f"per point, got {conf.dtype} with shape {conf.shape}")
            conf = conf.astype(np.float64)
        total = int(msg.height) * int(msg.width)
        return ForecastCloud(t0_ns, stamp, str(msg.header.frame_id), xyz, conf, total - len(xyz),
                             where)


class _FolderSource(_Source):
    """Forecasts in a folder: frame_id.txt and t0_<ns>/t_<ns>.npy."""

    def __init__(self, path: Path):
        self.path = path
        frame_file = path / FRAME_FILE
        if not frame_file.is_file():
            raise ForecastError(f"{path}: no {FRAME_FILE} (the frame of every forecast in the "
                                "folder: the world frame, e.g. odom, or the LiDAR frame; "
                                "docs/forecasts.md)")
        self.frame_id = frame_file.read_text().strip()
        self.index = {}
        for sub in sorted(path.iterdir()):
            if sub.name == FRAME_FILE:
                continue
            m = _T0_DIR.match(sub.name)
            if not (m and sub.is_dir()):
                raise ForecastError(f"{sub}: not a forecast folder t0_<t0 in integer nanoseconds> "
                                    "(docs/forecasts.md)")
            entries = []
            for f in sorted(sub.iterdir()):
                s = _STAMP_FILE.match(f.name)
                if not s:
                    raise ForecastError(f"{f}: not a forecast file t_<future time in integer "
                                        "nanoseconds>.npy (docs/forecasts.md)")
                entries.append((int(s.group(1)), f))
            self.index[int(m.group(1))] = entries
        if not self.index:
            raise ForecastError(f"{path}: no t0_<ns> folders of forecasts (docs/forecasts.md)")

    def load(self, t0_ns: int) -> list[ForecastCloud]:
        out = []
        for stamp, f in self.index[t0_ns]:
            try:
                arr = np.load(f, allow_pickle=False)
            except (OSError, ValueError) as exc:
                raise ForecastError(f"{f}: cannot read: {exc}") from None
            xyz, conf = _as_xyz_confidence(arr, str(f))
            finite = np.isfinite(xyz).all(axis=1)
            out.append(ForecastCloud(t0_ns, stamp, self.frame_id, xyz[finite],
                                     None if conf is None else conf[finite],
                                     int((~finite).sum()), str(f)))
        return out


def open_forecasts(path: str | Path) -> _Source:
    """Open a forecast bag (a .mcap / .db3 file or rosbag2 folder) or a folder of .npy files."""
    p = Path(path)
    if not p.exists():
        raise ForecastError(f"{p}: no such forecast bag or folder")
    if p.is_file():
        if p.suffix not in BAG_SUFFIXES or p.suffix == ".bag":
            raise ForecastError(f"{p}: forecasts are a rosbag2 (.mcap, .db3 or a folder with "
                                f"metadata.yaml) or a folder with {FRAME_FILE}, not {p.suffix!r}")
        return _BagSource(p)
    if (p / "metadata.yaml").is_file():
        return _BagSource(p)
    return _FolderSource(p)


class ForecastWriter:
    """
    Write forecasts in the format ``evaluate --forecasts`` reads (a context manager).

    ``path`` ending in .mcap (or any other path) gives a rosbag2 through io/bags.BagWriter:
    one PointCloud2 per :meth:`write` on ``<namespace>/t0_<t0_ns>``, stamped ``stamp_ns``,
    x, y, z in float64 and ``confidence`` in float32 when given. ``folder=True`` writes the
    folder format instead (its one frame_id from the first write).
    """

    def __init__(self, path: str | Path, *, namespace: str = DEFAULT_NAMESPACE,
                 folder: bool = False, overwrite: bool = False):
        self.path = Path(path)
        self.namespace = namespace
        self.folder = folder
        self.overwrite = overwrite
        self._bag: BagWriter | None = None
        self._frame_id: str | None = None
        self.count = 0

    def __enter__(self) -> "ForecastWriter":
        if self.folder:
            if self.path.exists() and any(self.path.iterdir()) and not self.overwrite:
                raise ForecastError(f"{self.path}: exists already and is not empty")
            self.path.mkdir(parents=True, exist_ok=True)
        else:
            self._bag = BagWriter(self.path, overwrite=self.overwrite).__enter__()
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if self._bag is not None:
            bag, self._bag = self._bag, None
            bag.__exit__(exc_type, exc, tb)

    def write(self, t0_ns: int, stamp_ns: int, points: np.ndarray, frame_id: str,
              confidence: np.ndarray | None = None) -> None:
        """Write the forecast made at ``t0_ns`` for ``stamp_ns``: (N, 3) points in ``frame_id``."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        conf = None if confidence is None else np.asarray(confidence).reshape(-1)
        if conf is not None and len(conf) != len(pts):
            raise ForecastError(f"{len(conf)} confidences for {len(pts)} points")
        if self.folder:
            if self._frame_id is None:
                self._frame_id = frame_id
                (self.path / FRAME_FILE).write_text(frame_id + "\n")
            elif frame_id != self._frame_id:
                raise ForecastError(f"{self.path}: a forecast folder has one frame "
                                    f"({self._frame_id!r}), not also {frame_id!r}")
            sub = self.path / f"t0_{int(t0_ns)}"
            sub.mkdir(exist_ok=True)
            arr = pts if conf is None else np.column_stack([pts, conf.astype(np.float64)])
            np.save(sub / f"t_{int(stamp_ns)}.npy", arr)
        else:
            if self._bag is None:
                raise ForecastError(f"{self.path}: not open (use ForecastWriter as a context "
                                    "manager)")
            cols = {"x": pts[:, 0], "y": pts[:, 1], "z": pts[:, 2]}
            if conf is not None:
                cols[CONFIDENCE_FIELD] = conf.astype(np.float32)
            self._bag.write_cloud(forecast_topic(t0_ns, self.namespace), int(stamp_ns), frame_id,
                                  cols)
        self.count += 1


def _stamps(values: list[int]) -> str:
    shown = ", ".join(str(v) for v in values[:_SHOWN])
    return shown + (f" and {len(values) - _SHOWN} more" if len(values) > _SHOWN else "")


class ForecastPredictor:
    """
    Another method's forecasts (a bag or folder, module docstring) as one more predictor.

    ``world_frame``: the frame_id of world-frame clouds (the frame the evaluated bag's
    poses are in; ``--odom-frame``). A cloud in the evaluated bag's LiDAR frame
    (``sample.frame_id``) is placed with the future sensor pose of its step, the one the
    query rays start from. ``min_confidence``: drop points whose confidence is below it
    (or NaN) before the fit; the clouds must then carry the field.
    """

    def __init__(self, source: str | Path | _Source, horizon: HorizonConfig, *,
                 name: str = "forecasts", world_frame: str = "odom",
                 min_confidence: float | None = None, surface: str = "nearest-angle"):
        if surface not in SURFACES:
            raise ForecastError(f"surface {surface!r} is not one of {', '.join(SURFACES)}")
        if min_confidence is not None and not np.isfinite(min_confidence):
            raise ForecastError(f"min confidence {min_confidence!r} must be a finite number")
        self.source = source if isinstance(source, _Source) else open_forecasts(source)
        self.name = name
        self.world_frame = world_frame.lstrip("/")
        self.min_confidence = min_confidence
        self.surface = surface
        self.offsets_ns = np.asarray(horizon.output_offsets_ns, dtype=np.int64)
        self.tolerance_ns = max(horizon.tolerance_ns, _MIN_TOLERANCE_NS)
        self._t0s = self.source.t0s()
        self._used: set[int] = set()
        self.counts = {"clouds": 0, "points": 0, "points_not_finite": 0,
                       "points_below_confidence": 0, "clouds_empty": 0}
        self.frames: dict[str, int] = {}

    def _match_t0(self, sample: Sample) -> int:
        t0 = int(sample.stamp_ns)
        i = bisect.bisect_left(self._t0s, t0)
        near = [self._t0s[j] for j in (i - 1, i) if 0 <= j < len(self._t0s)
                and abs(self._t0s[j] - t0) <= self.tolerance_ns]
        if not near:
            span = (f"{len(self._t0s)} t0s from {self._t0s[0]} to {self._t0s[-1]} ns"
                    if self._t0s else "none")
            raise ForecastError(
                f"{self.source.path}: no forecast made at t0 = {t0} ns (the sample of "
                f"{sample.frame_id or 'the LiDAR'} at {t0 * 1e-9:.3f} s; the forecasts hold "
                f"{span}); expected clouds stamped {_stamps(sample.output_stamps_ns.tolist())} "
                f"on {forecast_topic(t0)}")
        return min(near, key=lambda s: abs(s - t0))

    def _step_of(self, stamp: int, sample: Sample) -> int | None:
        real = np.abs(np.asarray(sample.output_stamps_ns, np.int64) - stamp)
        nominal = np.abs(int(sample.stamp_ns) + self.offsets_ns - stamp)
        dist = np.minimum(real, nominal)
        k = int(np.argmin(dist))
        return k if dist[k] <= self.tolerance_ns else None

    def _in_reference(self, cloud: ForecastCloud, points: np.ndarray, sample: Sample,
                      k: int) -> np.ndarray:
        frame = cloud.frame_id.lstrip("/")
        if frame == self.world_frame:
            T_ref_cloud = invert(sample.T_world_ref)
        elif sample.frame_id and frame == sample.frame_id.lstrip("/"):
            T_ref_cloud = sample.T_ref_output[k]  # the LiDAR at the cloud's future time
        else:
            lidar = f" or the LiDAR frame {sample.frame_id!r}" if sample.frame_id else ""
            raise ForecastError(f"{cloud.where}: frame_id {cloud.frame_id!r} is neither the "
                                f"world frame {self.world_frame!r} (--odom-frame){lidar} of the "
                                "evaluated bag (docs/forecasts.md)")
        self.frames[frame] = self.frames.get(frame, 0) + 1
        return transform_points(T_ref_cloud, points)

    def clouds_for(self, sample: Sample) -> list[np.ndarray]:
        """Return the forecast's filtered points per future step, in the reference frame."""
        t0 = self._match_t0(sample)
        steps: list[np.ndarray | None] = [None] * sample.n_output
        for cloud in self.source.load(t0):
            k = self._step_of(cloud.stamp_ns, sample)
            if k is None:
                raise ForecastError(
                    f"{cloud.where}: stamp {cloud.stamp_ns} matches no future time of the "
                    f"sample at t0 = {sample.stamp_ns} ns (its future sweeps: "
                    f"{_stamps(sample.output_stamps_ns.tolist())}; tolerance "
                    f"{self.tolerance_ns * 1e-9:g} s)")
            if steps[k] is not None:
                raise ForecastError(f"{cloud.where}: a second forecast for the future time "
                                    f"{sample.output_stamps_ns[k]} ns of t0 = {t0} ns")
            steps[k] = self._filtered(cloud, sample, k)
        missing = [int(s) for s, c in zip(sample.output_stamps_ns, steps) if c is None]
        if missing:
            raise ForecastError(
                f"{self.source.path}: the forecast made at t0 = {t0} ns lacks "
                f"{len(missing)} of its {sample.n_output} future times: no cloud stamped "
                f"{_stamps(missing)} (every scored sample needs all of them)")
        self._used.add(t0)
        return steps

    def _filtered(self, cloud: ForecastCloud, sample: Sample, k: int) -> np.ndarray:
        pts = cloud.points
        self.counts["clouds"] += 1
        self.counts["points"] += len(pts) + cloud.not_finite
        self.counts["points_not_finite"] += cloud.not_finite
        if self.min_confidence is not None:
            if cloud.confidence is None:
                raise ForecastError(f"{cloud.where}: no {CONFIDENCE_FIELD!r} field, which "
                                    "--min-confidence filters on")
            with np.errstate(invalid="ignore"):
                keep = cloud.confidence >= self.min_confidence  # NaN confidence: dropped
            self.counts["points_below_confidence"] += int((~keep).sum())
            pts = pts[keep]
        if len(pts) == 0:
            self.counts["clouds_empty"] += 1
        return self._in_reference(cloud, pts, sample, k)

    def predict(self, sample: Sample) -> Prediction:
        origins, ends, t_index = sample.output_rays()
        depth = np.full(len(ends), np.nan)
        for k, points in enumerate(self.clouds_for(sample)):
            rays = np.flatnonzero(t_index == k)
            if len(rays) == 0 or len(points) == 0:
                continue
            if self.surface == "nearest-angle":
                depth[rays] = nearest_angle_ranges(points, sample.output_origins[k], ends[rays])
            else:
                depth[rays] = depths_from_points(points, sample.output_origins[k],
                                                 ends[rays] - origins[rays])
        return Prediction(depth)

    def record(self) -> dict:
        """JSON-ready: the source, the settings and what was read, dropped and left unused."""
        conf = ("no confidence filter" if self.min_confidence is None
                else f"confidence >= {self.min_confidence:g}")
        c = self.counts
        note = (f"forecasts from {self.source.path} ({self.surface} surface, {conf}): "
                f"{c['clouds']} clouds, {c['points']} points, {c['points_not_finite']} not "
                f"finite (dropped), {c['points_below_confidence']} below the confidence "
                f"(dropped), {c['clouds_empty']} empty clouds; "
                f"{len(self._t0s) - len(self._used)} of {len(self._t0s)} t0s unused")
        return {"source": str(self.source.path), "surface": self.surface,
                "min_confidence": self.min_confidence, "frames": dict(self.frames),
                **self.counts, "t0s": len(self._t0s), "t0s_scored": len(self._used),
                "t0s_unused": len(self._t0s) - len(self._used), "note": note}


_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*$")
#: metrics.json keys a forecast's name must not take.
_RESERVED = set(METHOD_LABELS) | {"occupancy", "samples", "protocol", "poses", "depth_estimate",
                                  "free_space", "bags", "logs", "config", "table", "breakdown",
                                  "forecasts", "mean"}


def forecast_predictors(specs: list[str], horizon: HorizonConfig, world_frame: str = "odom",
                        min_confidence: float | None = None,
                        surface: str = "nearest-angle") -> list[ForecastPredictor]:
    """
    Return one ForecastPredictor per ``--forecasts [NAME=]PATH`` (NAME: its metrics.json key).

    Without NAME a forecast is called ``forecasts`` (once); names must be distinct and not
    those of the other methods or report keys.
    """
    out: list[ForecastPredictor] = []
    for spec in specs:
        name, sep, path = spec.partition("=")
        if not sep or not _NAME.match(name):
            name, path = "forecasts", spec
        if name in _RESERVED - {"forecasts"} or name in {p.name for p in out}:
            taken = "already names another --forecasts" if name in {p.name for p in out} \
                else "is a key of metrics.json already"
            raise ForecastError(f"--forecasts {spec}: the name {name!r} {taken}; give each "
                                "one its own NAME=PATH")
        out.append(ForecastPredictor(path, horizon, name=name, world_frame=world_frame,
                                     min_confidence=min_confidence, surface=surface))
    return out
