"""
The parameter table is the one source of NodeParams, the parameter file and the docs.

Those three are NodeParams, the parameter file and docs/parameters.md; the choice lists
come from one module.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import yaml

from occ_forecast_ros import choices
from occ_forecast_ros.ros import params as params_mod

REPO = Path(__file__).resolve().parents[1]


def test_param_file_and_docs_page_are_what_the_table_generates():
    for relative, generate in params_mod.GENERATED_FILES.items():
        assert (REPO / relative).read_text() == generate(), \
            f"{relative} is out of date: run {params_mod.REGENERATE}"


def test_dataclass_fields_are_the_table_rows():
    fields = dataclasses.fields(params_mod.NodeParams)
    assert [f.name for f in fields] == [s.name for s in params_mod.PARAMETERS]
    types = {f.name: f.type for f in fields}
    assert types["num_threads"] is int and types["autostart"] is bool
    assert types["tf_timeout_s"] is float and types["checkpoint"] is str
    assert types["lidar_xyz"] == tuple[float, ...]


def test_param_file_declares_every_parameter_with_valid_values():
    values = yaml.safe_load((REPO / "config" / "forecaster.param.yaml").read_text())
    values = values["/**"]["ros__parameters"]
    assert list(values) == [s.name for s in params_mod.PARAMETERS]
    for spec in params_mod.PARAMETERS:  # same types as the declared defaults
        assert type(values[spec.name]) is type(spec.default), spec.name
        assert values[spec.name] == spec.in_file, spec.name
    p = params_mod.check_values(values)
    assert p.lidar_xyz == (1.0, 0.0, 1.85)  # the file's own value, not the declared default
    assert params_mod.default_params_file() is not None


def test_docs_page_has_a_row_per_parameter_under_a_regenerate_note():
    page = (REPO / "docs" / "parameters.md").read_text()
    assert page.splitlines()[0].startswith("<!-- Generated") and params_mod.REGENERATE in page
    rows = [line for line in page.splitlines() if line.startswith("| `")]
    assert [r.split("`")[1] for r in rows] == [s.name for s in params_mod.PARAMETERS]
    assert "| `motion_model` | string | `constant_velocity` | constant_velocity, stationary |" \
        in page


def test_choice_lists_come_from_the_one_module():
    by_name = {s.name: s for s in params_mod.PARAMETERS}
    assert by_name["motion_model"].choices is choices.MOTION_MODELS
    assert by_name["precision"].choices is choices.PRECISIONS
    assert by_name["device"].choices is choices.DEVICES
    assert by_name["extrinsic_source"].choices is choices.EXTRINSIC_SOURCES
    assert by_name["odometry_source"].choices is choices.ODOMETRY_SOURCES


def test_check_mode_names_a_stale_file(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(params_mod, "source_root", lambda: tmp_path)
    (tmp_path / "config").mkdir()
    (tmp_path / "docs").mkdir()
    assert params_mod.main(["--write"]) == 0
    assert params_mod.main([]) == 0
    page = tmp_path / "docs" / "parameters.md"
    page.write_text(page.read_text().replace("hard cap", "soft cap"))
    capsys.readouterr()
    assert params_mod.main([]) == 1
    assert "docs/parameters.md is out of date" in capsys.readouterr().err


@pytest.mark.parametrize("name, value, message", [
    ("motion_model", "teleport", "is not one of constant_velocity, stationary"),
    ("occupancy_threshold", 1.5, "out of range [0, 1]"),
    ("bev_height_range", [3.0, 0.3], "must be [min, max] with min < max"),
])
def test_bad_values_name_the_parameter(name, value, message):
    values = {s.name: s.in_file for s in params_mod.PARAMETERS}
    values[name] = value
    with pytest.raises(ValueError) as err:
        params_mod.check_values(values)
    assert str(err.value).startswith(f"parameter {name} = ") and message in str(err.value)


def test_int8_cache_dir_defaults_under_ros_home_and_none_keeps_nothing(monkeypatch, tmp_path):
    monkeypatch.setenv("ROS_HOME", str(tmp_path))
    assert params_mod.int8_cache_dir("") == str(tmp_path / "occ_forecast_ros" / "int8")
    monkeypatch.delenv("ROS_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    home = tmp_path / "home"
    assert params_mod.int8_cache_dir("") == str(home / ".ros" / "occ_forecast_ros" / "int8")
    assert params_mod.int8_cache_dir("none") is None and params_mod.int8_cache_dir("None") is None
    assert params_mod.int8_cache_dir("/data/int8") == "/data/int8"


def test_fastdds_profile_holds_the_largest_occupancy_clouds_in_shared_memory():
    """config/fastdds_large_messages.xml: a segment for two forecasts' capped clouds."""
    import xml.etree.ElementTree as ET

    import numpy as np

    from occ_forecast_ros.io.pointcloud2 import pack_points
    from occ_forecast_ros.ros.fastdds import segment_bytes

    profile = REPO / "config" / "fastdds_large_messages.xml"
    ns = {"f": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}
    root = ET.parse(profile).getroot()
    shm = [d for d in root.iterfind("f:transport_descriptors/f:transport_descriptor", ns)
           if d.findtext("f:type", namespaces=ns) == "SHM"]
    assert len(shm) == 1
    used = {t.text for t in root.iterfind("f:participant/f:rtps/f:userTransports/f:transport_id",
                                          ns)}
    assert shm[0].findtext("f:transport_id", namespaces=ns) in used
    assert root.find("f:participant", ns).get("is_default_profile") == "true"
    # The occupancy cloud's point: x, y, z, t, probability (ros/outputs.occupancy_columns).
    _, point_step, _ = pack_points({k: np.zeros(1, np.float32)
                                    for k in ("x", "y", "z", "t", "probability")})
    cap = next(s.default for s in params_mod.PARAMETERS if s.name == "max_occupancy_points")
    assert segment_bytes(profile) >= 2 * cap * point_step
