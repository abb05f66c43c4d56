"""
One measured run of the forecaster node on a bag, over real DDS (demo and bench).

The node runs as its own process (`python -m occ_forecast_ros.ros.node`, the same code
as the `forecaster` executable), and so does the replay of the bag with restamped headers
(`occ-forecast replay --restamp`: stamps read as the wall clock, so arrival - stamp is
the true input-stamp-to-delivery latency), as a LiDAR driver would; this process
records every output, as a planner would. Discovery is kept
on the loopback interface in a random domain, so runs never see other ROS graphs.
"""
from __future__ import annotations

import json
import os
import random
import resource
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..io.bags import BagReader
from ..config import Config


def random_domain_id() -> int:
    """Return a random ROS domain id, 1-101: their DDS ports stay below the ephemeral ones."""
    return random.SystemRandom().randint(1, 101)


def isolated_ros_env(base: dict[str, str] | None = None) -> dict[str, str]:
    """
    Return an environment for ROS processes.

    It has loopback-only discovery and a random domain id (the tests use it too, through
    test/helpers/ros_env.py).
    """
    env = dict(os.environ if base is None else base)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_DOMAIN_ID"] = str(random_domain_id())
    env.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    env["PYTHONUNBUFFERED"] = "1"
    return env


@dataclass
class SessionResult:
    recording: object  # recorder.Recording
    stamp_offset_ns: int  # output stamp - this = bag header stamp
    diagnostics: dict  # the node's last /diagnostics, parsed
    rss_mb: list[float] = field(default_factory=list)  # node RSS, sampled every 0.5 s
    published: dict[str, int] = field(default_factory=dict)
    replay_wall_s: float = 0.0
    node_exit_code: int | None = None
    node_log: Path | None = None
    # CPU used per second while the bag played, by the node, the replay and the
    # subscriber, and the machine's busy share of all its cores (CpuUsage.figures; the
    # replay's over its play time): what they took from each other.
    cpu: dict[str, float] = field(default_factory=dict)


def process_usage(pid: int) -> tuple[int, float]:
    """
    Return (threads, resident MB) of a running process, from /proc/<pid>/status.

    OSError once the process is gone (an exited one not yet reaped has no VmRSS).
    """
    lines = Path(f"/proc/{pid}/status").read_text().splitlines()
    fields = dict(line.split(":", 1) for line in lines if ":" in line)
    if "VmRSS" not in fields:
        raise ProcessLookupError(f"process {pid} has exited")
    return int(fields["Threads"]), int(fields["VmRSS"].split()[0]) / 1024.0


def process_cpu_s(pid: int) -> float:
    """CPU seconds (user + system) a running process has used, from /proc/<pid>/stat."""
    stat = Path(f"/proc/{pid}/stat").read_text()
    fields = stat[stat.rindex(")") + 2:].split()  # after the command name, which may hold spaces
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def machine_cpu_s() -> tuple[float, float]:
    """(busy, total) CPU seconds of all cores since boot, from /proc/stat."""
    values = [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    idle = values[3] + values[4]  # idle + iowait
    total = sum(values[:8])  # guest time is already inside user and nice
    return (total - idle) / os.sysconf("SC_CLK_TCK"), total / os.sysconf("SC_CLK_TCK")


class CpuUsage:
    """CPU seconds of the node, this process (the subscriber) and the machine over a span."""

    def __init__(self, node_pid: int):
        self.node_pid = node_pid
        self._start, self._t0 = self._now(), time.monotonic()

    def _now(self) -> dict[str, float]:
        me = resource.getrusage(resource.RUSAGE_SELF)
        busy, total = machine_cpu_s()
        return {"node": process_cpu_s(self.node_pid), "subscriber": me.ru_utime + me.ru_stime,
                "busy": busy, "total": total}

    def figures(self) -> dict[str, float]:
        """
        Each process's CPU seconds per second of the span (1.0 = one core all the time).

        Also the machine's busy share of all its cores and the span itself.
        """
        end, wall_s = self._now(), time.monotonic() - self._t0
        d = {k: end[k] - self._start[k] for k in end}
        out = {f"{k}_cores": round(d[k] / wall_s, 3) for k in ("node", "subscriber")}
        out["machine_busy"] = round(d["busy"] / d["total"], 3) if d["total"] > 0 else 0.0
        out["cores"], out["span_s"] = os.cpu_count() or 0, round(wall_s, 2)
        return out


class _RssSampler(threading.Thread):
    def __init__(self, pid: int, period_s: float = 0.5):
        super().__init__(daemon=True)
        self.pid, self.period_s = pid, period_s
        self.samples: list[float] = []
        self.stop = threading.Event()

    def run(self) -> None:
        while not self.stop.is_set():
            try:
                self.samples.append(process_usage(self.pid)[1])
            except OSError:
                return  # the process is gone
            self.stop.wait(self.period_s)


def stop_process(proc: subprocess.Popen, timeout: float = 15.0) -> int | None:
    """SIGINT to the process group (clean rclpy shutdown), SIGKILL after timeout; the exit code."""
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGINT)
            return proc.wait(timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            return proc.wait(5)
        except ProcessLookupError:
            pass
    return proc.poll()


def run_session(bag: str | Path, checkpoint: str | Path, out_dir: str | Path, *, rate: float = 1.0,
                extra_params: dict[str, str] | None = None, keep_points: bool = True,
                ready_timeout_s: float = 240.0, idle_s: float = 3.0,
                outputs: tuple[str, ...] | None = None, log=print) -> SessionResult:
    """
    Start the node, replay `bag` into it at `rate`, record its outputs, stop the node.

    extra_params: more node parameters (name -> value as written after ':=').
    outputs: the outputs to subscribe to (recorder.OUTPUTS, the default: all); the node
    builds only what is subscribed.
    Raises RuntimeError (with the node's log tail) when the node does not come up.
    """
    # lazy: rclpy and torch load only for a run; isolated_ros_env, stop_process and
    # process_usage serve the tests and benches without them
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from ..learning.checkpoint import read_checkpoint
    from .lifecycle_client import LifecycleClient
    from .recorder import OUTPUTS, ForecastRecorder

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    config = Config.from_dict(read_checkpoint(checkpoint)["config"])
    reader = BagReader(bag)
    env = isolated_ros_env()
    os.environ.update({k: env[k] for k in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID",
                                           "RMW_IMPLEMENTATION")})
    # The mount comes from the bag's /tf_static, which the replay publishes (latched).
    params = {"checkpoint": str(Path(checkpoint).resolve()), **(extra_params or {})}
    cmd = [sys.executable, "-m", "occ_forecast_ros.ros.node", "--ros-args",
           *[a for k, v in params.items() for a in ("-p", f"{k}:={v}")],
           "-r", f"~/input/pointcloud:={reader.cloud_topic}",
           "-r", f"~/input/odometry:={reader.odom_topic}"]
    node_log = out_dir / "node.log"
    log(f"starting the forecaster node (log: {node_log})")
    with open(node_log, "w") as fh:
        proc = subprocess.Popen(cmd, env=env, stdout=fh, stderr=subprocess.STDOUT,
                                start_new_session=True)
    sampler = _RssSampler(proc.pid)
    sampler.start()
    context = rclpy.context.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("occ_forecast_session", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        recorder = ForecastRecorder(node, "/forecaster", config.horizon.n_output,
                                    keep_points=keep_points, outputs=outputs or OUTPUTS)
        lifecycle = LifecycleClient(node, executor)
        if not lifecycle.wait_for_state("active", ready_timeout_s,
                                        alive=lambda: proc.poll() is None):
            raise RuntimeError("the forecaster node did not become active:\n"
                               + node_log.read_text(errors="replace")[-3000:])
        log(f"replaying {bag} at {rate:g}x into the node")
        usage = None  # from the first forecast to the replay's end: the node at work
        replay_log, summary_path = out_dir / "replay.log", out_dir / "replay.json"
        with open(replay_log, "w") as fh:
            player = subprocess.Popen(
                [sys.executable, "-m", "occ_forecast_ros.cli", "replay", str(bag), "--rate",
                 f"{rate:g}", "--restamp", "--wait-subscribers", "30", "--summary",
                 str(summary_path)], env=env, stdout=fh, stderr=subprocess.STDOUT,
                start_new_session=True)
        try:
            while player.poll() is None:
                executor.spin_once(timeout_sec=0.05)
                if usage is None and recorder.last_output_monotonic is not None:
                    usage = CpuUsage(proc.pid)
        finally:
            stop_process(player)
        cpu = usage.figures() if usage is not None else {}
        summary = json.loads(summary_path.read_text()) if summary_path.is_file() else None
        if player.returncode != 0 or summary is None:
            raise RuntimeError(f"the replay of {bag} failed (exit {player.returncode}):\n"
                               + replay_log.read_text(errors="replace")[-3000:])
        if summary["subscribed"] is False:
            raise RuntimeError("the forecaster node did not subscribe to "
                               f"{reader.cloud_topic} within 30 s")
        replay_wall_s = float(summary["play_s"])
        if replay_wall_s > 0:
            cpu["replay_cores"] = round(float(summary["play_cpu_s"]) / replay_wall_s, 3)
        # Let the last forecasts and one more /diagnostics arrive.
        n_diag = len(recorder.rec.diagnostics)
        end = time.monotonic() + 30.0
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
            last = recorder.last_output_monotonic or 0.0
            if time.monotonic() - last > idle_s and len(recorder.rec.diagnostics) > n_diag:
                break
        rec = recorder.snapshot()
    finally:
        code = stop_process(proc)
        sampler.stop.set()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    diagnostics = rec.diagnostics[-1] if rec.diagnostics else {}
    return SessionResult(recording=rec, stamp_offset_ns=int(summary["stamp_offset_ns"]),
                         diagnostics=diagnostics, rss_mb=sampler.samples,
                         published=dict(summary["published"]), replay_wall_s=replay_wall_s,
                         node_exit_code=code, node_log=node_log, cpu=cpu)
