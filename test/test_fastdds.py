"""
The forecaster's Fast DDS transport: a shared-memory segment that holds its large outputs.

The choice (ros/fastdds.py) for each kind of environment, and the node's own process:
its participant maps the profile's segment, unless the user chose a configuration.
"""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from helpers.checkpoints import make_checkpoint
from helpers.node import node_command
from helpers.processes import PYTHON, REPO, start, stop
from helpers.ros_env import isolated_ros_env, wait_until_active
from occ_forecast_ros.ros import fastdds

PROFILE = REPO / "config" / fastdds.PROFILE_FILE
SEGMENT = fastdds.segment_bytes(PROFILE)
ROOMY_SHM = 1 << 34
# The checks on this machine's processes need the room that choose_profile asks for.
needs_roomy_shm = pytest.mark.skipif(
    shutil.disk_usage(fastdds.SHM_DIRECTORY).free < 2 * SEGMENT,
    reason=f"{fastdds.SHM_DIRECTORY} has less than twice the profile's segment free")


def test_the_package_profile_sets_a_32_mb_segment():
    assert SEGMENT == 32 * 2**20


def test_a_plain_fast_dds_process_gets_the_package_profile(tmp_path: Path):
    for rmw in ({}, {"RMW_IMPLEMENTATION": "rmw_fastrtps_cpp"},
                {"RMW_IMPLEMENTATION": "rmw_fastrtps_dynamic_cpp"}):
        chosen, why = fastdds.choose_profile(rmw, tmp_path, PROFILE, ROOMY_SHM)
        assert chosen == str(PROFILE), why
        assert why == f"{PROFILE}: a 32 MB shared-memory segment"


@pytest.mark.parametrize("environ, named", [
    ({"RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp"}, "RMW_IMPLEMENTATION=rmw_cyclonedds_cpp"),
    ({"FASTRTPS_DEFAULT_PROFILES_FILE": "/etc/mine.xml"}, "FASTRTPS_DEFAULT_PROFILES_FILE="),
    ({"FASTDDS_DEFAULT_PROFILES_FILE": "/etc/mine.xml"}, "FASTDDS_DEFAULT_PROFILES_FILE="),
    ({"FASTDDS_BUILTIN_TRANSPORTS": "DEFAULT"}, "FASTDDS_BUILTIN_TRANSPORTS=DEFAULT"),
])
def test_a_configuration_of_the_user_s_own_stays(tmp_path: Path, environ, named):
    chosen, why = fastdds.choose_profile(environ, tmp_path, PROFILE, ROOMY_SHM)
    assert chosen is None
    assert named in why


def test_fast_dds_s_own_default_file_in_the_working_directory_stays(tmp_path: Path):
    (tmp_path / "DEFAULT_FASTRTPS_PROFILES.xml").write_text("<profiles/>")
    chosen, why = fastdds.choose_profile({}, tmp_path, PROFILE, ROOMY_SHM)
    assert chosen is None and "DEFAULT_FASTRTPS_PROFILES.xml" in why


def test_a_small_dev_shm_or_a_missing_profile_keeps_the_defaults(tmp_path: Path):
    """A container's 64 MB /dev/shm leaves too little room beside the other processes."""
    chosen, why = fastdds.choose_profile({}, tmp_path, PROFILE, 60 * 2**20)
    assert chosen is None and why.startswith("60 MB free in /dev/shm, less than twice the 32 MB")
    chosen, why = fastdds.choose_profile({}, tmp_path, PROFILE, None)
    assert chosen is None and why.startswith("no /dev/shm")
    chosen, why = fastdds.choose_profile({}, tmp_path, None, ROOMY_SHM)
    assert chosen is None and "fastdds_large_messages.xml was not found" in why


def test_a_profiles_file_without_shared_memory_is_named(tmp_path: Path):
    path = tmp_path / "udp_only.xml"
    path.write_text('<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">'
                    "<transport_descriptors><transport_descriptor><transport_id>u"
                    "</transport_id><type>UDPv4</type></transport_descriptor>"
                    "</transport_descriptors></profiles>")
    with pytest.raises(ValueError, match="udp_only.xml: no SHM transport descriptor"):
        fastdds.segment_bytes(path)


@needs_roomy_shm
def test_the_choice_is_set_in_the_environment_only_when_made():
    environ = {"ROS_DOMAIN_ID": "7"}
    why = fastdds.use_large_message_profile(environ)
    assert environ[fastdds.PROFILE_VARIABLE] == str(PROFILE), why
    assert fastdds.active_profile(environ) == str(PROFILE)
    mine = {"FASTDDS_BUILTIN_TRANSPORTS": "DEFAULT"}
    fastdds.use_large_message_profile(mine)
    assert mine == {"FASTDDS_BUILTIN_TRANSPORTS": "DEFAULT"}
    assert fastdds.active_profile(mine) == "none (Fast DDS's defaults)"
    assert fastdds.active_profile({"RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp"}) == \
        "none (rmw_cyclonedds_cpp)"


def shared_memory_segments(pid: int) -> dict[str, int]:
    """Bytes mapped per Fast DDS shared-memory file by a process (/proc/<pid>/maps)."""
    sizes: dict[str, int] = {}
    for line in Path(f"/proc/{pid}/maps").read_text().splitlines():
        parts = line.split()
        if len(parts) >= 6 and parts[5].startswith("/dev/shm/fastrtps_"):
            lo, hi = (int(x, 16) for x in parts[0].split("-"))
            sizes[parts[5]] = sizes.get(parts[5], 0) + hi - lo
    return sizes


@needs_roomy_shm
def test_the_node_maps_the_large_segment_unless_told_otherwise(tmp_path: Path):
    """Two forecaster processes: one as installed, one with FASTDDS_BUILTIN_TRANSPORTS set."""
    ckpt = make_checkpoint(tmp_path / "tiny.pt")
    envs = {"package": isolated_ros_env(), "user": isolated_ros_env()}
    for env in envs.values():
        for name in fastdds.USER_VARIABLES:
            env.pop(name, None)
    envs["user"]["FASTDDS_BUILTIN_TRANSPORTS"] = "DEFAULT"
    logs = {k: tmp_path / f"node_{k}.log" for k in envs}
    procs = {k: start(node_command(ckpt), env, logs[k]) for k, env in envs.items()}
    try:
        for k, proc in procs.items():
            assert wait_until_active(envs[k], proc, 120), logs[k].read_text()
        segments = {k: shared_memory_segments(p.pid) for k, p in procs.items()}
    finally:
        codes = [stop(p) for p in procs.values()]
    assert codes == [0, 0], [log.read_text()[-2000:] for log in logs.values()]
    assert max(segments["package"].values()) >= SEGMENT, segments
    assert max(segments["user"].values()) < SEGMENT // 8, segments
    assert (f"Fast DDS profile: {PROFILE}: a 32 MB shared-memory segment"
            in logs["package"].read_text())
    assert ("Fast DDS profile: FASTDDS_BUILTIN_TRANSPORTS=DEFAULT is set: that configuration "
            "stays" in logs["user"].read_text())


@needs_roomy_shm
def test_the_replay_publishes_with_the_large_segment(tmp_path: Path):
    """occ-forecast replay sets the profile for its own clouds and says so."""
    env = isolated_ros_env()
    for name in fastdds.USER_VARIABLES:
        env.pop(name, None)
    proc = subprocess.run([PYTHON, "-m", "occ_forecast_ros.cli", "replay",
                           str(REPO / "bags" / "sim_heldout.mcap"), "--rate", "50"],
                          capture_output=True, text=True, timeout=120, env=env, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert f"Fast DDS profile: {PROFILE}\n" in proc.stdout
