"""
Frame stream -> forecasting Samples, chosen by time.

A window is anchored at a frame t0 (the newest input). It wants input frames at
t0 - k * input_period_s (k = n_input-1 .. 1) and output frames at
t0 + k * output_period_s (k = 1 .. n_output); for each wanted time the frame nearest to
it is taken if it lies within tolerance_s, and a window that misses any frame is
skipped and counted, never filled in. Everything is expressed in the reference frame:
the sensor frame at t0, or a level frame at the sensor or below it on base_link's plane
(config.grid.frame, ``reference_pose``). Points inside the ego-vehicle box
(config.samples, sensor frame) are dropped; there is no range cut.

The builder keeps only the frames that a window still to be decided can use, so memory
stays bounded however long the stream is.
"""
from __future__ import annotations

import bisect
import logging
from collections import deque
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Iterable, Iterator, Sequence

import numpy as np
from numba import njit

from ..config import REFERENCE_FRAMES, Config, GridConfig, SampleConfig
from ..errors import OccForecastError
from ..estimation import orientation
from ..estimation.ground import (MIN_ROAD_FRACTION, SOURCE_TF, MountHeight,
                                 choose_sensor_height, fit_ground, road_fraction, summarise_fits)
from ..estimation.orientation import Orientation
from ..io.bags import DEFAULT_BASE_FRAME, DEFAULT_ODOM_FRAME, BagReader
from ..io.frames import Frame, Sample
from ..io.labels import CLASS_FIELD, UNLABELLED
from ..io.transforms import (extrapolate_constant_velocity, invert, level_pose, transform_points,
                             yaw_only)

log = logging.getLogger(__name__)


def remove_ego(points: np.ndarray, samples_cfg: SampleConfig) -> np.ndarray:
    """Boolean mask of the points to keep: those outside the ego box (sensor frame)."""
    points = np.asarray(points)
    lo, hi = samples_cfg.ego_box_min, samples_cfg.ego_box_max
    # Column by column: much faster than an all(axis=1) over (N, 3) comparisons.
    outside = np.zeros(len(points), dtype=bool)
    for axis in range(3):
        col = points[:, axis]
        outside |= col < lo[axis]
        outside |= col > hi[axis]
    return outside


def outside_ego(frame: Frame, samples_cfg: SampleConfig) -> np.ndarray:
    """
    Return the frame's returns outside the ego box, (M, 3) float32, computed once per sweep.

    Kept in ``frame.derived``: online a sweep enters n_input forecasts, and each would
    otherwise mask its (for a 64-beam LiDAR) 120k returns again.
    """
    key = ("outside_ego", samples_cfg.ego_box_min, samples_cfg.ego_box_max)
    pts = frame.derived.get(key)
    if pts is None:
        pts = np.ascontiguousarray(np.asarray(frame.points, dtype=np.float32).reshape(-1, 3))
        pts = _outside_box(pts, np.asarray(samples_cfg.ego_box_min, np.float32),
                           np.asarray(samples_cfg.ego_box_max, np.float32))
        frame.derived[key] = pts
    return pts


@njit(cache=True)
def _outside_box(points, lo, hi):
    """
    Return the rows of points (N, 3) float32 that remove_ego keeps, in order, in one pass.

    remove_ego's mask and then the indexing took 2.5 ms for a 123k-return sweep, this
    0.6 ms; the same rows (a NaN coordinate compares False there too).
    """
    out = np.empty_like(points)
    n = 0
    for i in range(points.shape[0]):
        keep = False
        for a in range(3):
            if points[i, a] < lo[a] or points[i, a] > hi[a]:
                keep = True
        if keep:
            out[n] = points[i]
            n += 1
    return out[:n].copy()


@njit(cache=True)
def _into_reference(points, T, index, out):
    """
    Write T @ point and the time index into out's rows, in one pass (float64, stored float32).

    transform_points' arithmetic without its temporaries: 5 sweeps of 120k returns took
    36 ms a sample that way, the mask and the copies as much again.
    """
    for i in range(points.shape[0]):
        x, y, z = np.float64(points[i, 0]), np.float64(points[i, 1]), np.float64(points[i, 2])
        for r in range(3):
            out[i, r] = T[r, 0] * x + T[r, 1] * y + T[r, 2] * z + T[r, 3]
        out[i, 3] = index


def _points_in_ref(frames: Sequence[Frame], T_ref_world: np.ndarray, samples_cfg: SampleConfig
                   ) -> tuple[np.ndarray, np.ndarray]:
    """
    Return the frames' ego-removed points in the reference frame, and their T_ref_sensor.

    (M, 4) float32: the points of frame k (in order) in the reference frame, time index k;
    (K, 4, 4) float64: T_ref_sensor of each frame.
    """
    kept = [outside_ego(f, samples_cfg) for f in frames]
    T_ref = np.stack([T_ref_world @ np.asarray(f.T_world_sensor, dtype=np.float64)
                      for f in frames]) if frames else np.zeros((0, 4, 4))
    out = np.empty((sum(len(p) for p in kept), 4), dtype=np.float32)
    start = 0
    for k, pts in enumerate(kept):
        _into_reference(pts, T_ref[k], np.float32(k), out[start:start + len(pts)])
        start += len(pts)
    return out, T_ref


def reference_pose(frame: Frame, kind: str) -> np.ndarray:
    """
    T_world_ref of a sample whose t0 frame is ``frame`` (GridConfig.frame).

    "sensor": the LiDAR frame itself. "level": origin at the LiDAR, z along up (the world
    z, or ``frame.up_world`` where the odometry frame is not level), x along base_link's
    heading (T_world_sensor @ inv(T_base_sensor)) turned by ``frame.heading_offset_rad``
    (estimation/orientation.py): the same frame for any mounting yaw, tilt or roll of the
    LiDAR and any tilt of the odometry frame. "level_base": the level frame moved down
    along up by the LiDAR's height above the road (``frame.sensor_height_m``, the mount
    rule's choice; T_base_sensor's z when unset), so that its z is height above the road
    for any mounting height and wherever base_link sits: a voxel layer then holds the
    same slice of the world (the road, say) on every vehicle.
    """
    T_world_sensor = np.asarray(frame.T_world_sensor, dtype=np.float64)
    if kind == "sensor":
        return T_world_sensor.copy()
    if kind not in REFERENCE_FRAMES:
        raise ValueError(f"reference frame {kind!r} is not one of {', '.join(REFERENCE_FRAMES)}")
    T_base_sensor = np.asarray(frame.T_base_sensor, np.float64)
    T_world_base = T_world_sensor @ invert(T_base_sensor)
    if frame.up_world is None and frame.heading_offset_rad == 0.0:
        T_world_ref = yaw_only(T_world_base)  # the odometry's own level frame
    else:
        up = np.array([0.0, 0.0, 1.0]) if frame.up_world is None else frame.up_world
        T_world_ref = level_pose(T_world_base, up, frame.heading_offset_rad)
    T_world_ref[:3, 3] = T_world_sensor[:3, 3]
    if kind == "level_base":
        T_world_ref[:3, 3] -= T_world_ref[:3, 2] * (
            T_base_sensor[2, 3] if frame.sensor_height_m is None else frame.sensor_height_m)
    return T_world_ref


def make_sample(input_frames: list[Frame], output_frames: list[Frame] | None, config: Config,
                output_poses_world: np.ndarray | None = None) -> Sample:
    """
    One Sample from n_input frames (oldest first) and n_output future frames.

    Online there are no future frames: pass output_frames=None and the future sensor
    poses T_world_sensor (n_output, 4, 4) as output_poses_world (output_points then has
    0 rows). With neither, the future poses are extrapolated at constant velocity from
    the last two input frames.
    """
    h = config.horizon
    if len(input_frames) != h.n_input:
        raise ValueError(f"{len(input_frames)} input frames given; horizon.n_input = {h.n_input}")
    stamps_in = np.array([f.stamp_ns for f in input_frames], dtype=np.int64)
    if np.any(np.diff(stamps_in) <= 0):
        raise ValueError(f"input frame stamps must increase, got {stamps_in.tolist()}")
    ref = input_frames[-1]
    T_world_ref = reference_pose(ref, config.grid.frame)
    T_ref_world = invert(T_world_ref)

    input_points, T_ref_input = _points_in_ref(input_frames, T_ref_world, config.samples)
    origins_in = T_ref_input[:, :3, 3].astype(np.float32)

    if output_frames is not None:
        if len(output_frames) != h.n_output:
            raise ValueError(f"{len(output_frames)} output frames given; horizon.n_output = "
                             f"{h.n_output}")
        stamps_out = np.array([f.stamp_ns for f in output_frames], dtype=np.int64)
        output_points, T_ref_output = _points_in_ref(output_frames, T_ref_world, config.samples)
        output_labels = _output_labels(output_frames, config.samples)
    else:
        stamps_out = ref.stamp_ns + np.asarray(h.output_offsets_ns, dtype=np.int64)
        if output_poses_world is None:
            output_poses_world = extrapolate_constant_velocity(
                stamps_in, np.stack([f.T_world_sensor for f in input_frames]), stamps_out)
        poses = np.asarray(output_poses_world, dtype=np.float64)
        if poses.shape != (h.n_output, 4, 4):
            raise ValueError(f"output_poses_world has shape {poses.shape}; expected "
                             f"({h.n_output}, 4, 4)")
        T_ref_output = T_ref_world @ poses
        output_points = np.zeros((0, 4), dtype=np.float32)
        output_labels = None

    return Sample(
        stamp_ns=int(ref.stamp_ns),
        input_points=input_points,
        input_origins=origins_in,
        output_points=output_points,
        output_origins=T_ref_output[:, :3, 3].astype(np.float32),
        T_ref_output=T_ref_output,
        T_world_ref=T_world_ref,
        input_stamps_ns=stamps_in,
        output_stamps_ns=stamps_out,
        frame_id=ref.frame_id,
        output_labels=output_labels,
    )


def _output_labels(frames: list[Frame], samples_cfg: SampleConfig) -> np.ndarray | None:
    """Return the future returns' class groups (ego removed); None when no frame has any."""
    if not any(CLASS_FIELD in f.fields for f in frames):
        return None
    out = []
    for f in frames:
        pts = np.asarray(f.points).reshape(-1, 3)
        keep = remove_ego(pts, samples_cfg)
        labels = f.fields.get(CLASS_FIELD)
        out.append(np.full(int(keep.sum()), UNLABELLED, np.uint8) if labels is None
                   else np.asarray(labels, np.uint8).reshape(-1)[keep])
    return np.concatenate(out)


def nearest_frames(stamps: Sequence[int], wanted: Sequence[int], tol_ns: int) -> list[int] | None:
    """
    Return the index into `stamps` (increasing) of the stamp nearest each wanted time.

    None when a wanted time has no stamp within tol_ns or one stamp is nearest to two wanted
    times.

    Online (Forecaster.select_inputs) and offline (SampleBuilder) pick frames with this one
    rule, so the network sees the same inputs in training and on the road. A frame may be
    nearest to two wanted times only when the tolerance reaches half a period (a gap in the
    stream); a window needs distinct frames, so that counts as a missing frame. On a tie
    the earlier frame wins.
    """
    picked: list[int] = []
    for w in wanted:
        i = bisect.bisect_left(stamps, w)
        best = None
        for j in (i - 1, i):
            if 0 <= j < len(stamps) and abs(stamps[j] - w) <= tol_ns:
                if best is None or abs(stamps[j] - w) < abs(stamps[best] - w):
                    best = j
        if best is None:
            return None
        picked.append(best)
    return picked if len(set(picked)) == len(picked) else None


class SampleBuilder:
    """
    Builds Samples from a time-ordered Frame stream (see the module docstring).

    stride: every stride-th frame of the stream is tried as t0.
    .stats: frames (received), windows (t0 candidates decided), built,
        skipped_missing_frames (a wanted frame was not within tolerance),
        skipped_out_of_order (frames whose stamp did not increase, dropped),
        max_buffered (most frames held at once).
    """

    def __init__(self, config: Config, stride: int = 1) -> None:
        if not isinstance(stride, int) or isinstance(stride, bool) or stride < 1:
            raise ValueError(f"stride = {stride!r} must be an integer >= 1")
        self.config = config
        self.stride = stride
        h = config.horizon
        self._tol = h.tolerance_ns
        self._in_offsets = list(h.input_offsets_ns[:-1])  # < 0, oldest first
        self._out_offsets = list(h.output_offsets_ns)
        self.stats = {"frames": 0, "windows": 0, "built": 0, "skipped_missing_frames": 0,
                      "skipped_out_of_order": 0, "max_buffered": 0}

    def _decide(self, t0: Frame, buffer: list[Frame], stamps: list[int]) -> Sample | None:
        self.stats["windows"] += 1
        s0 = t0.stamp_ns
        wanted = [s0 + off for off in self._in_offsets] + [s0]
        wanted += [s0 + off for off in self._out_offsets]
        picked = nearest_frames(stamps, wanted, self._tol)
        if picked is None:
            self.stats["skipped_missing_frames"] += 1
            return None
        chosen = [buffer[j] for j in picked]
        n_in = self.config.horizon.n_input
        self.stats["built"] += 1
        return make_sample(chosen[:n_in], chosen[n_in:], self.config)

    def build(self, frames: Iterable[Frame]) -> Iterator[Sample]:
        """
        Yield samples in t0 order.

        Frames must come in increasing stamp order; a frame whose stamp does not increase is
        dropped and counted in stats["skipped_out_of_order"].
        """
        buffer: deque[Frame] = deque()
        pending: deque[Frame] = deque()  # t0 candidates waiting for their future frames
        horizon_ns = self._out_offsets[-1] + self._tol
        history_ns = -self._in_offsets[0] + self._tol if self._in_offsets else self._tol
        index = 0
        for frame in frames:
            self.stats["frames"] += 1
            if buffer and frame.stamp_ns <= buffer[-1].stamp_ns:
                self.stats["skipped_out_of_order"] += 1
                continue
            # Decide windows whose last wanted time can no longer gain a nearer frame.
            while pending and pending[0].stamp_ns + horizon_ns < frame.stamp_ns:
                sample = self._decide(pending.popleft(), list(buffer), [f.stamp_ns for f in buffer])
                if sample is not None:
                    yield sample
            buffer.append(frame)
            if index % self.stride == 0:
                pending.append(frame)
            index += 1
            # Keep only frames that a pending or later t0 can still use as input.
            oldest_t0 = pending[0].stamp_ns if pending else frame.stamp_ns
            while buffer and buffer[0].stamp_ns < oldest_t0 - history_ns:
                buffer.popleft()
            self.stats["max_buffered"] = max(self.stats["max_buffered"], len(buffer))
        while pending:
            sample = self._decide(pending.popleft(), list(buffer), [f.stamp_ns for f in buffer])
            if sample is not None:
                yield sample


class DatasetError(OccForecastError, ValueError):
    """Bags that cannot give the samples asked for; the message names the bag."""


def _too_few_frames_error(bag: Path, n_frames: int, first_ns: int | None, last_ns: int | None,
                          config: Config, median_period_s: float | None = None) -> DatasetError:
    h = config.horizon
    have = 0.0 if first_ns is None or last_ns is None else (last_ns - first_ns) * 1e-9
    text = (f"{bag}: {n_frames} frames spanning {have:.2f} s give no sample; one sample needs "
            f"{h.n_input + h.n_output} frames (horizon.n_input={h.n_input} every "
            f"{h.input_period_s:g} s, horizon.n_output={h.n_output} every "
            f"{h.output_period_s:g} s, each within horizon.tolerance_s={h.tolerance_s:g} s) "
            f"spanning {h.window_span_s:.2f} s")
    if median_period_s is not None and have >= h.window_span_s:
        # Long enough, so the frame rate must be what does not fit the horizon.
        text += (f"; this bag's frames come every {median_period_s:.3f} s (median), which "
                 f"does not fit those periods")
    return DatasetError(text)


@dataclass(frozen=True)
class LogOptions:
    """
    How a log's frames are posed and levelled (the CLI's --sensor-height and frame flags).

    sensor_height_m: the LiDAR's height above the road, overriding the mount rule
        (estimation/ground.choose_sensor_height); None: the rule decides.
    odom_frame / base_frame: the /tf chain that poses a bag without an Odometry topic.
    height_sweeps: how many sweeps, spread over the log, the ground estimate fits.
    """

    sensor_height_m: float | None = None
    odom_frame: str = DEFAULT_ODOM_FRAME
    base_frame: str = DEFAULT_BASE_FRAME
    height_sweeps: int = 12


class LogFrames:
    """
    The posed Frames of one bag, each carrying the height the level_base grid counts from.

    The height is decided once per log, before the first frame: the ground is fitted on
    ``options.height_sweeps`` sweeps spread over the log (estimation/ground), and
    ``choose_sensor_height`` keeps the mount from TF where it puts base_link on the road,
    else takes the estimate (or the override). ``pose_source`` and ``mount`` say where the
    poses and the height came from; ``describe()`` is the line the commands print, and
    ``record()`` what metrics.json keeps. ``reader``: a BagReader opened with other
    options (topics, a T_base_lidar), instead of one with the defaults.
    """

    def __init__(self, bag: str | Path, options: LogOptions | None = None,
                 grid: GridConfig | None = None, reader: BagReader | None = None) -> None:
        self.options = options or LogOptions()
        self.bag = Path(bag)
        self.grid = grid
        self.reader = reader or BagReader(bag, odom_frame=self.options.odom_frame,
                                          base_frame=self.options.base_frame)
        self._mount: MountHeight | None = None
        self._orientation: Orientation | None = None
        self._up: orientation.RoadUp | None = None  # the fits each frame's up comes from
        self.road_fraction: float | None = None

    @property
    def pose_source(self) -> str:
        return self.reader.pose_source

    @property
    def mount(self) -> MountHeight:
        if self._mount is None:
            self._mount = self._decide_mount()
        return self._mount

    @property
    def orientation(self) -> Orientation:
        """Which way the level grid's up and x point (estimation/orientation.py)."""
        if self._orientation is None:
            self._mount = self._decide_mount()
        return self._orientation

    def _decide_mount(self) -> MountHeight:
        tf_height = float(self.reader.T_base_lidar[2, 3])
        override = self.options.sensor_height_m
        level_grid = self.grid is not None and self.grid.frame != "sensor"
        sweeps: list[Frame] = []
        if override is None or level_grid:
            every = max(1, self.reader.frame_count // max(1, self.options.height_sweeps))
            sweeps = list(self.reader.frames(every=every))
        fits = [fit_ground(f.points, f.T_world_sensor) for f in sweeps]
        estimate = None if override is not None else summarise_fits(fits)
        mount = choose_sensor_height(tf_height, estimate, override)
        self._orientation = Orientation()
        if level_grid:
            self._orient(sweeps, fits)
        if sweeps and self.grid is not None and self.grid.frame == "level_base":
            self._check_road(sweeps, mount.height_m)
        if mount.source != SOURCE_TF:
            log.warning("%s: %s", self.bag, mount.note)
        if self._orientation.warning:
            log.warning("%s: the level grid's %s", self.bag, self._orientation.note)
        return mount

    def _orient(self, sweeps: list[Frame], fits: list) -> None:
        """
        Decide the log's up and heading (estimation/orientation.py).

        Up: the road's normal over all the log's ground fits, used where it disagrees with
        the odometry's z; each frame then takes the median of the fits nearest it, so a
        drifting odometry frame is followed. Heading: from every frame's pose.
        """
        road_up = orientation.RoadUp()
        for frame, fit in zip(sweeps, fits):
            if fit is not None:
                road_up.add(frame.stamp_ns, fit.normal_sensor, frame.T_world_sensor)
        up, n_fits = road_up.overall()
        on_road = orientation.decide(up, n_fits, orientation.TravelHeading()).up_world
        self._up = road_up if on_road is not None else None
        heading = orientation.TravelHeading(max_sweeps=None)
        for frame in self.reader.frames(points=False):
            heading.add(frame.stamp_ns, frame.T_world_sensor, frame.T_base_sensor,
                        self._up_at(frame.stamp_ns))
        self._orientation = orientation.decide(up, n_fits, heading)

    def _up_at(self, stamp_ns: int) -> np.ndarray | None:
        return None if self._up is None else self._up.at(stamp_ns)[0]

    def _oriented(self, frame: Frame, height_m: float) -> Frame:
        """Give the frame the log's height, its up at the frame's time and the heading."""
        frame.sensor_height_m = height_m
        frame.up_world = self._up_at(frame.stamp_ns)
        frame.heading_offset_rad = self._orientation.heading_offset_rad
        return frame

    def _check_road(self, sweeps: list[Frame], height_m: float) -> None:
        """Warn when the grid, at the chosen height, holds almost no road returns."""
        fractions = []
        for frame in sweeps:
            frame = self._oriented(replace(frame), height_m)
            T_ref_sensor = invert(reference_pose(frame, "level_base")) @ frame.T_world_sensor
            fractions.append(road_fraction(transform_points(T_ref_sensor, frame.points),
                                           self.grid.z_range))
        self.road_fraction = float(np.median(fractions))
        if self.road_fraction < MIN_ROAD_FRACTION:
            log.warning("%s: only %.1f%% of the returns lie on the road inside the grid "
                        "(z %.1f..%.1f m above the road, LiDAR %.2f m up): the grid may miss the "
                        "road; check the LiDAR height (--sensor-height)", self.bag,
                        100 * self.road_fraction, *self.grid.z_range, height_m)

    def __iter__(self) -> Iterator[Frame]:
        height = self.mount.height_m
        for frame in self.reader.frames():
            yield self._oriented(frame, height)

    def describe(self) -> str:
        """One line: where this log's poses, LiDAR height and grid orientation come from."""
        text = f"{self.bag}: poses from {self.pose_source}; {self.mount.note}"
        if self.grid is not None and self.grid.frame != "sensor":
            text += f"; {self.orientation.note}"
        return text

    def record(self) -> dict:
        """JSON-ready: the log, its pose source, mount height and grid orientation."""
        return {"bag": str(self.bag), "poses": self.pose_source, "mount": self.mount.as_dict(),
                "road_fraction": self.road_fraction,
                "orientation": self.orientation.as_dict()}


def frames_from_bag(bag: str | Path, options: LogOptions | None = None,
                    grid: GridConfig | None = None) -> LogFrames:
    """Frames of one bag (BagReader with its topic auto-detection), posed and levelled."""
    return LogFrames(bag, options, grid)


def samples_from_frames(frames: Iterable[Frame], config: Config, stride: int = 1,
                        source: str | Path = "<frames>") -> Iterator[Sample]:
    """Return the samples of one frame stream; raises DatasetError when it yields none at all."""
    counter = {"n": 0, "first": None, "last": None}
    periods: list[int] = []  # the first few hundred frame intervals, for the error message

    def counted(it: Iterable[Frame]) -> Iterator[Frame]:
        for f in it:
            counter["n"] += 1
            if counter["last"] is not None and len(periods) < 512:
                periods.append(int(f.stamp_ns) - int(counter["last"]))
            counter["first"] = f.stamp_ns if counter["first"] is None else counter["first"]
            counter["last"] = f.stamp_ns
            yield f

    builder = SampleBuilder(config, stride=stride)
    n_built = 0
    for sample in builder.build(counted(frames)):
        n_built += 1
        yield sample
    if n_built == 0:
        raise _too_few_frames_error(Path(source), counter["n"], counter["first"],
                                    counter["last"], config,
                                    float(np.median(periods)) * 1e-9 if periods else None)
