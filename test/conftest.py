"""Shared fixtures: the real dataset samples beside the checkout, and isolated DDS."""
from __future__ import annotations

from pathlib import Path

import pytest

# Loopback-only discovery and a random domain per call: one recipe for the package's
# session runner and the tests (which import it from here).
from occ_forecast_ros.ros.session import isolated_ros_env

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


@pytest.fixture
def ros_env() -> dict[str, str]:
    return isolated_ros_env()
