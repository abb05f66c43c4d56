"""
The `forecaster` rclpy lifecycle node: live LiDAR + pose in, 4D occupancy forecasts out.

A shell: it declares the parameters, converts messages, counts and publishes. The online
logic is ROS-free: online.OnlineFrames pairs each decoded cloud with its pose and mount
(or names why it is skipped), forecaster.Forecaster keeps the history and forecasts. The
executor thread only decodes clouds and appends posed frames to the history (cheap);
inference runs on a worker thread fed through a one-slot mailbox, so callbacks stay
responsive and, when inference is slower than the input, the newest cloud wins and the
skipped ones are counted. A second worker builds and publishes the messages of each
forecast (only the outputs that have a subscriber) and runs the self-check, while the
first already forecasts the next cloud: the network's pass leaves a core and the GIL
free for it.

Life cycle (rclpy.lifecycle): configure loads and warms the model
(Forecaster.from_checkpoint) and creates the publishers; activate subscribes and starts the
worker; deactivate stops them; cleanup frees the model. autostart (default) runs
configure + activate at start-up.

Topics (node-relative, remap them in a launch file):
  in   ~/input/pointcloud   sensor_msgs/PointCloud2   (QoS: input_qos)
  in   ~/input/odometry     nav_msgs/Odometry         (odometry_source topic)
  in   /tf, /tf_static      tf2_msgs/TFMessage        mount base_frame -> cloud frame
                                                      (extrinsic_source tf), pose
                                                      (odometry_source tf)
  out  ~/output/occupancy   sensor_msgs/PointCloud2   x y z t probability (float32)
  out  ~/output/bev/t_<k>   nav_msgs/OccupancyGrid    k = 1 .. n_output (t = k * period)
  out  ~/output/bev/horizon nav_msgs/OccupancyGrid    max over the future steps
  out  ~/output/future_points sensor_msgs/PointCloud2 x y z t (float32)
  out  ~/debug/processing_time_ms, ~/debug/pipeline_latency_ms   std_msgs/Float64
  out  /diagnostics         diagnostic_msgs/DiagnosticArray
Outputs are depth-1 reliable, in forecast_frame, stamped with the input cloud's stamp.
"""
from __future__ import annotations

import argparse
import gc
import queue
import sys
import threading
import time
from pathlib import Path

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from lifecycle_msgs.msg import State as StateMsg
from nav_msgs.msg import OccupancyGrid, Odometry
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy._rclpy_pybind11 import RCLError
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException
from rclpy.lifecycle import LifecycleNode, State, TransitionCallbackReturn
from rclpy.node import Node
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy,
                       qos_profile_sensor_data)
from rclpy.utilities import remove_ros_args
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import Float64

from ..estimation.ground import MIN_ROAD_FRACTION
from ..io import pointcloud2, transforms
from .. import runtime
from ..io.transforms import matrix_to_quat
from . import fastdds, params as params_mod
from .conversions import stamp_to_ns
from .diagnostics import PipelineStats, Thresholds, diagnostic_array, pipeline_latency_ms
from .mailbox import LatestMailbox
from ..online.intake import OnlineFrames, OnlineSettings, SkipReason, Skipped
from .tf_listener import TransformSource

NODE_NAME = "forecaster"
OUTPUT_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
RELIABLE_INPUT_QOS = QoSProfile(depth=5, reliability=ReliabilityPolicy.RELIABLE,
                                history=HistoryPolicy.KEEP_LAST)
# Clouds newer than the newest odometry wait (odom_wait_s) at most this many at once;
# beyond it the oldest is skipped, so memory stays bounded whatever the odometry does.
MAX_PENDING_CLOUDS = 16
THROTTLE_S = 5.0
TF_CACHE_S = 10.0  # dynamic transforms kept, as tf2's default buffer
PENDING_CHECK_S = 0.05  # how often waiting clouds are checked for their time-out
# The forecast outputs, by their publish_* parameter names; each costs work only while
# someone subscribes to it (listened_outputs).
FORECAST_OUTPUTS = ("bev", "horizon", "occupancy", "future_points")


def _ms_since(t: float) -> float:
    return (time.perf_counter() - t) * 1e3


class StartupError(RuntimeError):
    """The node cannot start (bad parameter, checkpoint that does not load); exit non-zero."""


def declare_parameters(node: Node) -> params_mod.NodeParams:
    """Declare every parameter (description, range, read-only) and return the values."""
    values = {}
    for spec in params_mod.PARAMETERS:
        desc = ParameterDescriptor(description=spec.description, read_only=True)
        if spec.choices:
            desc.additional_constraints = "one of: " + ", ".join(spec.choices)
        if spec.range is not None:
            if isinstance(spec.default, float):
                desc.floating_point_range = [FloatingPointRange(
                    from_value=float(spec.range[0]), to_value=float(spec.range[1]), step=0.0)]
            else:
                desc.integer_range = [IntegerRange(
                    from_value=int(spec.range[0]), to_value=int(spec.range[1]), step=1)]
        try:
            values[spec.name] = node.declare_parameter(spec.name, spec.default, desc).value
        except (InvalidParameterTypeException, InvalidParameterValueException) as exc:
            raise StartupError(f"parameter {spec.name}: {exc} (default {spec.default!r}; "
                               f"{spec.description})") from None
    try:
        return params_mod.check_values(values)
    except ValueError as exc:
        raise StartupError(str(exc)) from None


class ForecasterNode(LifecycleNode):
    """
    The forecaster's lifecycle node; see the module docstring.

    Raises StartupError for a bad parameter; with autostart a failed configure is a
    StartupError too (main exits non-zero).
    """

    def __init__(self, **node_kwargs) -> None:
        super().__init__(NODE_NAME, **node_kwargs)
        self._guard_change_state()
        self.p = declare_parameters(self)
        self.stats = PipelineStats()
        self._mount_source = ""  # the LiDAR height source last logged (_report_mount)
        self._orientation_sources = ("", "")  # the grid's up and heading sources last logged
        self.thresholds = Thresholds(self.p.latency_warn_ms, self.p.latency_error_ms,
                                     self.p.drop_warn_ratio, self.p.drop_error_ratio,
                                     self.p.stale_input_s)
        self.T_base_lidar = (params_mod.lidar_extrinsic(self.p)
                             if self.p.extrinsic_source == "parameters" else None)
        self.stats.set_sources(
            extrinsic_source=("parameters lidar_xyz, lidar_rotation"
                              if self.T_base_lidar is not None
                              else f"tf {self.p.base_frame} -> cloud frame_id"),
            pose_source=(f"tf {self.p.forecast_frame} -> {self.p.base_frame}"
                         if self.p.odometry_source == "tf" else "topic ~/input/odometry"),
            fastdds_profile=fastdds.active_profile())
        self.forecaster = None
        self.config_error = ""
        self._active: list = []  # what activate creates and deactivate destroys
        self._worker: threading.Thread | None = None
        self._publisher: threading.Thread | None = None
        self._forecasting = threading.Event()  # the worker is inside Forecaster.forecast
        # Forecasts from the inference worker to the publishing one: one waits at most
        # while one is published (put blocks beyond that), so none is lost or reordered.
        self._outbox: queue.Queue = queue.Queue(maxsize=1)
        self.mailbox: LatestMailbox = LatestMailbox()
        self.mailbox.close()  # activate opens a fresh one with its worker
        self.tf: TransformSource | None = None
        self.online = OnlineFrames(OnlineSettings(
            forecast_frame=self.p.forecast_frame, base_frame=self.p.base_frame,
            odometry_source=self.p.odometry_source, T_base_lidar=self.T_base_lidar,
            lidar_frame=self.p.lidar_frame, tf_timeout_s=self.p.tf_timeout_s,
            odom_wait_s=self.p.odom_wait_s,
            odom_max_extrapolation_s=self.p.odom_max_extrapolation_s,
            odom_max_age_s=self.p.odom_max_age_s, max_pending=MAX_PENDING_CLOUDS))
        self._last_warned: dict[SkipReason, float] = {}

    # ------------------------------------------------------------------ life cycle
    def _guard_change_state(self) -> None:
        """
        Keep a transition the current state does not have from ending the node.

        rclpy (7.1) lets the RCLError of a transition the current state does not have
        (e.g. cleanup while active) escape the ~/change_state service, which ends spin and
        with it the node. Answer success = false instead, as rclcpp's lifecycle node does.
        """
        service = self._service_change_state
        serve = service.callback

        def guarded(request, response):
            try:
                return serve(request, response)
            except RCLError as exc:
                self.get_logger().warning(f"transition {request.transition.id} refused: {exc}")
                response.success = False
                return response

        service.callback = guarded

    def on_configure(self, state: State) -> TransitionCallbackReturn:
        """
        Load and warm up the model, create the publishers.

        A failure goes to ErrorProcessing (then back to unconfigured) with the reason
        logged.
        """
        try:
            self._load_model()
            if self.T_base_lidar is not None:
                self._check_height_bands(float(self.T_base_lidar[2, 3]))
        except StartupError as exc:
            self.config_error = str(exc)
            self.get_logger().error(f"configure failed: {exc}")
            self._release_model()
            return TransitionCallbackReturn.ERROR
        self._make_publishers()
        self.config_error = ""
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: State) -> TransitionCallbackReturn:
        """Subscribe to the inputs (and TF), start the inference worker and the timers."""
        self._make_subscriptions()
        self.mailbox = LatestMailbox()
        self._outbox = queue.Queue(maxsize=1)
        self._worker = threading.Thread(target=self._worker_loop, name="forecaster-inference",
                                        daemon=True)
        self._publisher = threading.Thread(target=self._publish_loop,
                                           name="forecaster-publish", daemon=True)
        self._worker.start()
        self._publisher.start()
        self.get_logger().info("forecaster active")
        return super().on_activate(state)  # activates the lifecycle publishers

    def on_deactivate(self, state: State) -> TransitionCallbackReturn:
        """
        Stop input and output.

        Subscriptions and timers gone, the worker joined, the history and waiting clouds
        dropped (a later activate starts afresh).
        """
        self._stop_active()
        return super().on_deactivate(state)

    def on_cleanup(self, state: State) -> TransitionCallbackReturn:
        """Destroy the publishers and free the model."""
        self._destroy_publishers()
        self._release_model()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: State) -> TransitionCallbackReturn:
        self._stop_active()
        self._destroy_publishers()
        self._release_model()
        return TransitionCallbackReturn.SUCCESS

    def on_error(self, state: State) -> TransitionCallbackReturn:
        self.get_logger().error(f"error processing from {state.label}: releasing everything "
                                f"({self.config_error or 'see the log above'})")
        self._stop_active()
        self._destroy_publishers()
        self._release_model()
        return TransitionCallbackReturn.SUCCESS  # back to unconfigured: configure may be retried

    def _stop_active(self) -> None:
        self.mailbox.close()
        if self._worker is not None:
            self._worker.join(timeout=30.0)
            self._worker = None
        if self._publisher is not None:  # after the worker: nothing more comes after None
            try:
                self._outbox.put(None, timeout=30.0)  # behind the forecast still in hand
                self._publisher.join(timeout=30.0)
            except queue.Full:
                self.get_logger().error("the publishing worker did not take its last "
                                        "forecast within 30 s; leaving it")
            self._publisher = None
        for entity in self._active:
            if isinstance(entity, TransformSource):
                entity.destroy()
            elif hasattr(entity, "cancel"):  # a timer
                self.destroy_timer(entity)
            else:
                self.destroy_subscription(entity)
        self._active.clear()
        self.tf = self.online.tf = None
        self.online.clear()
        if self.forecaster is not None:
            self.forecaster.reset()

    def _release_model(self) -> None:
        self.forecaster = None
        gc.collect()

    # ------------------------------------------------------------------ set-up
    def _check_height_bands(self, lidar_height: float) -> None:
        """Raise StartupError when a height band selects no grid layer for this mount."""
        for name in ("bev_height_range", "occupancy_height_range"):
            if not self._height_layers(name, lidar_height).any():
                band = list(getattr(self.p, name))
                raise StartupError(
                    f"parameter {name} = {band} selects no layer of the grid (z "
                    f"{list(self.config.grid.z_range)} m in the {self.config.grid.frame} "
                    f"frame, lidar {lidar_height:g} m above the base frame)")

    def _height_layers(self, name: str, lidar_height: float) -> np.ndarray:
        """(Z,) bool grid layers of the height band parameter `name`."""
        # lazy: as torch (see _load_model)
        from .outputs import bev_layers

        return bev_layers(self.config.grid, lidar_height, tuple(getattr(self.p, name)))

    def _load_model(self) -> None:
        # Before the forecaster loads numba: its thread count then holds in the worker too.
        runtime.configure(self.p.num_threads)
        from ..learning.checkpoint import CheckpointError
        from ..online.forecaster import Forecaster, ForecasterOptions

        p = self.p
        path = Path(p.checkpoint) if p.checkpoint else params_mod.default_checkpoint()
        options = ForecasterOptions(
            device=p.device, backend=p.backend, precision=p.precision,
            calibration_bags=(p.calibration_bag,) if p.calibration_bag else (),
            live_int8=p.live_int8, int8_cache_dir=params_mod.int8_cache_dir(p.int8_cache_dir),
            num_threads=p.num_threads,
            sensor=p.sensor or None, forecast_period_s=p.forecast_period_s,
            motion_model=p.motion_model, max_history_frames=p.max_history_frames,
            max_rays=p.max_rays, self_check_rays=p.self_check_rays,
            depth_estimate=p.depth_estimate, free_space=p.free_space,
            past_returns=p.past_returns, sensor_height=p.sensor_height)
        try:
            self.forecaster = Forecaster.from_checkpoint(path, options)
        except CheckpointError as exc:
            raise StartupError(f"{exc} (parameter checkpoint)") from None
        except (KeyError, ValueError) as exc:
            raise StartupError(f"parameter device / backend / precision / calibration_bag / "
                               f"sensor / motion_model / depth_estimate / free_space: "
                               f"{exc}") from None
        self.config = self.forecaster.config
        self.checkpoint_path = path
        from . import outputs
        outputs.warm_up()  # the occupancy cloud's kernel, off the first forecast's latency
        g, h = self.config.grid, self.config.horizon
        self.get_logger().info(
            f"checkpoint {path} ({self.config.name}): grid {g.shape_zyx} at {g.voxel_size} m, "
            f"{h.n_input} in / {h.n_output} out every {h.output_period_s} s, device "
            f"{self.forecaster.device}, {self.forecaster.precision}; forecaster ready")
        self._reported_selection = None
        self._report_engine(self.forecaster.selection)
        if self.forecaster.int8_skipped:  # e.g. a checkpoint retrained after quantize
            self.get_logger().warning(self.forecaster.int8_skipped)
        live = self.forecaster.live_int8
        if live is not None:
            self.get_logger().info(
                f"int8 is calibrated on the first {live.count} sweeps "
                f"and kept if faster here (parameter live_int8)")

    def _report_engine(self, sel) -> None:
        """Log the network's engine and put it in /diagnostics, once per choice."""
        if sel is self._reported_selection:
            return
        self._reported_selection = sel
        self.get_logger().info(
            f"network engine {sel.backend} {sel.precision}: {sel.reason}"
            + (f" ({sel.times_text()})" if sel.times_ms else "")
            + "".join(f"; {k} failed: {v}" for k, v in sel.failed.items())
            + f"; CPU {sel.cpu.summary()}")
        self.stats.set_engine(sel.backend, sel.precision, sel.reason, sel.times_text(),
                              sel.cpu.summary())

    def _make_publishers(self) -> None:
        lifecycle = self.create_lifecycle_publisher
        self.pub_occupancy = lifecycle(PointCloud2, "~/output/occupancy", OUTPUT_QOS)
        self.pub_points = lifecycle(PointCloud2, "~/output/future_points", OUTPUT_QOS)
        self.pub_bev = [lifecycle(OccupancyGrid, f"~/output/bev/t_{k + 1}", OUTPUT_QOS)
                        for k in range(self.config.horizon.n_output)]
        self.pub_horizon = lifecycle(OccupancyGrid, "~/output/bev/horizon", OUTPUT_QOS)
        self.pub_processing = lifecycle(Float64, "~/debug/processing_time_ms", OUTPUT_QOS)
        self.pub_latency = lifecycle(Float64, "~/debug/pipeline_latency_ms", OUTPUT_QOS)
        self.pub_diag = lifecycle(DiagnosticArray, "/diagnostics", 10)
        self._publishers_made = [self.pub_occupancy, self.pub_points, *self.pub_bev,
                                 self.pub_horizon, self.pub_processing, self.pub_latency,
                                 self.pub_diag]

    def _destroy_publishers(self) -> None:
        for pub in getattr(self, "_publishers_made", []):
            self.destroy_lifecycle_publisher(pub)
        self._publishers_made = []

    def _make_subscriptions(self) -> None:
        in_qos = (qos_profile_sensor_data if self.p.input_qos == "sensor_data"
                  else RELIABLE_INPUT_QOS)
        self._active.append(self.create_subscription(PointCloud2, "~/input/pointcloud",
                                                     self.on_cloud, in_qos))
        if self.p.odometry_source == "topic":
            odom_qos = QoSProfile(depth=50, reliability=in_qos.reliability,
                                  history=HistoryPolicy.KEEP_LAST)
            self._active.append(self.create_subscription(Odometry, "~/input/odometry",
                                                         self.on_odometry, odom_qos))
        if self.p.odometry_source == "tf" or self.p.extrinsic_source == "tf":
            self.tf = TransformSource(self, self._retry_pending, cache_s=TF_CACHE_S,
                                      max_extrapolation_s=self.p.odom_max_extrapolation_s)
            self.online.tf = self.tf
            self.stats.set_sources(tf_backend=self.tf.backend)
            self._active.append(self.tf)
        self._active.append(self.create_timer(self.p.diagnostics_period_s,
                                              self.publish_diagnostics))
        # Clouds waiting for a transform or odometry time out even when nothing else arrives.
        self._active.append(self.create_timer(PENDING_CHECK_S, self._retry_pending))

    # ------------------------------------------------------------------ callbacks
    def on_odometry(self, msg) -> None:
        stamp = stamp_to_ns(msg.header.stamp)
        try:
            T = transforms.odometry_to_matrix(msg)
        except (ValueError, ArithmeticError) as exc:
            self._count_skip(Skipped(SkipReason.NO_ODOMETRY, stamp, f"odometry skipped: {exc}"))
            return
        for problem in self.online.add_odometry(stamp, T, msg.header.frame_id):
            self._count_skip(problem)
        self._retry_pending()

    def on_cloud(self, msg) -> None:
        received = time.monotonic()
        self.stats.cloud_received()
        try:
            self._on_cloud(msg, received)
        finally:
            self.stats.cloud_callback_took((time.monotonic() - received) * 1e3)

    def _on_cloud(self, msg, received: float) -> None:
        stamp = stamp_to_ns(msg.header.stamp)
        refused = self.online.refuse_frame(stamp, msg.header.frame_id)
        if refused is not None:
            self._count_skip(refused)
            return
        extra = ("ring",) if any(f.name == "ring" for f in msg.fields) else ()
        try:
            points, fields = pointcloud2.read_points(msg, extra_fields=extra)
        except pointcloud2.PointCloudError as exc:
            self.stats.bad_input("malformed_cloud")
            self.get_logger().warning(f"malformed cloud at {stamp} ns skipped: {exc}",
                                      throttle_duration_sec=THROTTLE_S)
            return
        self._handle(self.online.add_cloud(stamp, points, fields, msg.header.frame_id, received))

    def _retry_pending(self) -> None:
        """
        Give waiting clouds their pose.

        Skip those whose transform or odometry did not come in time (online.OnlineFrames
        decides; counted here by kind).
        """
        if self.forecaster is not None:
            self._handle(self.online.poll())

    def _handle(self, results) -> None:
        for result in results:
            if isinstance(result, Skipped):
                self._count_skip(result)
                self.stats.waiting(result.message)
                continue
            if result.new_mount:
                self._note_mount(result.frame.frame_id, result.frame.T_base_sensor)
            self._buffer(result.frame, result.received_s)

    def _count_skip(self, skipped: Skipped) -> None:
        """
        Count it and warn, at most once per THROTTLE_S for each reason.

        (rclpy throttles per call site, and every reason passes through this one.)
        """
        self.stats.bad_input(skipped.reason.value)
        now = time.monotonic()
        if now - self._last_warned.get(skipped.reason, -THROTTLE_S) >= THROTTLE_S:
            self._last_warned[skipped.reason] = now
            self.get_logger().warning(skipped.message)

    def _note_mount(self, frame_id: str, T_base_lidar: np.ndarray) -> None:
        """
        Report a cloud frame's (new) mount in /diagnostics.

        Also say when it leaves no layer of the grid in a height band.
        """
        xyz = " ".join(f"{v:.4f}" for v in T_base_lidar[:3, 3])
        quat = " ".join(f"{v:.4f}" for v in matrix_to_quat(T_base_lidar[:3, :3]))
        self.stats.set_sources(**{f"mount_{frame_id}": f"xyz {xyz} quat_xyzw {quat}"})
        try:
            self._check_height_bands(float(T_base_lidar[2, 3]))
        except StartupError as exc:
            self.get_logger().error(f"cloud frame {frame_id!r}: {exc}")

    def _buffer(self, frame, received: float) -> None:
        outcome = self.forecaster.add_frame(frame)
        if outcome == "duplicate":
            self.stats.bad_input("duplicate_stamp")
            self.get_logger().warning(f"cloud with a repeated stamp {frame.stamp_ns} ns skipped",
                                      throttle_duration_sec=THROTTLE_S)
            return
        if outcome == "reset":
            self.stats.bad_input("stamp_backwards")
            self.get_logger().warning(
                f"cloud stamp {frame.stamp_ns} ns went backwards: history reset",
                throttle_duration_sec=THROTTLE_S)
            if self.tf is not None:
                self.tf.clear_dynamic()  # a replayed bag looped: its /tf starts over too
        self.stats.frame_buffered(self.forecaster.history_length, self.forecaster.resets)
        if self.forecaster.due(frame.stamp_ns):
            if self.mailbox.put((frame.stamp_ns, received)) is not None:
                self.stats.dropped_frame()

    # ------------------------------------------------------------------ inference
    def _worker_loop(self) -> None:
        # lazy: as torch (see _load_model)
        from ..online.forecaster import ForecastUnavailable

        mailbox, forecaster = self.mailbox, self.forecaster
        while not mailbox.closed:
            item = mailbox.take(timeout=0.5)
            if item is None:
                continue
            stamp, received = item
            listened = self.listened_outputs()
            if not listened:
                self.stats.outputs_unheard(["all"])
                self.stats.waiting("no subscriber to any forecast output")
                continue
            self._forecasting.set()
            try:
                fc = forecaster.forecast(stamp, render_future="future_points" in listened,
                                         visibility=bool(listened & {"bev", "horizon"}))
            except ForecastUnavailable as exc:
                self.stats.waiting(str(exc))
                self.get_logger().info(f"no forecast yet: {exc}", throttle_duration_sec=THROTTLE_S)
                continue
            except Exception as exc:  # never let one bad frame end the worker
                self.stats.bad_input("forecast_failed")
                self.get_logger().error(
                    f"forecast at {stamp} ns failed: {type(exc).__name__}: {exc}",
                    throttle_duration_sec=THROTTLE_S)
                continue
            finally:
                self._forecasting.clear()
            self.stats.outputs_unheard(set(FORECAST_OUTPUTS) - listened)
            self._report_mount(forecaster.mount, forecaster.road_fraction)
            self._report_orientation(forecaster.orientation)
            self._report_engine(forecaster.selection)
            while not mailbox.closed:  # wait while the previous forecast is still going out
                try:
                    self._outbox.put((fc, received, listened), timeout=0.5)
                    break
                except queue.Full:
                    continue

    def _publish_loop(self) -> None:
        """Publish each forecast the inference worker hands over, then run the self-check."""
        while True:
            item = self._outbox.get()
            if item is None:
                return
            fc, received, listened = item
            try:
                self.publish_forecast(fc, received, listened)
            except Exception as exc:
                if self.mailbox.closed:
                    continue  # deactivating or shutting down: the publishers may be gone
                self.stats.bad_input("forecast_failed")
                self.get_logger().error(f"publishing the forecast at {fc.stamp_ns} ns failed: "
                                        f"{exc}", throttle_duration_sec=THROTTLE_S)
            try:  # after publishing: the self-check's cost stays off the latency
                # and, while the next forecast computes or waits, it yields to it
                busy = self._forecasting.is_set() or self.mailbox.pending
                self.forecaster.run_self_check(busy=busy)
            except Exception as exc:  # a diagnostic must never stop the forecasts
                self.get_logger().error(f"self-check at {fc.stamp_ns} ns failed: {exc}",
                                        throttle_duration_sec=THROTTLE_S)

    def _report_mount(self, mount, road_fraction: float | None) -> None:
        """Put the grid's LiDAR height and its source in /diagnostics; log when it changes."""
        if mount is None:
            return
        self.stats.set_sources(sensor_height=f"{mount.height_m:.2f} m ({mount.source})",
                               sensor_height_tf=f"{mount.tf_height_m:.2f} m")
        if road_fraction is not None:
            self.stats.set_sources(road_fraction=f"{road_fraction:.3f}")
            if road_fraction < MIN_ROAD_FRACTION:
                self.get_logger().warning(
                    f"only {100 * road_fraction:.1f}% of the newest sweep's returns lie on the "
                    f"road inside the grid (LiDAR {mount.height_m:.2f} m above it, "
                    f"{mount.source}): the grid may miss the road; check the parameter "
                    "sensor_height", throttle_duration_sec=THROTTLE_S)
        if mount.source != self._mount_source:
            self._mount_source = mount.source
            if mount.source == "tf":  # one call site per severity (see _report_orientation)
                self.get_logger().info(mount.note)
            else:
                self.get_logger().warning(mount.note)

    def _report_orientation(self, orientation) -> None:
        """Put the level grid's up and heading in /diagnostics; warn when they change."""
        if orientation is None:
            return
        tilt = "n/a" if orientation.tilt_deg is None else f"{orientation.tilt_deg:.2f} deg"
        travel = ("n/a" if orientation.travel_offset_deg is None
                  else f"{orientation.travel_offset_deg:+.1f} deg")
        self.stats.set_sources(
            grid_up=orientation.up_source, odometry_tilt=tilt,
            grid_heading=orientation.heading_source,
            heading_offset=f"{np.degrees(orientation.heading_offset_rad):+.1f} deg",
            travel_vs_base_link=travel)
        sources = (orientation.up_source, orientation.heading_source)
        if sources != self._orientation_sources:
            self._orientation_sources = sources
            # One call site per severity: rclpy refuses a site that changes its severity.
            if orientation.warning:
                self.get_logger().warning(f"level grid: {orientation.note}")
            else:
                self.get_logger().info(f"level grid: {orientation.note}")

    def listened_outputs(self) -> set[str]:
        """
        Return the forecast outputs switched on (publish_*) that someone subscribes to now.

        Asked per forecast, so a subscriber that comes later turns its output on.
        """
        pubs = {"occupancy": [self.pub_occupancy], "bev": self.pub_bev,
                "horizon": [self.pub_horizon], "future_points": [self.pub_points]}
        return {name for name in FORECAST_OUTPUTS
                if getattr(self.p, f"publish_{name}")
                and any(pub.get_subscription_count() > 0 for pub in pubs[name])}

    def _z_masks(self, frame_id: str) -> tuple[np.ndarray, np.ndarray]:
        """(BEV, occupancy) height-band layer masks for a cloud frame's mount."""
        height = self.online.mount_height(frame_id)
        return (self._height_layers("bev_height_range", height),
                self._height_layers("occupancy_height_range", height))

    def publish_forecast(self, fc, received: float, listened: set[str]) -> None:
        """Build and publish the messages of the listened outputs only."""
        from . import outputs

        frame, grid = self.p.forecast_frame, self.config.grid
        bev_mask, occupancy_mask = self._z_masks(fc.frame_id)
        t = time.perf_counter()
        if "occupancy" in listened:
            msg, truncated = outputs.occupancy_cloud_msg(
                fc, grid, frame, self.p.occupancy_threshold,
                self.p.max_occupancy_points, occupancy_mask)
            if truncated:
                self.stats.occupancy_was_truncated()
            self.pub_occupancy.publish(msg)
        if "bev" in listened:
            # Grids only for the steps someone reads (a planner may take t_1 alone).
            steps = [k for k, pub in enumerate(self.pub_bev) if pub.get_subscription_count()]
            for k, msg in zip(steps, outputs.bev_msgs(fc, grid, frame, bev_mask, steps)):
                self.pub_bev[k].publish(msg)
        if "horizon" in listened:
            self.pub_horizon.publish(outputs.horizon_msg(fc, grid, frame, bev_mask,
                                                         self.p.horizon_discount))
        if "future_points" in listened:
            self.pub_points.publish(outputs.future_points_msg(fc, frame))
        fc.timings_ms["publish"] = _ms_since(t)
        processing_ms = (time.monotonic() - received) * 1e3
        # The node's clock: sim time under use_sim_time. Stamps of another clock (a bag
        # replayed without /clock) give no latency: none is published, /diagnostics says so.
        now_ns = self.get_clock().now().nanoseconds
        latency_ms = pipeline_latency_ms(now_ns, fc.stamp_ns)
        self.pub_processing.publish(Float64(data=processing_ms))
        if latency_ms is not None:
            self.pub_latency.publish(Float64(data=latency_ms))
        self.stats.forecast_published(latency_ms, processing_ms, fc.timings_ms,
                                      clock_offset_s=(now_ns - fc.stamp_ns) * 1e-9)

    def publish_diagnostics(self) -> None:
        snap = self.stats.snapshot()
        check = self.forecaster.self_check if self.forecaster is not None else None
        snap["self_check"] = check.summary() if check is not None else None
        snap["sim_time"] = bool(self.get_parameter("use_sim_time").value)
        self.pub_diag.publish(diagnostic_array(snap, self.thresholds,
                                               self.get_clock().now().to_msg(),
                                               self.get_fully_qualified_name()))

    def start(self) -> None:
        """autostart: configure and activate now; StartupError if configure fails."""
        self.trigger_configure()
        if self._state_machine.current_state[0] != StateMsg.PRIMARY_STATE_INACTIVE:
            raise StartupError(self.config_error or "configure failed (see the log)")
        self.trigger_activate()

    def destroy_node(self) -> None:
        self._stop_active()
        super().destroy_node()


# ---------------------------------------------------------------------- command line
def _usage_parser() -> argparse.ArgumentParser:
    lines = [f"  {s.name} (default {s.default!r}): {s.description}" for s in params_mod.PARAMETERS]
    return argparse.ArgumentParser(
        prog="forecaster",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="ROS 2 node: forecasts 4D occupancy, BEV grids and future LiDAR scans "
                    "from ~/input/pointcloud (sensor_msgs/PointCloud2) and ~/input/odometry "
                    "(nav_msgs/Odometry).",
        epilog="usage with ROS arguments:\n"
               "  forecaster --ros-args --params-file config/forecaster.param.yaml "
               "-p checkpoint:=models/cpu-1s.pt\n"
               "  -r ~/input/pointcloud:=/points -r ~/input/odometry:=/odom\n"
               "Without --params-file the installed (or source tree) config/"
               f"{params_mod.PARAMS_FILE_NAME} is loaded first.\n\nparameters:\n"
               + "\n".join(lines))


def with_default_params_file(argv: list[str]) -> list[str]:
    """
    Return argv with the default parameter file prepended unless one is given.

    ROS arguments that follow it, such as -p, still override it.
    """
    if "--params-file" in argv:
        return list(argv)
    default = params_mod.default_params_file()
    if default is None:
        return list(argv)
    return [argv[0], "--ros-args", "--params-file", str(default), "--", *argv[1:]]


def spin_until_shutdown(node: Node) -> None:
    """Spin ``node`` until Ctrl-C or its context's shutdown, however rclpy reports the end."""
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RCLError:
        # rclpy's SIGINT handler shuts the context down; an executor making its next wait
        # set at that moment fails on the invalid context ("failed to initialize wait
        # set: the given context is not valid") instead of raising
        # ExternalShutdownException (seen in a test run: exit code 1). The same shutdown.
        if rclpy.ok(context=node.context):
            raise


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    # The renderer's numba kernels and torch both run OpenMP teams on the worker thread;
    # passive waiting keeps idle ones off the cores. Before torch / numba load (lazily).
    runtime.configure()

    _usage_parser().parse_args(remove_ros_args(argv)[1:])  # --help exits 0 here
    transport = fastdds.use_large_message_profile()  # before the first participant
    rclpy.init(args=with_default_params_file(argv))
    node = None
    try:
        node = ForecasterNode()
        node.get_logger().info(f"Fast DDS profile: {transport}")
        if node.p.autostart:
            node.start()
        spin_until_shutdown(node)
    except StartupError as exc:
        print(f"forecaster: error: {exc}", file=sys.stderr, flush=True)
        return 1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass  # during start-up (the spin ends these itself)
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
