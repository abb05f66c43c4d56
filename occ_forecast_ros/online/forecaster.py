"""
ROS-free online core: a stream of Frames in, 4D occupancy forecasts out.

`Forecaster` is fed frames one by one (`add_frame`). It keeps a bounded history, picks
the frames the model needs by time (the checkpoint's `horizon.input_period_s`, within
`horizon.tolerance_s`), and on request (`forecast`) runs the whole online chain:

    history -> samples.make_sample (reference frame = sensor at t0, ego box removed)
            -> free_space.seen_by_newest_sweep (what the t0 sweep saw empty, hit, observed)
            -> batch.network_input -> the network (engines.Engine: torch, OpenVINO or
               ONNX Runtime, chosen by engines.select_engine) -> density sigma [T_out, Z, Y, X]
            -> free_space.carve (zero density where the t0 sweep saw empty space)
            -> occupancy probability 1 - exp(-sigma) (probability_of), where an output
               keeps it: its maxima and thresholds are taken on sigma
            -> future sensor poses (constant-velocity extrapolation by default)
            -> rendered future scans: a sensor model's rays cast from each future pose
               through sigma (render.render); point = origin + depth * direction

The node (ros/node.py) adds only rclpy at the edges; everything here is plain numpy and
torch and is unit-tested without a ROS graph. `add_frame` and `forecast` may be called
from different threads (the node adds frames on the executor thread and forecasts on a
worker): the history is guarded by a lock, and `forecast` copies what it needs first.
"""
from __future__ import annotations

import functools
import threading
import time
from collections import deque
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Sequence

import numpy as np
import torch

from ..core import free_space as free_space_mod
from ..core import render as render_mod
from ..core import engines as engines_mod
from ..core import int8_cache
from ..core import samples, views
from .. import runtime, sensors
from ..io import transforms
from ..choices import MOTION_MODELS, PRECISIONS
from ..config import Config
from ..device import resolve_device
from ..estimation import orientation as orientation_mod
from ..estimation.ground import (GroundTracker, MountHeight, choose_sensor_height, fit_ground,
                                 road_fraction)
from ..io.frames import Frame
from .self_check import SelfCheck
from ..core.batch import network_input
from . import live_int8 as live_int8_mod


GROUND_REFIT_S = 2.0  # input time between two ground fits online (a fit costs ~10 ms)


class ForecastUnavailable(RuntimeError):
    """No forecast can be made yet for the requested stamp; the message says why."""


@dataclass
class Forecast:
    """
    One forecast made at the stamp of the newest input frame (t0).

    Everything spatial is in the reference frame (the sensor frame at t0) unless the name
    says world; `T_world_ref` maps it to the world (odometry) frame.

    stamp_ns: t0, the stamp of the newest input frame (output messages carry it).
    frame_id: the input cloud's frame id.
    times_s: (T,) future times after t0, seconds.
    sigma: (T, Z, Y, X) float32 density per voxel length.
    probability: (T, Z, Y, X) float32 occupancy probability 1 - exp(-sigma), made from
    sigma when first asked for: the node's outputs take their maxima and thresholds on
    sigma (the probability is monotone in it) and convert only what they keep.
    T_world_ref: (4, 4) the reference frame in the world.
    T_world_future: (T, 4, 4) future sensor poses in the world.
    T_ref_future: (T, 4, 4) future sensor poses in the reference frame.
    future_points: list of T (K_t, 3) float32 rendered future returns, reference frame.
    observed_columns: (Y, X) bool, True where a t0 ray crossed or ended in the column.
    input_stamps_ns: (T_in,) stamps of the frames used, oldest first.
    timings_ms: wall time of each stage.
    """

    stamp_ns: int
    frame_id: str
    times_s: tuple[float, ...]
    sigma: np.ndarray
    T_world_ref: np.ndarray
    T_world_future: np.ndarray
    T_ref_future: np.ndarray
    future_points: list[np.ndarray]
    observed_columns: np.ndarray
    input_stamps_ns: np.ndarray
    timings_ms: dict[str, float] = field(default_factory=dict)
    _bev_cache: dict = field(default_factory=dict, repr=False, compare=False)

    @functools.cached_property
    def probability(self) -> np.ndarray:
        return probability_of(self.sigma)

    def bev_probability(self, z_mask: np.ndarray | None = None) -> np.ndarray:
        """
        Return the (T, Y, X) max occupancy probability over z of each column.

        z_mask (Z,) bool limits the column to some layers (e.g. the obstacle band above
        the ground). Kept per mask: the BEV grids and the horizon grid of one forecast
        share it. The maximum is taken on sigma and only it converted (12x fewer exp).
        """
        layers = np.flatnonzero(np.ones(self.sigma.shape[1], bool) if z_mask is None
                                else np.asarray(z_mask, bool))
        key = layers.tobytes()
        if key not in self._bev_cache:
            if len(layers) == 0:
                bev = np.zeros((self.sigma.shape[0], *self.sigma.shape[2:]),
                               dtype=self.sigma.dtype)
            else:
                band = (self.sigma[:, layers[0]:layers[-1] + 1]  # a band: a view, no copy
                        if layers[-1] - layers[0] + 1 == len(layers) else self.sigma[:, layers])
                bev = probability_of(band.max(axis=1))
            self._bev_cache[key] = bev
        return self._bev_cache[key]

    def future_points_world(self) -> list[np.ndarray]:
        """Return the rendered future scans in the world frame."""
        return [transforms.transform_points(self.T_world_ref, p).astype(np.float32)
                for p in self.future_points]


def probability_of(sigma: np.ndarray) -> np.ndarray:
    """1 - exp(-sigma) in sigma's float type (render.occupancy_probability, for numpy)."""
    return np.subtract(1.0, np.exp(-sigma), dtype=sigma.dtype)


def sigma_of(probability: float) -> float:
    """Return the density whose occupancy probability is `probability` (probability_of^-1)."""
    return float(-np.log1p(-probability)) if probability < 1.0 else float("inf")


def bev_values(probability_yx: np.ndarray, observed_yx: np.ndarray | None) -> np.ndarray:
    """
    Return nav_msgs/OccupancyGrid cell values [..., Y, X] int8.

    The values are round(100 * p), -1 where unobserved (observed_yx [Y, X] applies to
    every leading index, e.g. every step).
    """
    scaled = np.multiply(probability_yx, 100.0, dtype=np.float32)
    np.clip(scaled, 0.0, 100.0, out=scaled)
    values = np.rint(scaled, out=scaled).astype(np.int8)
    if observed_yx is not None:
        values[..., ~np.asarray(observed_yx, bool)] = -1
    return values


def horizon_probability(fc: Forecast, z_mask: np.ndarray | None = None,
                        discount: float = 1.0) -> np.ndarray:
    """
    Return the (Y, X) max over the future times of the BEV probability.

    The columns are limited to z_mask; future step k (0 = the first) is weighted by
    discount ** k: 1 = every step counts in full, smaller values let nearer steps dominate.
    """
    if not 0.0 <= discount <= 1.0:
        raise ValueError(f"discount = {discount!r} must be in [0, 1]")
    bev = fc.bev_probability(z_mask)
    weights = np.power(float(discount), np.arange(len(bev)), dtype=np.float64)
    return (bev * weights[:, None, None].astype(bev.dtype)).max(axis=0)


def resolve_precision(name: str, device: torch.device) -> str:
    """
    Resolve the precision name 'fp32', 'bf16', or 'auto' to 'fp32' or 'bf16'.

    'auto': bf16 where the device computes it natively (CPUs with AVX512-BF16/AMX through
    oneDNN, CUDA GPUs that support it), else fp32: torch's own rule, for the benches. The
    Forecaster's 'auto' measures instead (engines.select_engine).
    """
    if name not in PRECISIONS:
        raise ValueError(f"precision = {name!r} is not one of {', '.join(PRECISIONS)}")
    if name != "auto":
        return name
    if device.type == "cuda":
        return "bf16" if torch.cuda.is_bf16_supported() else "fp32"
    if device.type == "cpu" and torch.backends.mkldnn.is_available():
        return "bf16" if torch.ops.mkldnn._is_mkldnn_bf16_supported() else "fp32"
    return "fp32"


@dataclass(frozen=True)
class ForecasterOptions:
    """
    How Forecaster.from_checkpoint builds a Forecaster.

    The fields are the node's parameters of the same names; see the Forecaster docstring
    for the ones it passes on.

    device: "auto" (CUDA when available), "cpu", "cuda" or "cuda:N" (resolve_device).
    backend, precision: the network's engine and arithmetic (core/engines.py; "auto" =
        the fastest candidate measured at start-up).
    calibration_bags: bags whose first samples calibrate int8 (precision "int8").
    live_int8, int8_cache_dir: see the Forecaster.
    num_threads: torch and numba CPU threads (runtime.configure); 0 = leave their setting.
    warm_up: compile the renderer and run the network once before returning, so that
        the first real forecast is not the slow one.
    """

    device: str = "auto"
    backend: str = "auto"
    precision: str = "auto"
    calibration_bags: tuple[str, ...] = ()
    live_int8: bool = True
    int8_cache_dir: str | None = None
    num_threads: int = 0
    sensor: str | None = None
    forecast_period_s: float = 0.0
    motion_model: str = "constant_velocity"
    max_history_frames: int = 32
    max_rays: int = 0
    self_check_rays: int = 0
    depth_estimate: str = "median"
    free_space: str = "carve"
    past_returns: bool = False
    sensor_height: float = 0.0
    warm_up: bool = True


class Forecaster:
    """
    Bounded frame history -> occupancy forecasts and rendered future scans.

    model: an OccupancyNet built for `config` (put in eval mode here).
    config: the checkpoint's Config (grid, horizon, samples).
    device: torch device for the network and the renderer.
    sensor: ray pattern of the rendered future scans: None = the observed pattern
        (sensors.sensor_from_scan of the first scan added under a frame id, again when the
        frame id changes or the history is reset), a sensor name (sensors.get_sensor) or a
        SensorModel.
    forecast_period_s: cadence; 0 = forecast every frame, otherwise at most one forecast
        per period of input time (`due`).
    motion_model: "constant_velocity" (extrapolate the last two poses) or "stationary".
    max_history_frames: hard cap on the buffer length, whatever the input rate.
    max_rays: cap on the rays of a rendered future scan per time step (beams are kept,
        azimuths subsampled evenly); 0 = every ray of the sensor model.
    backend, precision: the network's inference engine ("torch", "openvino", "onnxruntime")
        and arithmetic ("fp32", "bf16", "int8"), each a name or "auto"
        (core/engines.select_engine: the fastest candidate measured here); the density is
        handed on in float32. ``selection`` says what was chosen and why.
    engine: an engines.Selection made already (it overrides backend and precision).
    calibration: input grids for int8 (engines.calibration_inputs).
    checkpoint_path: the checkpoint the model came from, if any: an int8 network quantized
        for it ahead of time (``occ-forecast quantize``, beside it) is a start-up candidate.
    int8_cache_dir: where live int8 keeps the network it calibrated; one calibrated at an
        earlier start is a start-up candidate too (core/int8_cache.py); None = nowhere.
    live_int8: with precision auto, no calibration, no saved int8 network and a CPU
        OpenVINO runs int8 on, calibrate int8 on the first forecasts' own input grids and
        keep it if it runs faster here (online/live_int8.py); ``selection`` then says so.
    self_check_rays: > 0 remembers forecasts so that ``run_self_check`` can score each
        against the sweep that arrives at its horizon, with that many of the sweep's rays,
        beside the paper's ray tracing (self_check.SelfCheck; ``self_check.summary()`` has
        the running figures); 0 = off.
    depth_estimate: a rendered ray's depth, the median of its termination distribution or
        its expectation (render.DEPTH_ESTIMATES), for the future scans and the self-check.
    free_space: "carve" zeroes the forecast density where the t0 sweep saw empty space, at
        every future time, before anything reads it (core/free_space.py); "keep" leaves
        the network's density as it is.
    past_returns: the rendered future scans keep the past returns' range where the past
        returns nearest in angle to a ray lie on one surface (core/past_returns.py, the
        `model + past returns` of evaluate), the rendered depth elsewhere; the grids and
        BEV are the network's either way.
    sensor_height_m: the LiDAR's height above the road, which a level_base grid counts z
        from; None: the mount rule (estimation/ground.choose_sensor_height) on the mount
        from TF and a running ground estimate (GroundTracker) refitted as frames are added,
        every GROUND_REFIT_S of input time; ``mount`` is the current choice.

    A level grid's up and heading (estimation/orientation.py) come from the same ground
    fits (the road's normal against the odometry's z) and from every frame's motion
    (base_link's x against the direction of travel); ``orientation`` is the current
    choice. ``log_orientation``: a log's orientation decided offline (core/samples.LogFrames,
    whose frames carry their up and heading), used instead of the running one.
    """

    def __init__(self, model: torch.nn.Module, config: Config, device: str | torch.device = "cpu",
                 sensor: "sensors.SensorModel | str | None" = None, *,
                 forecast_period_s: float = 0.0, motion_model: str = "constant_velocity",
                 max_history_frames: int = 32, max_rays: int = 0, precision: str = "fp32",
                 self_check_rays: int = 0, depth_estimate: str = "median",
                 free_space: str = "carve", sensor_height_m: float | None = None,
                 past_returns: bool = False, backend: str = "torch",
                 engine: "engines_mod.Selection | None" = None,
                 calibration: Sequence[np.ndarray] | None = None, live_int8: bool = True,
                 int8_cache_dir: str | Path | None = None,
                 checkpoint_path: str | Path | None = None):
        if motion_model not in MOTION_MODELS:
            raise ValueError(f"motion_model = {motion_model!r} is not one of "
                             f"{', '.join(MOTION_MODELS)}")
        render_mod.check_depth_estimate(depth_estimate)
        self.free_space = free_space_mod.check_free_space(free_space)
        self.past_returns = bool(past_returns)
        if max_history_frames < config.horizon.n_input:
            raise ValueError(f"max_history_frames = {max_history_frames} is below the model's "
                             f"horizon.n_input = {config.horizon.n_input}")
        self.config = config
        self.device = resolve_device(device)
        self.model = model.to(self.device).eval()
        self.checkpoint_path = Path(checkpoint_path) if checkpoint_path is not None else None
        self.live_int8 = None
        self.int8_skipped = ""  # why a saved int8 network was not used ("" = none was found)
        if engine is None:
            engine = self._select_engine(backend, precision, calibration, int8_cache_dir)
            # Only a selection made here: the warm-up probe shares the caller's engine.
            if live_int8 and live_int8_mod.wanted(engine, self.device):
                self.live_int8 = live_int8_mod.LiveInt8(self.model, engine,
                                                        threads=torch.get_num_threads(),
                                                        cache_dir=int8_cache_dir)
        self._use_selection(engine)
        self.forecast_period_s = float(forecast_period_s)
        self.motion_model = motion_model
        self.max_rays = int(max_rays)
        self.depth_estimate = depth_estimate
        self.fixed_sensor = sensors.get_sensor(sensor) if isinstance(sensor, str) else sensor
        self._observed_sensor = None
        self._observed_sensor_frame_id: str | None = None
        self._pattern = None  # (sensor, max_rays, origins, directions) of _ray_pattern
        self._pattern_lock = threading.Lock()
        h = config.horizon
        # Time span the oldest input needs, plus one period of slack for the selection.
        self.history_span_ns = int((h.input_span_s + h.tolerance_s + h.input_period_s) * 1e9)
        self._history: deque[Frame] = deque(maxlen=max_history_frames)
        self._lock = threading.Lock()
        self._last_forecast_stamp: int | None = None
        self.resets = 0
        self.duplicates = 0
        self.self_check = (SelfCheck(config, self_check_rays, depth_estimate=depth_estimate)
                           if self_check_rays > 0 else None)
        self.sensor_height_m = sensor_height_m
        self._ground = GroundTracker()
        self._ground_lock = threading.Lock()  # add_frame fits, forecast reads the estimate
        self._ground_fit_ns: int | None = None  # stamp of the last sweep fitted
        self.mount: MountHeight | None = None
        self._road_up = orientation_mod.RoadUp(max_fits=orientation_mod.UP_WINDOW)
        self._heading = orientation_mod.TravelHeading()
        self.orientation: orientation_mod.Orientation | None = None
        self.log_orientation: orientation_mod.Orientation | None = None
        # Share of the last forecast's t0 returns on the road inside the grid (level_base).
        self.road_fraction: float | None = None

    def _select_engine(self, backend: str, precision: str,
                       calibration: Sequence[np.ndarray] | None,
                       int8_cache_dir: str | Path | None) -> "engines_mod.Selection":
        """
        Time the candidates at start-up (engines.select_engine).

        Without calibration grids, a saved int8 network (beside the checkpoint, or in the
        cache) is the int8 candidate.
        """
        engines_mod.check_choice(backend, precision)
        example = engines_mod.example_input(self.config, self.device)
        threads = torch.get_num_threads()
        saved, onnx_model = None, None
        if int8_cache.saved_int8_applies(backend, precision, self.device, calibration):
            try:  # the cache's key is the ONNX export, which the selection needs anyway
                onnx_model = engines_mod.export_onnx(self.model, example)
            except Exception:  # the selection reports the export's failure
                onnx_model = None
            cache = (int8_cache.Int8Cache(int8_cache_dir, onnx_model)
                     if int8_cache_dir is not None and onnx_model else None)
            engine, note = int8_cache.find_saved_int8(self.checkpoint_path, cache, threads)
            saved = (engine, note) if engine is not None else None
            self.int8_skipped = note if engine is None else ""
        return engines_mod.select_engine(self.model, example, backend, precision,
                                         threads=threads, calibration=calibration,
                                         saved_int8=saved, onnx_model=onnx_model)

    def _use_selection(self, selection: "engines_mod.Selection") -> None:
        self.selection = selection
        self.engine = selection.engine
        self.backend, self.precision = selection.backend, selection.precision

    def _run_network(self, occupancy: torch.Tensor) -> torch.Tensor:
        """One pass of the engine (during a live int8 trial, of the one it times next)."""
        if self.live_int8 is None:
            return self.engine(occupancy)
        engine = self.live_int8.engine_to_run()
        t = time.perf_counter()
        sigma = engine(occupancy)
        decided = self.live_int8.after_pass(occupancy, engine, _ms_since(t))
        if decided is not None:
            self._use_selection(decided)
            self.live_int8 = None
        return sigma

    @classmethod
    def from_checkpoint(cls, path: str | Path,
                        options: ForecasterOptions = ForecasterOptions()) -> "Forecaster":
        """
        Load a checkpoint and make it ready to forecast.

        Ready means: the network prepared for inference (BN folded; on the CPU channels_last
        weights too, about 60 ms less per forecast for cpu-1s, BENCHMARKS.md "Node"), on the
        options' device and precision, warmed up. Raises CheckpointError when the file does
        not load and ValueError for an option the checkpoint or the machine cannot take.
        """
        from ..learning.checkpoint import CheckpointError, load_checkpoint
        from ..learning.model import fuse_for_inference, prepare_for_inference

        path = Path(path)
        device = resolve_device(options.device)
        runtime.configure(options.num_threads)
        if not path.is_file():
            raise CheckpointError(f"checkpoint {path} does not exist")
        try:
            loaded = load_checkpoint(path, map_location=device)
        except CheckpointError as exc:
            raise CheckpointError(f"cannot load checkpoint: {exc}") from None
        except Exception as exc:  # torch raises many kinds on a torn or foreign file
            raise CheckpointError(f"cannot load checkpoint {path}: "
                                  f"{type(exc).__name__}: {exc}") from None
        with torch.inference_mode():
            net = (prepare_for_inference(loaded.model) if device.type == "cpu"
                   else fuse_for_inference(loaded.model))
        config = loaded.config
        wants_int8 = options.precision == "int8" or (
            options.precision == "auto" and engines_mod.INT8_WITHIN_BOUND)
        calibration = (engines_mod.calibration_inputs(options.calibration_bags, config)
                       if wants_int8 and options.calibration_bags else None)
        forecaster = cls(
            net.to(device), config, device, options.sensor or None,
            forecast_period_s=options.forecast_period_s, motion_model=options.motion_model,
            max_history_frames=max(options.max_history_frames, config.horizon.n_input),
            max_rays=options.max_rays, precision=options.precision,
            self_check_rays=options.self_check_rays, depth_estimate=options.depth_estimate,
            free_space=options.free_space, sensor_height_m=options.sensor_height or None,
            past_returns=options.past_returns, backend=options.backend,
            calibration=calibration, live_int8=options.live_int8,
            int8_cache_dir=options.int8_cache_dir, checkpoint_path=path)
        if options.warm_up:
            forecaster.warm_up()
        return forecaster

    def warm_up(self) -> None:
        """
        Compile the renderer's kernels and run the network once on a made-up history.

        The run uses a separate Forecaster sharing the network, so this one's history
        stays empty.
        """
        h = self.config.horizon
        probe = Forecaster(self.model, self.config, self.device, self.fixed_sensor or "vlp16",
                           max_rays=512, engine=self.selection)
        rng = np.random.default_rng(0)
        pts = (rng.normal(size=(2000, 3)) * [10, 10, 1]).astype(np.float32)
        for k in range(h.n_input):
            probe.add_frame(Frame(int(k * h.input_period_s * 1e9) + 1, pts, np.eye(4), {},
                                  "warm-up"))
        probe.forecast()

    # ---------------------------------------------------------------- history
    @property
    def history_length(self) -> int:
        return len(self._history)

    def reset(self) -> None:
        """Forget the history (and the observed ray pattern)."""
        with self._lock:
            self._clear_history()
        if self.self_check is not None:  # nothing waiting can match the new history
            self.self_check.forget()

    def _clear_history(self) -> None:
        """Under self._lock."""
        self._history.clear()
        self._last_forecast_stamp = None
        self._observed_sensor = None
        self.resets += 1

    def add_frame(self, frame: Frame) -> str:
        """
        Append a frame; cheap.

        Returns "added", "duplicate" (same stamp, ignored) or "reset" (stamp went backwards:
        the history was cleared and restarted with it).
        """
        outcome = "added"
        with self._lock:
            if self._history:
                newest = self._history[-1].stamp_ns
                if frame.stamp_ns == newest:
                    self.duplicates += 1
                    return "duplicate"
                if frame.stamp_ns < newest:
                    self._clear_history()
                    outcome = "reset"
            self._history.append(frame)
            oldest_wanted = frame.stamp_ns - self.history_span_ns
            while len(self._history) > 1 and self._history[0].stamp_ns < oldest_wanted:
                self._history.popleft()
        if outcome == "reset" and self.self_check is not None:
            self.self_check.forget()
        self._fit_ground(frame)
        if self.fixed_sensor is None:
            self.sensor_for(frame)
        return outcome

    def _fit_ground(self, frame: Frame) -> None:
        """
        Follow the road and the motion on a new sweep (level grids).

        The motion on every sweep (a few vector operations); the ground is refitted when
        due: on every sweep until a few fits are in, then every GROUND_REFIT_S of input
        time. Here rather than in forecast(): a fit costs 10-30 ms, which the first sweeps
        of a drive, before the history is long enough to forecast, pay off the latency path.
        """
        if self.config.grid.frame == "sensor":
            return
        with self._ground_lock:
            up = None if self.orientation is None else self.orientation.up_world
            self._heading.add(frame.stamp_ns, frame.T_world_sensor, frame.T_base_sensor, up)
            last = self._ground_fit_ns
            if not (last is None or frame.stamp_ns < last or len(self._road_up) < 3
                    or frame.stamp_ns - last >= GROUND_REFIT_S * 1e9):
                return
            fit = fit_ground(frame.points, frame.T_world_sensor)
            self._ground_fit_ns = frame.stamp_ns
            if self.config.grid.frame == "level_base" and self.sensor_height_m is None:
                self._ground.add_fit(fit)
            if fit is not None:
                self._road_up.add(frame.stamp_ns, fit.normal_sensor, frame.T_world_sensor)

    def run_self_check(self, busy: bool = False):
        """
        Score the waiting forecast whose horizon is the newest frame's stamp.

        See self_check.SelfCheck.check (``busy``: the next forecast is computing or waits);
        None when off or nothing matches. Call it after a forecast is out, so that its cost
        stays off the forecast's latency.
        """
        if self.self_check is None:
            return None
        with self._lock:
            newest = self._history[-1] if self._history else None
        return None if newest is None else self.self_check.check(newest, busy)

    def due(self, stamp_ns: int) -> bool:
        """Whether a forecast at this stamp keeps to the cadence (forecast_period_s)."""
        with self._lock:
            last = self._last_forecast_stamp
        if self.forecast_period_s <= 0 or last is None or stamp_ns < last:
            return True
        tol = self.config.horizon.tolerance_s
        return (stamp_ns - last) * 1e-9 >= self.forecast_period_s - tol

    def select_inputs(self, stamp_ns: int | None = None) -> list[Frame]:
        """
        Return the n_input frames for t0 = stamp_ns (default: the newest), oldest first.

        Each wanted time t0 - k * input_period_s takes the nearest frame in the history
        (samples.nearest_frames, the rule training samples are built with); raises
        ForecastUnavailable when one is further than tolerance_s from it, or when one frame
        would fill two wanted times.
        """
        h = self.config.horizon
        with self._lock:
            history = list(self._history)
        if not history:
            raise ForecastUnavailable("no frames yet")
        stamps = [f.stamp_ns for f in history]
        if stamp_ns is None:
            stamp_ns = stamps[-1]
        wanted = [stamp_ns + offset_ns for offset_ns in h.input_offsets_ns]
        tol_ns = h.tolerance_ns
        picked = samples.nearest_frames(stamps, wanted, tol_ns)
        if picked is None:
            have = (stamps[-1] - stamps[0]) * 1e-9
            missing = [t for t, w in zip(h.input_times_s, wanted)
                       if samples.nearest_frames(stamps, [w], tol_ns) is None]
            what = (f"no frame within {h.tolerance_s:g} s of t0{missing[0]:+.3f} s" if missing
                    else "one frame is the nearest to two wanted times")
            raise ForecastUnavailable(f"waiting for history: {what} (history holds "
                                      f"{len(stamps)} frames over {have:.2f} s)")
        return [history[j] for j in picked]

    # ---------------------------------------------------------------- forecasting
    def sensor_for(self, frame: Frame) -> "sensors.SensorModel | None":
        """
        Return the ray pattern of the rendered scans (see the class docstring).

        add_frame calls it on every frame, so that an observed pattern and its thinned rays
        are made from the first scan of a frame id, while the history is still too short
        to forecast: on a 123k-return HDL-64E scan they cost about 60 ms, which the first
        forecast paid before (BENCHMARKS.md "Node on dense LiDARs").
        """
        if self.fixed_sensor is not None:
            return self.fixed_sensor
        with self._pattern_lock:  # add_frame's thread and the forecasting one
            refresh = (self._observed_sensor is None
                       or self._observed_sensor_frame_id != frame.frame_id)
            if refresh and len(frame.points) >= 100:
                try:
                    observed = sensors.sensor_from_scan(frame.points, frame.fields.get("ring"))
                except ValueError:
                    observed = None  # a degenerate scan: keep the previous pattern (or none)
                if observed is not None:
                    self._ray_pattern(observed)
                    self._observed_sensor = observed
                    self._observed_sensor_frame_id = frame.frame_id
            return self._observed_sensor

    def future_poses(self, inputs: Sequence[Frame], future_stamps_ns: np.ndarray) -> np.ndarray:
        """(T, 4, 4) world poses of the sensor at the future stamps."""
        last = inputs[-1].T_world_sensor
        if self.motion_model == "stationary" or len(inputs) < 2:
            return np.repeat(last[None], len(future_stamps_ns), axis=0)
        stamps = np.array([f.stamp_ns for f in inputs[-2:]], dtype=np.int64)
        poses = np.stack([f.T_world_sensor for f in inputs[-2:]])
        return transforms.extrapolate_constant_velocity(stamps, poses, future_stamps_ns)

    def step(self, frame: Frame) -> Forecast | None:
        """add_frame then forecast when due and possible; None otherwise."""
        self.add_frame(frame)
        if not self.due(frame.stamp_ns):
            return None
        try:
            return self.forecast(frame.stamp_ns)
        except ForecastUnavailable:
            return None

    def forecast(self, stamp_ns: int | None = None,
                 future_poses_world: np.ndarray | None = None, *,
                 render_future: bool = True, visibility: bool = True) -> Forecast:
        """
        Return the forecast at t0 = stamp_ns (default: the newest frame).

        future_poses_world: (n_output, 4, 4) sensor poses to render from instead of the
        motion model's (e.g. a planned trajectory).
        render_future: False skips the rendered future scans (future_points is then a list
        of empty arrays): the costliest stage after the network, for a caller that does not
        need them. visibility: False skips the t0 rays' observed-column mask (every column
        counts as observed), which only the BEV grids use; the t0 sweep is traced anyway
        when free_space is "carve" or the network takes its free space as input.
        """
        cfg, grid, h = self.config, self.config.grid, self.config.horizon
        timings: dict[str, float] = {}
        t_start = time.perf_counter()
        inputs = self.select_inputs(stamp_ns)
        t0 = inputs[-1].stamp_ns

        future_stamps = t0 + np.asarray(h.output_offsets_ns, dtype=np.int64)
        if future_poses_world is None:
            future_poses_world = self.future_poses(inputs, future_stamps)
        future_poses_world = np.asarray(future_poses_world, dtype=np.float64)
        if future_poses_world.shape != (h.n_output, 4, 4):
            raise ValueError(f"future_poses_world has shape {future_poses_world.shape}, "
                             f"expected ({h.n_output}, 4, 4)")
        inputs = [*inputs[:-1], self._levelled(inputs[-1])]
        sample = samples.make_sample(inputs, None, cfg, output_poses_world=future_poses_world)
        if grid.frame == "level_base":  # the t0 sweep's share of returns on the road, in the grid
            self.road_fraction = road_fraction(sample.newest_returns(), grid.z_range)
        timings["prepare"] = _ms_since(t_start)

        seen = None
        if visibility or self.free_space == "carve" or cfg.model.free_space_input:
            t = time.perf_counter()
            seen = free_space_mod.seen_by_newest_sweep(sample, grid)
            timings["visibility"] = _ms_since(t)
        t = time.perf_counter()
        occupancy = network_input([sample], cfg, self.device,
                                  seen=[seen] if seen is not None else None)
        timings["input"] = _ms_since(t)
        t = time.perf_counter()
        with torch.inference_mode():
            # A channels_last network (model.prepare_for_inference) hands back a strided
            # view: make it dense once, here, or every later pass (probability, renderer,
            # threshold, BEV max) walks it out of order (measured: BEV 8 ms instead of 1).
            sigma = self._run_network(occupancy).contiguous()  # [1, T_out, Z, Y, X] float32
            if self.free_space == "carve":  # in place: the engine's output is this pass's own
                sigma = free_space_mod.carve(sigma, seen.carvable, in_place=True)
        timings["network"] = _ms_since(t)

        T_ref_future = np.asarray(sample.T_ref_output, dtype=np.float64)
        if render_future:
            t = time.perf_counter()
            past = sample.input_points[:, :3] if self.past_returns else None
            future_points = self._render_future(sigma, T_ref_future, self.sensor_for(inputs[-1]),
                                                past)
            timings["render"] = _ms_since(t)
        else:
            future_points = [np.zeros((0, 3), np.float32) for _ in range(h.n_output)]
        observed = (seen.observed_columns if visibility
                    else np.ones(grid.shape_zyx[1:], dtype=bool))

        sigma_np = sigma[0].float().cpu().numpy()
        if self.self_check is not None:
            self.self_check.remember(t0, sigma_np, sample.T_world_ref, sample.input_points[:, :3])
        with self._lock:
            if self._last_forecast_stamp is None or t0 > self._last_forecast_stamp:
                self._last_forecast_stamp = t0
        timings["total"] = _ms_since(t_start)
        return Forecast(
            stamp_ns=int(t0), frame_id=inputs[-1].frame_id, times_s=tuple(h.output_times_s),
            sigma=sigma_np,
            T_world_ref=np.asarray(sample.T_world_ref, dtype=np.float64),
            T_world_future=future_poses_world, T_ref_future=T_ref_future,
            future_points=future_points, observed_columns=observed,
            input_stamps_ns=np.array([f.stamp_ns for f in inputs], dtype=np.int64),
            timings_ms=timings)

    def _levelled(self, t0: Frame) -> Frame:
        """
        Return the t0 frame as the level grid stands: its up, heading and LiDAR height.

        The orientation rule (estimation/orientation.decide) on the running road normal and
        motion (self.orientation), and the mount rule on the mount from TF and the ground
        estimate (self.mount), which add_frame keeps up to date (t0's sweep is in them when
        a fit was due); forecast() then measures the sweep's share of returns on the road
        (self.road_fraction).
        """
        if self.config.grid.frame == "sensor":
            return t0
        with self._ground_lock:
            if self.log_orientation is not None:
                self.orientation = self.log_orientation
                up, offset = t0.up_world, self.log_orientation.heading_offset_rad
            else:
                road_up, fits = self._road_up.at()
                self.orientation = orientation_mod.decide(road_up, fits, self._heading)
                up, offset = self.orientation.up_world, self.orientation.heading_offset_rad
            estimate = self._ground.estimate if self.sensor_height_m is None else None
        t0 = replace(t0, up_world=up, heading_offset_rad=offset)
        if self.config.grid.frame != "level_base":
            return t0
        tf_height = float(np.asarray(t0.T_base_sensor)[2, 3])
        self.mount = choose_sensor_height(tf_height, estimate, self.sensor_height_m)
        return replace(t0, sensor_height_m=self.mount.height_m)

    def _ray_pattern(self, sensor: "sensors.SensorModel") -> tuple[np.ndarray, np.ndarray]:
        """Ray origins and unit directions (Q, 3) in the sensor frame, thinned to max_rays."""
        cached = self._pattern
        if cached is not None and cached[0] is sensor and cached[1] == self.max_rays:
            return cached[2], cached[3]  # one pattern for many forecasts: made once
        origins, dirs = self._thinned_pattern(sensor)
        self._pattern = (sensor, self.max_rays, origins, dirs)
        return origins, dirs

    def _thinned_pattern(self, sensor: "sensors.SensorModel") -> tuple[np.ndarray, np.ndarray]:
        origins = np.asarray(sensor.origins(), dtype=np.float64)
        dirs = np.asarray(sensor.directions(), dtype=np.float64)
        if self.max_rays and len(dirs) > self.max_rays:
            # Even subsampling over the whole pattern thins every beam alike.
            keep = np.unique(np.linspace(0, len(dirs) - 1, self.max_rays).round().astype(np.int64))
            origins, dirs = origins[keep], dirs[keep]
        return origins, dirs

    def _render_future(self, sigma: torch.Tensor, T_ref_future: np.ndarray,
                       sensor: "sensors.SensorModel | None", past: np.ndarray | None = None
                       ) -> list[np.ndarray]:
        n_out = T_ref_future.shape[0]
        if sensor is None:
            return [np.zeros((0, 3), np.float32) for _ in range(n_out)]
        res, keep = self.render_scans(sigma, T_ref_future, sensor, past)
        points = res.points()
        return [points[k][keep[k]].astype(np.float32) for k in range(n_out)]

    def render_scans(self, sigma: torch.Tensor, T_ref_views: np.ndarray,
                     sensor: "sensors.SensorModel", past: np.ndarray | None = None
                     ) -> tuple[views.RayDepths, np.ndarray]:
        """
        Render the sensor's rays from T_ref_views (T, 4, 4) through sigma [1, T, Z, Y, X].

        Returns the rendered rays (core/views.RayDepths) and the (T, Q) mask of those that
        make a return: a surface inside the grid within the sensor's range (its min_range
        for named sensor models only: an observed pattern's is only the nearest return of
        one scan, not a property of the sensor). ``past`` (M, 3): the past returns in the
        reference frame, kept where they agree (views.with_past_returns); None: the
        rendered depths as they are.
        """
        o_sensor, d_sensor = self._ray_pattern(sensor)  # (Q, 3) sensor frame
        origins, dirs = views.pose_rays(T_ref_views, o_sensor, d_sensor)
        res = views.render_rays(sigma, origins, dirs, self.config.grid, self.depth_estimate)
        if past is not None:  # the past returns (M, 3), reference frame, where they agree
            res, _ = views.with_past_returns(res, past)
        keep = res.surface.copy()
        with np.errstate(invalid="ignore"):  # NaN depths of rays that never entered
            if sensor is not self._observed_sensor:
                keep &= res.depth >= float(sensor.min_range)
            keep &= res.depth <= float(sensor.max_range)
        return res, keep


def _ms_since(t: float) -> float:
    return (time.perf_counter() - t) * 1e3
