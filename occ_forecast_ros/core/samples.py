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
from collections import deque
from pathlib import Path
from typing import Iterable, Iterator, Sequence

import numpy as np

from ..config import REFERENCE_FRAMES, Config, SampleConfig
from ..errors import OccForecastError
from ..io.bags import BagReader
from ..io.frames import Frame, Sample
from ..io.transforms import extrapolate_constant_velocity, invert, transform_points, yaw_only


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


def _points_in_ref(frame: Frame, T_ref_world: np.ndarray, index: int,
                   samples_cfg: SampleConfig) -> tuple[np.ndarray, np.ndarray]:
    """
    Return frame's ego-removed points in the reference frame, and its T_ref_sensor.

    (M, 4) float32 ego-removed points of frame in the reference frame + time index;
    and T_ref_sensor of the frame.
    """
    T_ref_sensor = T_ref_world @ np.asarray(frame.T_world_sensor, dtype=np.float64)
    pts = np.asarray(frame.points, dtype=np.float32).reshape(-1, 3)
    pts = pts[remove_ego(pts, samples_cfg)]
    out = np.empty((len(pts), 4), dtype=np.float32)
    out[:, :3] = transform_points(T_ref_sensor, pts)
    out[:, 3] = index
    return out, T_ref_sensor


def reference_pose(frame: Frame, kind: str) -> np.ndarray:
    """
    T_world_ref of a sample whose t0 frame is ``frame`` (GridConfig.frame).

    "sensor": the LiDAR frame itself. "level": origin at the LiDAR, rotation about the
    world z only, by the heading of base_link (T_world_sensor @ inv(T_base_sensor)): the
    same frame for any mounting yaw, tilt or roll of the LiDAR. "level_base": the level
    frame moved down by the LiDAR's height above base_link (T_base_sensor's z), so that
    its z is height above base_link's plane for any mounting height: a voxel layer then
    holds the same slice of the world (the road, say) on every vehicle.
    """
    T_world_sensor = np.asarray(frame.T_world_sensor, dtype=np.float64)
    if kind == "sensor":
        return T_world_sensor.copy()
    if kind not in REFERENCE_FRAMES:
        raise ValueError(f"reference frame {kind!r} is not one of {', '.join(REFERENCE_FRAMES)}")
    T_base_sensor = np.asarray(frame.T_base_sensor, np.float64)
    T_world_ref = yaw_only(T_world_sensor @ invert(T_base_sensor))
    T_world_ref[:3, 3] = T_world_sensor[:3, 3]
    if kind == "level_base":
        T_world_ref[2, 3] -= T_base_sensor[2, 3]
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

    inputs, origins_in = [], np.empty((h.n_input, 3), dtype=np.float32)
    for k, frame in enumerate(input_frames):
        pts, T_ref_sensor = _points_in_ref(frame, T_ref_world, k, config.samples)
        inputs.append(pts)
        origins_in[k] = T_ref_sensor[:3, 3]

    if output_frames is not None:
        if len(output_frames) != h.n_output:
            raise ValueError(f"{len(output_frames)} output frames given; horizon.n_output = "
                             f"{h.n_output}")
        stamps_out = np.array([f.stamp_ns for f in output_frames], dtype=np.int64)
        outputs, T_ref_output = [], np.empty((h.n_output, 4, 4))
        for k, frame in enumerate(output_frames):
            pts, T_ref_output[k] = _points_in_ref(frame, T_ref_world, k, config.samples)
            outputs.append(pts)
        output_points = np.concatenate(outputs) if outputs else np.zeros((0, 4), np.float32)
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

    return Sample(
        stamp_ns=int(ref.stamp_ns),
        input_points=np.concatenate(inputs),
        input_origins=origins_in,
        output_points=output_points,
        output_origins=T_ref_output[:, :3, 3].astype(np.float32),
        T_ref_output=T_ref_output,
        T_world_ref=T_world_ref,
        input_stamps_ns=stamps_in,
        output_stamps_ns=stamps_out,
        frame_id=ref.frame_id,
    )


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


def frames_from_bag(bag: str | Path) -> Iterator[Frame]:
    """Frames of one bag (bagio.BagReader with its topic auto-detection)."""
    yield from BagReader(bag).frames()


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
