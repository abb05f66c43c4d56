"""Shared fixtures: the real dataset samples beside the checkout, and isolated DDS."""
from __future__ import annotations

import os
import random
from pathlib import Path

import pytest

from helpers.processes import REPO
from occ_forecast_ros.ros import session

SHARED_DATA = REPO.parent / "shared" / "data"


def pytest_configure(config):
    """Under `pytest -n N` (make test), give each worker its own share of the ROS domains."""
    worker = os.environ.get("PYTEST_XDIST_WORKER")  # gw0, gw1, ...: set by pytest-xdist
    if worker:
        # Two tests that run at once on two workers then never share a DDS graph.
        index, count = int(worker.removeprefix("gw")), int(os.environ["PYTEST_XDIST_WORKER_COUNT"])
        mine = [d for d in range(1, 102) if d % count == index]
        session.random_domain_id = lambda: random.SystemRandom().choice(mine)


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """../shared/data: small pieces of KITTI, nuScenes, Argoverse 2 and LiDAR tables."""
    if not SHARED_DATA.is_dir():
        pytest.fail(f"real sample data not found at {SHARED_DATA}")
    return SHARED_DATA


@pytest.fixture(scope="session")
def kitti_dir(shared_data: Path) -> Path:
    return shared_data / "kitti_odometry_seq00"
