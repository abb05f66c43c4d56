"""The ROS graph of every run is its own: loopback discovery and a domain of its own."""
from __future__ import annotations

import os

from occ_forecast_ros.ros import session


def test_isolated_env_is_loopback_in_a_domain_below_the_ephemeral_ports():
    envs = [session.isolated_ros_env({}) for _ in range(300)]
    assert {e["ROS_AUTOMATIC_DISCOVERY_RANGE"] for e in envs} == {"LOCALHOST"}
    domains = {int(e["ROS_DOMAIN_ID"]) for e in envs}
    assert domains <= set(range(1, 102)), sorted(domains)
    worker = os.environ.get("PYTEST_XDIST_WORKER")
    if worker:  # make test: this worker's share only, so two workers never share a graph
        count = int(os.environ["PYTEST_XDIST_WORKER_COUNT"])
        assert {d % count for d in domains} == {int(worker.removeprefix("gw"))}
        assert len(domains) > 0.7 * 101 / count  # drawn over the whole share
    else:
        assert len(domains) > 70  # drawn over all 101
