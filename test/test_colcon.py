"""
`colcon build` of the package in a fresh workspace, as a ROS 2 user would build it.

The workspace has no tf2_msgs (no ROS install here), so it also builds the package's own
interfaces/tf2_msgs (an ament_cmake interface package) beside it, as docs/workspace.md says.

ROS is not installed here: colcon-core + colcon-ros from the virtual env build the
ament_python package with setuptools, and the executables must land where
`ros2 run occ_forecast_ros <exe>` looks for them (<prefix>/lib/occ_forecast_ros/, the
prefix found through the ament resource index that install/setup.sh puts on
AMENT_PREFIX_PATH).
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
VENV_BIN = Path(sys.executable).parent
# What setup.py installs (data_files) plus the package itself.
PACKAGE_ITEMS = ("setup.py", "setup.cfg", "package.xml", "resource", "occ_forecast_ros", "config",
                 "launch", "models", "interfaces")


def _clean_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items()
           if k not in ("AMENT_PREFIX_PATH", "COLCON_PREFIX_PATH", "PYTHONPATH",
                        "CMAKE_PREFIX_PATH")}
    env["PATH"] = f"{VENV_BIN}{os.pathsep}{env.get('PATH', '')}"
    return env


def _sourced(ws: Path, command: str, env: dict[str, str]) -> subprocess.CompletedProcess:
    """Run command in bash after sourcing the workspace's install/setup.sh."""
    return subprocess.run(["bash", "-c", f". install/setup.sh && {command}"], cwd=ws, env=env,
                          capture_output=True, text=True, timeout=60)


@pytest.fixture(scope="module")
def workspace(tmp_path_factory) -> Path:
    ws = tmp_path_factory.mktemp("colcon_ws")
    pkg = ws / "src" / "occ_forecast_ros"
    pkg.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info")
    for item in PACKAGE_ITEMS:
        src = REPO / item
        if src.is_dir():
            shutil.copytree(src, pkg / item, ignore=ignore)
        elif src.exists():
            shutil.copy2(src, pkg / item)
    result = subprocess.run([str(VENV_BIN / "colcon"), "build", "--base-paths", "src",
                             "src/occ_forecast_ros/interfaces"], cwd=ws,
                            env=_clean_env(), capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, f"colcon build failed:\n{result.stdout}\n{result.stderr}"
    assert "Finished <<< tf2_msgs" in result.stdout
    assert "Finished <<< occ_forecast_ros" in result.stdout
    return ws


def test_executables_land_where_ros2_run_looks(workspace):
    lib = workspace / "install" / "occ_forecast_ros" / "lib" / "occ_forecast_ros"
    for exe in ("forecaster", "occ-forecast"):
        assert (lib / exe).is_file() and os.access(lib / exe, os.X_OK), (
            f"{exe} not installed in {lib}")
    share = workspace / "install" / "occ_forecast_ros" / "share"
    assert (share / "ament_index" / "resource_index" / "packages" / "occ_forecast_ros").is_file()
    assert (share / "occ_forecast_ros" / "package.xml").is_file()
    assert list((share / "occ_forecast_ros" / "config").glob("*.yaml"))
    assert (share / "occ_forecast_ros" / "config" / "fastdds_large_messages.xml").is_file()
    # each shipped checkpoint with its int8 network beside it, as the node looks for it
    for ckpt in (REPO / "models").glob("*.pt"):
        int8 = share / "occ_forecast_ros" / "models" / f"{ckpt.stem}.int8"
        assert (share / "occ_forecast_ros" / "models" / ckpt.name).is_file()
        assert {p.name for p in int8.iterdir()} == {"network.xml", "network.bin", "int8.json"}
    # ros2 run finds the package prefix through the ament index, exactly like this:
    env = _clean_env()
    found = _sourced(workspace, "python -c \"from ament_index_python.packages "
                                "import get_package_prefix; "
                                "print(get_package_prefix('occ_forecast_ros'))\"", env)
    assert found.returncode == 0, found.stderr
    assert Path(found.stdout.strip()) == workspace / "install" / "occ_forecast_ros"


def test_tf2_msgs_from_the_workspace_serializes(workspace):
    """The generated type support is the workspace's own (install/setup.sh puts it first)."""
    code = ("import tf2_msgs; "
            "from rclpy.serialization import deserialize_message, serialize_message; "
            "from tf2_msgs.msg import TFMessage; from geometry_msgs.msg import TransformStamped; "
            "m = TFMessage(transforms=[TransformStamped(child_frame_id='velodyne')]); "
            "print(tf2_msgs.__file__); "
            "print(deserialize_message(serialize_message(m), TFMessage)"
            ".transforms[0].child_frame_id)")
    result = _sourced(workspace, f'python -c "{code}"', _clean_env())
    assert result.returncode == 0, result.stderr
    where, child = result.stdout.split()
    assert where.startswith(str(workspace / "install" / "tf2_msgs")) and child == "velodyne"


def test_occ_forecast_runs_from_the_install_space(workspace):
    env = _clean_env()
    lib = "install/occ_forecast_ros/lib/occ_forecast_ros"
    result = _sourced(workspace, f"{lib}/occ-forecast --help", env)
    assert result.returncode == 0, result.stderr
    assert "usage: occ-forecast" in result.stdout and "info" in result.stdout
    # The installed copy, not the source tree, is what runs.
    where = _sourced(workspace,
                     "python -c 'import occ_forecast_ros; print(occ_forecast_ros.__file__)'", env)
    assert str(workspace / "install") in where.stdout, where.stdout + where.stderr
    info = _sourced(workspace, f"{lib}/occ-forecast info --help", env)
    assert info.returncode == 0 and "--cloud-topic" in info.stdout, info.stderr


def test_forecaster_runs_from_the_install_space(workspace):
    if not (REPO / "occ_forecast_ros" / "ros" / "node.py").exists():
        pytest.skip("occ_forecast_ros/ros/node.py (the forecaster entry point) "
                    "is not in the tree yet")
    result = _sourced(workspace,
                      "install/occ_forecast_ros/lib/occ_forecast_ros/forecaster --help",
                      _clean_env())
    assert result.returncode == 0, result.stdout + result.stderr
