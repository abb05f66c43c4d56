"""
The forecaster node's parameters: one table with defaults, descriptions and ranges.

The table (SECTIONS) is the single source of
* the declarations (rcl_interfaces ParameterDescriptor with FloatingPointRange /
  IntegerRange, read-only: values are read once at start-up),
* the `NodeParams` dataclass the node reads them into (generated below),
* config/forecaster.param.yaml and docs/parameters.md, written by
  ``python -m occ_forecast_ros.ros.params --write`` (test/test_params.py checks that both
  files equal what the table generates).
The choice lists come from occ_forecast_ros.choices, shared with the core and the CLI.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np

from ..io import transforms
from ..choices import (BACKENDS, DEPTH_ESTIMATES, DEVICES, EXTRINSIC_SOURCES, FREE_SPACE_MODES,
                       INPUT_QOS, MOTION_MODELS, ODOMETRY_SOURCES, PRECISIONS)

PACKAGE = "occ_forecast_ros"
DEFAULT_CHECKPOINT_NAME = "cpu-1s.pt"
PARAMS_FILE_NAME = "forecaster.param.yaml"
REGENERATE = "python -m occ_forecast_ros.ros.params --write"


@dataclasses.dataclass(frozen=True)
class ParamSpec:
    name: str
    default: Any
    description: str
    range: tuple[float, float] | None = None  # inclusive bounds for int / float
    choices: tuple[str, ...] | None = None
    # The value config/forecaster.param.yaml sets where it is not the declared default.
    file_value: Any = None

    @property
    def in_file(self) -> Any:
        return self.default if self.file_value is None else self.file_value


# The table, in sections (the parameter file and docs/parameters.md keep them).
SECTIONS: tuple[tuple[str, tuple[ParamSpec, ...]], ...] = (
    ("model", (
        ParamSpec("checkpoint", "",
                  "model checkpoint (.pt); empty = the shipped models/cpu-1s.pt (package share "
                  "directory, else the source tree)"),
        ParamSpec("device", "auto",
                  "torch device for the network and the renderer", choices=DEVICES),
        ParamSpec("num_threads", 2,
                  "CPU threads of the network (torch) and the renderer (numba); 0 = their "
                  "defaults (one per core). 2 measured best"
                  " on a 2-core CPU (BENCHMARKS.md \"Node\"); 1 leaves a core to other processes "
                  "on a shared CPU", range=(0, 256)),
        ParamSpec("backend", "auto",
                  "the network's inference engine on the CPU: torch, openvino, onnxruntime; auto "
                  "= the fastest candidate measured at start-up (a few timed passes each; "
                  "/diagnostics \"forecaster: latency\" engine, engine_reason); on a GPU torch",
                  choices=BACKENDS),
        ParamSpec("precision", "auto",
                  "network arithmetic (density handed on in float32): fp32; bf16 (a candidate of"
                  " auto only where the CPU/GPU computes it natively: AVX512-BF16/AMX, recent "
                  "GPUs); int8 (openvino, NNCF-calibrated on calibration_bag, within 1 % of fp32's "
                  "L1: BENCHMARKS.md \"Inference engines\"; a candidate of auto with a "
                  "calibration_bag, the int8 network beside the checkpoint (occ-forecast "
                  "quantize; the shipped checkpoints have one) or one saved by live_int8); "
                  "auto = the fastest of those measured",
                  choices=PRECISIONS),
        ParamSpec("calibration_bag", "",
                  "precision int8: a bag (or folder of bags) of the sensor's drives whose first "
                  "samples calibrate the int8 network (NNCF; 8 samples, seconds at start-up); "
                  "empty = none (int8 then needs a saved network; auto: see live_int8)"),
        ParamSpec("live_int8", True,
                  "precision auto without a calibration_bag or a saved int8 network, on a CPU "
                  "OpenVINO runs int8 on: "
                  "calibrate int8 on the first 8 sweeps' own input grids in the background "
                  "(about 5 s on 2 cores, forecasting goes on), time it against the running "
                  "engine in the node and keep the faster (/diagnostics engine, engine_reason)"),
        ParamSpec("int8_cache_dir", "",
                  "live_int8 saves the int8 network it calibrated here, one entry per network "
                  "and OpenVINO/NNCF version, and the next start times it with the other "
                  "engines instead of calibrating again; empty = "
                  "$ROS_HOME/occ_forecast_ros/int8 (~/.ros/...), none = keep nothing"),
    )),
    ("life cycle", (
        ParamSpec("autostart", True,
                  "configure and activate at start-up (a lifecycle manager is not needed); false ="
                  " stay unconfigured until a manager calls change_state"),
    )),
    ("frames, pose and the LiDAR mount", (
        ParamSpec("forecast_frame", "odom",
                  "frame of every output (the odometry frame the poses are in)"),
        ParamSpec("base_frame", "base_link",
                  "the odometry child frame (the vehicle): poses are forecast_frame -> base_frame,"
                  " the LiDAR mount base_frame -> the cloud's frame_id"),
        ParamSpec("odometry_source", "topic",
                  "where the pose comes from: topic = ~/input/odometry (nav_msgs/Odometry); tf = "
                  "/tf forecast_frame -> base_frame, interpolated at the cloud stamp",
                  choices=ODOMETRY_SOURCES),
        ParamSpec("extrinsic_source", "tf",
                  "where the LiDAR mount comes from: tf = the chain base_frame -> cloud frame_id "
                  "from /tf_static (and /tf), looked up per cloud; parameters = lidar_xyz and "
                  "lidar_rotation (an explicit override)", choices=EXTRINSIC_SOURCES),
        ParamSpec("tf_timeout_s", 0.2,
                  "how long a cloud waits for a transform it needs before it is skipped (counted "
                  "as transform_missing)", range=(0.0, 10.0)),
        ParamSpec("lidar_frame", "",
                  "frame_id the input clouds must carry; empty = accept any frame_id (with "
                  "extrinsic_source tf each frame's own chain is looked up)"),
        ParamSpec("lidar_xyz", [0.0, 0.0, 0.0],
                  "extrinsic_source parameters: T_base_lidar translation x, y, z (m); the "
                  "parameter file's value is the simulated car of bags/*.mcap",
                  file_value=[1.0, 0.0, 1.85]),
        ParamSpec("sensor_height", 0.0,
                  "the LiDAR's height above the road (m), which the CPU presets' level_base grid"
                  " counts z from; 0 = the mount rule: base_link's plane where the mount puts it "
                  "within 0.2 m of the road estimated from the sweeps, else that estimate "
                  "(/diagnostics \"forecaster: input\" sensor_height)", range=(0.0, 10.0)),
        ParamSpec("lidar_rotation", [0.0, 0.0, 0.0],
                  "extrinsic_source parameters: T_base_lidar rotation: 3 values = roll, pitch, yaw"
                  " (rad, fixed axes as in URDF), 4 values = quaternion x, y, z, w"),
    )),
    ("input", (
        ParamSpec("input_qos", "sensor_data",
                  "QoS of ~/input/pointcloud: sensor_data (best effort, depth 5) or reliable "
                  "(depth 5)", choices=INPUT_QOS),
        ParamSpec("odom_max_extrapolation_s", 0.1,
                  "how far past the newest odometry a cloud stamp may be extrapolated",
                  range=(0.0, 5.0)),
        ParamSpec("odom_wait_s", 0.2,
                  "how long a cloud newer than the newest odometry (or before the first) waits for"
                  " it before it is skipped", range=(0.0, 5.0)),
        ParamSpec("odom_max_age_s", 30.0,
                  "odometry kept for interpolation (s)", range=(0.1, 3600.0)),
        ParamSpec("max_history_frames", 32,
                  "hard cap on the history buffer length", range=(1, 1000)),
    )),
    ("forecasting", (
        ParamSpec("forecast_period_s", 0.0,
                  "cadence: at most one forecast per this much input time; 0 = every cloud",
                  range=(0.0, 60.0)),
        ParamSpec("motion_model", "constant_velocity",
                  "future sensor poses: constant_velocity (from the last two poses) or stationary",
                  choices=MOTION_MODELS),
        ParamSpec("sensor", "",
                  "ray pattern of ~/output/future_points: empty = the pattern of the first "
                  "scan in the cloud's frame (again when the frame or the history changes), or a "
                  "LiDAR model name (hdl32e, hdl64e, vlp16, vlp32c, os1-64, ...)"),
        ParamSpec("max_rays", 20000,
                  "cap on rendered rays per future step (the pattern is thinned evenly); 0 = every"
                  " ray of the sensor model", range=(0, 10_000_000)),
        ParamSpec("depth_estimate", "median",
                  "a rendered ray's depth: median = where its transmittance reaches 1/2 (least "
                  "expected L1 error, no points in open space from a split distribution); "
                  "expected = the expectation, the paper's", choices=DEPTH_ESTIMATES),
        ParamSpec("free_space", "carve",
                  "forecast density where the newest sweep saw empty space: carve = zeroed at "
                  "every future time, before every output reads it; keep = the network's as it "
                  "is", choices=FREE_SPACE_MODES),
        ParamSpec("past_returns", False,
                  "rendered future scans (~/output/future_points): the range of the past "
                  "returns where the 4 nearest in angle to a ray lie on one surface, the "
                  "rendered depth elsewhere (evaluate's 'model + past returns'); the grids "
                  "are the network's either way"),
        ParamSpec("self_check_rays", 1024,
                  "online self-check: rays of each arriving sweep through the forecast made for "
                  "its time, beside the paper's ray tracing on the same rays (/diagnostics "
                  "\"forecaster: self-check\"); 0 = off", range=(0, 1_000_000)),
    )),
    ("outputs", (
        ParamSpec("occupancy_threshold", 0.5,
                  "~/output/occupancy keeps voxels with probability above this", range=(0.0, 1.0)),
        ParamSpec("bev_height_range", [0.3, 3.0],
                  "~/output/bev/t_<k> cell = max probability of the column's voxels whose centre "
                  "is this high above the base frame (m; min, max; a level lidar at its mount's "
                  "height above it); [-100.0, 100.0] = the whole grid column"),
        ParamSpec("occupancy_height_range", [0.3, 3.0],
                  "~/output/occupancy keeps only voxels whose centre is this high above the base "
                  "frame (m; min, max; as bev_height_range): the obstacle band a planner needs, "
                  "without the ground layer that otherwise fills the cloud; [-100.0, 100.0] = "
                  "every layer"),
        ParamSpec("horizon_discount", 1.0,
                  "~/output/bev/horizon cell = max over future steps k (1 = the first) of the BEV "
                  "probability times horizon_discount ** (k - 1); 1 = every step in full",
                  range=(0.0, 1.0)),
        ParamSpec("max_occupancy_points", 200000,
                  "cap on ~/output/occupancy points (the most probable are kept)",
                  range=(1, 50_000_000)),
        ParamSpec("publish_occupancy", True,
                  "publish ~/output/occupancy"),
        ParamSpec("publish_bev", True,
                  "publish ~/output/bev/t_<k>"),
        ParamSpec("publish_horizon", True,
                  "publish ~/output/bev/horizon"),
        ParamSpec("publish_future_points", True,
                  "publish ~/output/future_points"),
    )),
    ("diagnostics", (
        ParamSpec("diagnostics_period_s", 1.0,
                  "period of /diagnostics", range=(0.05, 60.0)),
        ParamSpec("latency_warn_ms", 300.0,
                  "diagnostics WARN when p95 pipeline latency is above", range=(0.0, 1000000.0)),
        ParamSpec("latency_error_ms", 1000.0,
                  "diagnostics ERROR when p95 pipeline latency is above", range=(0.0, 1000000.0)),
        ParamSpec("drop_warn_ratio", 0.5,
                  "diagnostics WARN when the share of clouds skipped by inference over the last "
                  "window is above", range=(0.0, 1.0)),
        ParamSpec("drop_error_ratio", 0.95,
                  "diagnostics ERROR when that share is above", range=(0.0, 1.0)),
        ParamSpec("stale_input_s", 2.0,
                  "diagnostics ERROR when no cloud arrived for this long (after the first)",
                  range=(0.0, 3600.0)),
    )),
)
PARAMETERS: tuple[ParamSpec, ...] = tuple(spec for _, specs in SECTIONS for spec in specs)


def _python_type(default: Any) -> type:
    return tuple[float, ...] if isinstance(default, list) else type(default)


# The parameter values the node runs with, one field per table row (see PARAMETERS).
NodeParams = dataclasses.make_dataclass(
    "NodeParams", [(spec.name, _python_type(spec.default)) for spec in PARAMETERS],
    frozen=True, namespace={"__module__": __name__,
                            "__doc__": "The parameter values the node runs with."})


def check_values(values: dict[str, Any]) -> NodeParams:
    """Check choices, vector lengths and ranges; ValueError names the parameter."""
    for spec in PARAMETERS:
        v = values[spec.name]
        if spec.choices is not None and v not in spec.choices:
            raise ValueError(f"parameter {spec.name} = {v!r} is not one of "
                             f"{', '.join(spec.choices)}")
        if spec.range is not None and not spec.range[0] <= v <= spec.range[1]:
            raise ValueError(f"parameter {spec.name} = {v!r} is out of range "
                             f"[{spec.range[0]:g}, {spec.range[1]:g}]")
    for name in ("bev_height_range", "occupancy_height_range"):
        band = values[name]
        if len(band) != 2 or not band[0] < band[1]:
            raise ValueError(f"parameter {name} = {list(band)} must be [min, max] with min < max")
    if len(values["lidar_xyz"]) != 3:
        raise ValueError(f"parameter lidar_xyz = {list(values['lidar_xyz'])} must have 3 elements")
    rot = values["lidar_rotation"]
    if len(rot) not in (3, 4):
        raise ValueError(f"parameter lidar_rotation = {list(rot)} must have 3 (roll, pitch, yaw) "
                         "or 4 (quaternion x, y, z, w) elements")
    if len(rot) == 4 and sum(c * c for c in rot) < 1e-12:
        raise ValueError(f"parameter lidar_rotation = {list(rot)} is not a rotation (zero norm)")
    if not values["base_frame"] or values["base_frame"] == values["forecast_frame"]:
        raise ValueError(f"parameter base_frame = {values['base_frame']!r} must name the vehicle "
                         f"frame, not be empty or forecast_frame")
    if values["latency_error_ms"] < values["latency_warn_ms"]:
        raise ValueError("parameter latency_error_ms is below latency_warn_ms")
    if values["drop_error_ratio"] < values["drop_warn_ratio"]:
        raise ValueError("parameter drop_error_ratio is below drop_warn_ratio")
    conv = {k: (tuple(float(c) for c in v) if isinstance(v, (list, tuple)) else v)
            for k, v in values.items()}
    return NodeParams(**conv)


def lidar_extrinsic(p: NodeParams):
    """Return T_base_lidar (4, 4) from lidar_xyz and lidar_rotation (rpy or quaternion)."""
    if len(p.lidar_rotation) == 4:
        q = np.asarray(p.lidar_rotation, dtype=np.float64)
        R = transforms.quat_to_matrix(q / np.linalg.norm(q))
    else:
        R = rpy_to_matrix(*p.lidar_rotation)
    return transforms.make_transform(R, np.asarray(p.lidar_xyz, dtype=np.float64))


def rpy_to_matrix(roll: float, pitch: float, yaw: float):
    """R = Rz(yaw) Ry(pitch) Rx(roll), the URDF / tf2 convention for fixed-axis rpy."""
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def source_root() -> Path:
    """Return the source checkout (parent of the package directory)."""
    return Path(__file__).resolve().parents[2]


def share_dir() -> Path | None:
    """Return the installed share/occ_forecast_ros directory, when the package is installed."""
    try:  # ament_index_python exists only where ROS 2 is installed
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
    except ImportError:
        return None
    try:
        return Path(get_package_share_directory(PACKAGE))
    except (PackageNotFoundError, ValueError, LookupError,
            OSError):  # OSError: no AMENT_PREFIX_PATH
        return None


def installed_file(relative: str) -> Path | None:
    """Return a file of the package (path under share/), installed, else in the source tree."""
    roots = [r for r in (share_dir(), source_root()) if r is not None]
    for root in roots:
        if (root / relative).is_file():
            return root / relative
    return None


def default_params_file() -> Path | None:
    """config/forecaster.param.yaml from the share directory, else the source tree."""
    return installed_file(f"config/{PARAMS_FILE_NAME}")


def default_checkpoint() -> Path:
    """models/cpu-1s.pt from the share directory, else the source tree (may not exist)."""
    found = installed_file(f"models/{DEFAULT_CHECKPOINT_NAME}")
    return found if found is not None else source_root() / "models" / DEFAULT_CHECKPOINT_NAME


def int8_cache_dir(value: str) -> str | None:
    """Parameter int8_cache_dir as a folder: "" = the default under ROS_HOME, none = None."""
    if value.strip().lower() == "none":
        return None
    if not value:
        from ..core.int8_cache import default_directory  # imports openvino's wrapper lazily

        return str(default_directory())
    return value


# ---------------------------------------------------------------------- generated files
def ros_type(default: Any) -> str:
    if isinstance(default, bool):
        return "bool"
    if isinstance(default, list):
        return "double[]"
    return {int: "int", float: "double", str: "string"}[type(default)]


def yaml_value(value: Any) -> str:
    """Return a value as the parameter file writes it (YAML reads it back with the same type)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return "[" + ", ".join(yaml_value(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, int):
        return str(value)
    return value if value and value.replace("_", "").isalnum() else json.dumps(value)


def _limits(spec: ParamSpec) -> str:
    if spec.choices:
        return ", ".join(spec.choices)
    if spec.range is not None:
        return f"[{spec.range[0]:g}, {spec.range[1]:g}]"
    return ""


def param_file_text() -> str:
    """config/forecaster.param.yaml: every parameter with its description as a comment."""
    out = ["# Parameters of the `forecaster` node, generated from occ_forecast_ros/ros/params.py",
           f"# by `{REGENERATE}` (docs/parameters.md is the same table). Load with",
           "#   forecaster --ros-args --params-file config/forecaster.param.yaml",
           "# (the node loads the installed copy of this file by itself when none is given).",
           "/**:", "  ros__parameters:"]
    for title, specs in SECTIONS:
        out.append(f"    # ---- {title}")
        for spec in specs:
            limits = _limits(spec)
            text = spec.description + (f" ({'one of ' if spec.choices else 'range '}{limits})"
                                       if limits else "")
            out += textwrap.wrap(text, 94, initial_indent="    # ", subsequent_indent="    #   ")
            out.append(f"    {spec.name}: {yaml_value(spec.in_file)}")
    return "\n".join(out) + "\n"


def parameters_page() -> str:
    """docs/parameters.md: the table as Markdown."""
    out = [f"<!-- Generated from occ_forecast_ros/ros/params.py by `{REGENERATE}`; "
           "do not edit. -->",
           "# Parameters of the `forecaster` node", "",
           "Declared read-only with descriptions and ranges (`ros2 param describe /forecaster "
           "<name>`), set in `config/forecaster.param.yaml` (`/**: ros__parameters:`), which "
           "the node loads by itself when no `--params-file` is given. The default column is "
           "that file's value."]
    for title, specs in SECTIONS:
        out += ["", f"## {title[0].upper()}{title[1:]}", "",
                "| parameter | type | default (param file) | range / choices | meaning |",
                "|---|---|---|---|---|"]
        for spec in specs:
            out.append(f"| `{spec.name}` | {ros_type(spec.default)} | `{yaml_value(spec.in_file)}` "
                       f"| {_limits(spec)} | {spec.description} |")
    return "\n".join(out) + "\n"


GENERATED_FILES = {"config/forecaster.param.yaml": param_file_text,
                   "docs/parameters.md": parameters_page}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m occ_forecast_ros.ros.params",
                                 description="write or check the files generated from the "
                                             "parameter table")
    ap.add_argument("--write", action="store_true", help="rewrite them in the source tree")
    args = ap.parse_args(argv)
    stale = []
    for relative, generate in GENERATED_FILES.items():
        path = source_root() / relative
        text = generate()
        if args.write:
            path.write_text(text)
            print(f"wrote {path}")
        elif not path.is_file() or path.read_text() != text:
            stale.append(relative)
    for relative in stale:
        print(f"{relative} is out of date: run {REGENERATE}", file=sys.stderr)
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
