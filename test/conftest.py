"""Shared fixtures: the real dataset samples beside the checkout, and isolated DDS."""
from __future__ import annotations

import os
import random
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = REPO.parent / "shared" / "data"


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """../shared/data: small pieces of KITTI, nuScenes, Argoverse 2 and LiDAR tables."""
    if not SHARED_DATA.is_dir():
        pytest.fail(f"real sample data not found at {SHARED_DATA}")
    return SHARED_DATA


@pytest.fixture(scope="session")
def kitti_dir(shared_data: Path) -> Path:
    return shared_data / "kitti_odometry_seq00"


def isolated_ros_env() -> dict[str, str]:
    """Environment for a ROS process: loopback-only discovery, a random domain per call."""
    env = dict(os.environ)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_DOMAIN_ID"] = str(random.SystemRandom().randint(1, 101))
    env.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    env["PYTHONUNBUFFERED"] = "1"
    return env


@pytest.fixture
def ros_env() -> dict[str, str]:
    return isolated_ros_env()
