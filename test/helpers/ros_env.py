"""
The isolated ROS graph of a test.

The package's environment (loopback discovery, a random domain), and an rclpy node in
this process on that graph.
"""
from __future__ import annotations

import atexit
import os
import shutil
import subprocess
import tempfile
import time
from contextlib import contextmanager

import rclpy
from rclpy.executors import SingleThreadedExecutor

from occ_forecast_ros.ros import session
from occ_forecast_ros.ros.lifecycle_client import LifecycleClient

from .processes import with_test_path

_GRAPH_KEYS = ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID", "RMW_IMPLEMENTATION")


def isolated_ros_env() -> dict[str, str]:
    """
    Return the package's isolated ROS environment, with a ROS_HOME of its own.

    For the processes under test and the kit's own scripts (with_test_path). The empty
    ROS_HOME keeps a node's logs and saved int8 network (int8_cache_dir) out of the
    user's ~/.ros, and every node under test starts as on a fresh machine.
    """
    env = with_test_path(session.isolated_ros_env())
    env["ROS_HOME"] = tempfile.mkdtemp(prefix="occ_test_ros_home_")
    atexit.register(shutil.rmtree, env["ROS_HOME"], ignore_errors=True)
    return env


@contextmanager
def ros_context(env: dict[str, str], name: str = "test_client"):
    """
    Yield an rclpy node (and its executor) in this process on the ROS graph of `env`.

    That graph is the isolated domain of the processes under test.
    """
    saved = {k: os.environ.get(k) for k in _GRAPH_KEYS}
    os.environ.update({k: env[k] for k in _GRAPH_KEYS})
    context = rclpy.context.Context()
    rclpy.init(context=context)
    node = rclpy.create_node(name, context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        yield node, executor
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def spin_until(executor, done, timeout: float) -> bool:
    """Spin `executor` until done() or `timeout` seconds; whether done() holds."""
    end = time.monotonic() + timeout
    while time.monotonic() < end and not done():
        executor.spin_once(timeout_sec=0.05)
    return bool(done())


def wait_until_active(env: dict[str, str], proc: subprocess.Popen, timeout: float) -> bool:
    """Whether the node reaches the lifecycle state `active` (asked through ~/get_state)."""
    with ros_context(env, "wait_active") as (node, executor):
        return LifecycleClient(node, executor).wait_for_state(
            "active", timeout, alive=lambda: proc.poll() is None)
