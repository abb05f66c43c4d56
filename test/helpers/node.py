"""
The forecaster node under test.

Its command line with the tests' settings, replaying a bag into it, and when its
forecasts are all in.
"""
from __future__ import annotations

import subprocess
import time
from pathlib import Path

from occ_forecast_ros.ros.recorder import ForecastRecorder

from .bags import LIDAR_HEIGHT
from .processes import PYTHON, REPO, script_command, start, stop, wait_for_file

FORECASTER = [PYTHON, "-m", "occ_forecast_ros.ros.node"]
# On a loaded machine big clouds over UDP loopback can push a reliable odometry or TF
# sample out of the socket buffer; Fast DDS repairs it at its next heartbeat (up to 3 s).
# Tests that count every cloud let a cloud wait that long for its pose and mount.
PATIENT_WAITS = ("-p", "odom_wait_s:=5.0", "-p", "tf_timeout_s:=5.0")


def node_command(checkpoint: Path, *ros_args: str, params_file: str | None = None,
                 extrinsic: str = "parameters") -> list[str]:
    """
    Return the node's command line with these test settings.

    A params_file goes first so -p overrides it.
    extrinsic "parameters": the mount given as lidar_xyz for clouds in frame `lidar`
    (what helpers/node_publish.py sends, without TF); "tf": no mount parameters at all.
    """
    first = ["--params-file", params_file] if params_file else []
    mount = (["-p", "extrinsic_source:=parameters", "-p", "lidar_frame:=lidar",
              "-p", f"lidar_xyz:=[0.0, 0.0, {LIDAR_HEIGHT}]"] if extrinsic == "parameters"
             else ["-p", "extrinsic_source:=tf"])
    # backend torch: no engines to measure at start-up (test_node_e2e.py runs auto)
    return [*FORECASTER, "--ros-args", *first, "-p", f"checkpoint:={checkpoint}",
            "-p", "device:=cpu", "-p", "backend:=torch", *mount,
            "-r", "~/input/pointcloud:=/points", "-r", "~/input/odometry:=/odom", *ros_args]


def replay(env: dict[str, str], bag: Path, executor, timeout: float = 120.0) -> str:
    """
    Run `occ-forecast replay BAG` in its own process while this process spins `executor`.

    Returns its output (asserting it ended well).
    """
    proc = subprocess.Popen([PYTHON, "-m", "occ_forecast_ros.cli", "replay", str(bag),
                             "--wait-subscribers", "30"], env=env, cwd=REPO, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            start_new_session=True)
    end = time.monotonic() + timeout
    try:
        while proc.poll() is None and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
    finally:
        stop(proc)
    out = proc.stdout.read()
    assert proc.returncode == 0, out
    return out


def all_forecasts_in(recorder: ForecastRecorder, n_clouds: int) -> bool:
    """Every cloud buffered and every forecast the node counted received here."""
    rec = recorder.snapshot()
    if not rec.diagnostics:
        return False
    d = rec.diagnostics[-1]
    return (int(d["forecaster: buffer"]["frames_buffered"]) >= n_clouds
            and int(d["forecaster: input"]["forecasts"]) == len(rec.horizon) > 0)


def start_probe(env: dict[str, str], out: Path, log: Path, timeout_s: float,
                procs: list) -> subprocess.Popen:
    """
    Start the forecast probe (helpers.node_probe, 2 output steps, at least 5 forecasts).

    It is appended to ``procs`` (so the caller's cleanup stops it) and returned once it
    is subscribed; an assertion with its log fails the test when it never is.
    """
    probe = start(script_command("node_probe", "--out", str(out), "--n-output", "2",
                                 "--timeout", str(timeout_s), "--idle", "4",
                                 "--min-forecasts", "5"), env, log)
    procs.append(probe)
    assert wait_for_file(Path(str(out) + ".ready"), probe, 60), log.read_text()
    return probe
