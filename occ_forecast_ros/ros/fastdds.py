"""
A Fast DDS shared-memory segment large enough for the forecaster's outputs.

Fast DDS gives each participant a 512 KB shared-memory segment by default. A forecast's
occupancy cloud is 2-4 MB, so without a larger segment it reaches the subscribers on the
same machine in UDP fragments over the loopback. A writer's samples sit in its own
participant's segment (a reader gets a reference to them), so the publishing process's
segment alone decides. The forecaster and `occ-forecast replay` (a real LiDAR's clouds are
1-3 MB) therefore point Fast DDS at config/fastdds_large_messages.xml, a 32 MB segment,
before rclpy starts. They do not when the process has a Fast DDS configuration of its own,
runs another RMW, or /dev/shm has too little room (choose_profile).
Measured in BENCHMARKS.md, "Node".
"""
from __future__ import annotations

import os
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

from .params import installed_file

PROFILE_FILE = "fastdds_large_messages.xml"
# Fast DDS 2.x (Jazzy's) reads this one; FASTDDS_DEFAULT_PROFILES_FILE is Fast DDS 3's.
PROFILE_VARIABLE = "FASTRTPS_DEFAULT_PROFILES_FILE"
# A configuration the user chose: a profiles file, or Fast DDS's builtin transports
# (FASTDDS_BUILTIN_TRANSPORTS=DEFAULT keeps Fast DDS's own defaults).
USER_VARIABLES = (PROFILE_VARIABLE, "FASTDDS_DEFAULT_PROFILES_FILE",
                  "FASTDDS_BUILTIN_TRANSPORTS")
# Profiles files that Fast DDS loads from the working directory by itself.
WORKING_DIRECTORY_FILES = ("DEFAULT_FASTRTPS_PROFILES.xml", "DEFAULT_FASTDDS_PROFILES.xml")
FAST_DDS_RMWS = ("rmw_fastrtps_cpp", "rmw_fastrtps_dynamic_cpp")  # Jazzy's default first
SHM_DIRECTORY = "/dev/shm"
_NS = {"f": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}


def _rmw(environ) -> str:
    return environ.get("RMW_IMPLEMENTATION") or FAST_DDS_RMWS[0]


def _working_directory_file(cwd: Path) -> Path | None:
    return next((cwd / n for n in WORKING_DIRECTORY_FILES if (cwd / n).is_file()), None)


def segment_bytes(profile: str | Path) -> int:
    """Return the shared-memory segment size that a Fast DDS profiles file sets."""
    root = ET.parse(profile).getroot()
    for descriptor in root.iterfind("f:transport_descriptors/f:transport_descriptor", _NS):
        if descriptor.findtext("f:type", namespaces=_NS) == "SHM":
            return int(descriptor.findtext("f:segment_size", namespaces=_NS))
    raise ValueError(f"{profile}: no SHM transport descriptor")


def choose_profile(environ: dict[str, str], cwd: Path, profile: Path | None,
                   shm_free_bytes: int | None) -> tuple[str | None, str]:
    """
    Return (the profiles file to set, or None; why) for a process about to start rclpy.

    profile: the package's profiles file (None: not found). shm_free_bytes: the room left
    in /dev/shm (None: no such folder); the segment must fit twice, to leave the other
    processes' segments room.
    """
    if _rmw(environ) not in FAST_DDS_RMWS:
        return None, f"RMW_IMPLEMENTATION={_rmw(environ)} is not Fast DDS"
    for name in USER_VARIABLES:
        if name in environ:
            return None, f"{name}={environ[name]} is set: that configuration stays"
    found = _working_directory_file(cwd)
    if found is not None:
        return None, f"{found} is Fast DDS's own default profiles file: it stays"
    if profile is None:
        return None, f"{PROFILE_FILE} was not found (share/occ_forecast_ros/config)"
    size = segment_bytes(profile)
    if shm_free_bytes is None or shm_free_bytes < 2 * size:
        free = "no" if shm_free_bytes is None else f"{shm_free_bytes / 2**20:.0f} MB free in"
        return None, (f"{free} {SHM_DIRECTORY}, less than twice the {size / 2**20:.0f} MB "
                      f"segment of {profile}: Fast DDS's defaults stay")
    return str(profile), f"{profile}: a {size / 2**20:.0f} MB shared-memory segment"


def default_fastdds_profile() -> Path | None:
    """config/fastdds_large_messages.xml from the share directory, else the source tree."""
    return installed_file(f"config/{PROFILE_FILE}")


def use_large_message_profile(environ=None) -> str:
    """
    Set the package's profiles file for Fast DDS when choose_profile says so; return why.

    Call it before rclpy.init: Fast DDS reads the variable once, at its first participant.
    """
    environ = os.environ if environ is None else environ
    try:
        free = shutil.disk_usage(SHM_DIRECTORY).free
    except OSError:
        free = None
    chosen, why = choose_profile(environ, Path.cwd(), default_fastdds_profile(), free)
    if chosen is not None:
        environ[PROFILE_VARIABLE] = chosen
    return why


def active_profile(environ=None) -> str:
    """Return the Fast DDS profiles file that this process's participants load."""
    environ = os.environ if environ is None else environ
    if _rmw(environ) not in FAST_DDS_RMWS:
        return f"none ({_rmw(environ)})"
    for name in USER_VARIABLES[:2]:
        if environ.get(name):
            return environ[name]
    found = _working_directory_file(Path.cwd())
    return str(found) if found is not None else "none (Fast DDS's defaults)"
