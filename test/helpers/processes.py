"""
Starting and stopping the processes under test, and reading what they leave.

Waits are bounded (never leaving one behind).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

from occ_forecast_ros.ros.session import process_usage, stop_process

TEST_DIR = Path(__file__).resolve().parents[1]
REPO = TEST_DIR.parent
_VENV_PYTHON = REPO / ".venv" / "bin" / "python"
PYTHON = str(_VENV_PYTHON) if _VENV_PYTHON.exists() else sys.executable


def with_test_path(env: dict[str, str]) -> dict[str, str]:
    """
    Return `env` with test/ first on PYTHONPATH.

    So that a process started with it imports the kit as `helpers` like the tests do.
    """
    paths = [str(TEST_DIR), *filter(None, env.get("PYTHONPATH", "").split(os.pathsep))]
    return {**env, "PYTHONPATH": os.pathsep.join(paths)}


def script_command(script: str, *args: str) -> list[str]:
    """
    Return the command line of test/helpers/<script>.py.

    Run it with a with_test_path environment.
    """
    return [PYTHON, "-m", f"helpers.{script}", *args]


def start(cmd: list[str], env: dict[str, str], log: Path) -> subprocess.Popen:
    """Start a process in its own process group, output to `log`."""
    with open(log, "w") as fh:
        return subprocess.Popen(cmd, env=env, stdout=fh, stderr=subprocess.STDOUT, cwd=REPO,
                                start_new_session=True)


def stop(proc: subprocess.Popen, timeout: float = 10.0) -> int | None:
    """SIGINT (clean rclpy shutdown), then SIGKILL after timeout; returns the exit code."""
    return stop_process(proc, timeout)


def wait_for_file(path: Path, proc: subprocess.Popen, timeout: float) -> bool:
    """Whether `path` appears within `timeout` seconds while `proc` runs."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if path.exists():
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.1)
    return False


def rss_mb(pid: int) -> float:
    """Resident memory of a running process in MB."""
    return process_usage(pid)[1]


def read_json(path: Path) -> dict:
    return json.loads(path.read_text())


def load_tool(name: str):
    """Import tools/<name>.py (a script, not a package module) as a module."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, REPO / "tools" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
