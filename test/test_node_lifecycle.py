"""
The forecaster as a managed node, driven through its lifecycle transitions.

A second process drives its transitions through the ~/change_state and ~/get_state
services (lifecycle_msgs), as a lifecycle manager does.
"""
from __future__ import annotations

from pathlib import Path

import pytest
import rclpy
from rclpy._rclpy_pybind11 import RCLError

from helpers.bags import write_street_bag
from helpers.checkpoints import make_checkpoint
from helpers.configs import node_config
from helpers.node import PATIENT_WAITS, all_forecasts_in, node_command, replay
from helpers.processes import start, stop
from helpers.ros_env import isolated_ros_env, ros_context, spin_until
from occ_forecast_ros.ros import node as node_mod
from occ_forecast_ros.ros.lifecycle_client import LifecycleClient
from occ_forecast_ros.ros.recorder import ForecastRecorder
from occ_forecast_ros.ros.session import process_usage

OCCUPANCY = "/forecaster/output/occupancy"


def test_lifecycle_round_trip_from_another_process(tmp_path: Path):
    config = node_config()
    ckpt = make_checkpoint(tmp_path / "tiny.pt", config)
    bag = tmp_path / "street"
    stamps = write_street_bag(bag, n_frames=10)
    env = isolated_ros_env()
    node_log = tmp_path / "node.log"
    node = start(node_command(ckpt, "-p", "autostart:=false", "-p", "input_qos:=reliable",
                              "-p", "occupancy_threshold:=0.1", *PATIENT_WAITS), env, node_log)
    states, usage = [], []
    try:
        with ros_context(env) as (client, executor):
            lc = LifecycleClient(client, executor)
            assert lc.wait_for_state("unconfigured", 60, alive=lambda: node.poll() is None), \
                node_log.read_text()

            def step(transition: str, expect: str) -> None:
                assert lc.change_state(transition), (transition, node_log.read_text())
                states.append(lc.get_state())
                assert states[-1] == expect, (transition, states)

            # Unconfigured: no model, no outputs, no inputs.
            assert client.count_publishers(OCCUPANCY) == 0
            assert client.count_subscribers("/points") == 0
            step("configure", "inactive")
            assert client.count_publishers(OCCUPANCY) == 1  # outputs exist, inputs not yet
            assert client.count_subscribers("/points") == 0
            step("activate", "active")
            assert spin_until(executor, lambda: client.count_subscribers("/points") == 1, 10)
            step("deactivate", "inactive")
            assert spin_until(executor, lambda: client.count_subscribers("/points") == 0, 10)
            step("activate", "active")
            # Active again after a deactivation: input and inference run afresh.
            recorder = ForecastRecorder(client, "/forecaster", config.horizon.n_output)
            replay(env, bag, executor)
            assert spin_until(executor, lambda: all_forecasts_in(recorder, len(stamps)), 60), \
                node_log.read_text()
            assert not lc.change_state("cleanup")  # only from inactive
            assert lc.get_state() == "active"
            step("deactivate", "inactive")
            step("cleanup", "unconfigured")
            assert spin_until(executor, lambda: client.count_publishers(OCCUPANCY) == 0, 10)
            # Configure / activate / deactivate / cleanup cycles leave no thread or memory behind.
            for _ in range(4):
                for transition, expect in (("configure", "inactive"), ("activate", "active"),
                                           ("deactivate", "inactive"), ("cleanup", "unconfigured")):
                    step(transition, expect)
                usage.append(process_usage(node.pid))
            step("shutdown", "finalized")
        assert node.poll() is None, node_log.read_text()  # finalized, still answering
    finally:
        code = stop(node)
    assert code == 0, node_log.read_text()
    assert len(recorder.snapshot().occupancy) >= 1
    threads = [t for t, _ in usage]
    rss = [m for _, m in usage]
    # The first cycle may start thread pools (torch, numba, DDS) for good; after it none
    # may be added, and memory must not grow cycle over cycle.
    assert threads[1:] == [threads[1]] * 3, threads
    assert rss[-1] - rss[1] < 20.0, rss


def test_configure_failure_is_reported_and_the_node_stays_up(tmp_path: Path):
    env = isolated_ros_env()
    node_log = tmp_path / "node.log"
    missing = tmp_path / "missing.pt"
    node = start(node_command(missing, "-p", "autostart:=false"), env, node_log)
    try:
        with ros_context(env) as (client, executor):
            lc = LifecycleClient(client, executor)
            assert lc.wait_for_state("unconfigured", 60, alive=lambda: node.poll() is None), \
                node_log.read_text()
            for _ in range(2):  # ErrorProcessing returns it to unconfigured: it may be retried
                assert not lc.change_state("configure")
                assert lc.get_state() == "unconfigured"
        assert node.poll() is None, node_log.read_text()
    finally:
        code = stop(node)
    log = node_log.read_text()
    assert code == 0, log
    assert log.count(f"configure failed: checkpoint {missing} does not exist") == 2, log


def test_ctrl_c_while_the_executor_makes_its_wait_set_is_a_clean_end(monkeypatch):
    """A shutdown of the context under a spin (rclpy's SIGINT handler): RCLError, not exit 1."""
    invalid = RCLError("failed to initialize wait set: the given context is not valid, "
                       "either rcl_init() was not called or rcl_shutdown() was called.")

    def spin_into(shut_down: bool):
        def spin(node):
            if shut_down:  # what the handler does, then the executor's next wait set
                rclpy.shutdown(context=node.context)
            raise invalid
        return spin

    for shut_down in (True, False):
        context = rclpy.context.Context()
        rclpy.init(context=context)
        node = rclpy.create_node("spin_until_shutdown_test", context=context)
        monkeypatch.setattr(node_mod.rclpy, "spin", spin_into(shut_down))
        try:
            if shut_down:
                node_mod.spin_until_shutdown(node)  # ends like ExternalShutdownException
            else:  # the context still valid: a real error, which the caller sees
                with pytest.raises(RCLError, match="failed to initialize wait set"):
                    node_mod.spin_until_shutdown(node)
        finally:
            node.destroy_node()
            rclpy.try_shutdown(context=context)
