"""Typed config: YAML round trip, presets, and error texts that name the key and range."""
from __future__ import annotations

import pytest
import yaml

from occ_forecast_ros.config import (PRESETS, Config, ConfigError, GridConfig, HorizonConfig,
                                     ModelConfig, SampleConfig, TrainConfig, load_config, preset)


def test_yaml_round_trip(tmp_path):
    cfg = Config(name="mine", grid=GridConfig((-20.0, 20.0), (-10.0, 10.0), (-2.0, 2.0), 0.5),
                 horizon=HorizonConfig(3, 4, 0.1, 0.2, 0.02),
                 model=ModelConfig(variant="residual", encoder_widths=(8, 16, 32, 64, 64)),
                 train=TrainConfig(loss="absrel", batch_size=3, rays_per_sample=1000),
                 samples=SampleConfig((-1.0, -1.0, -1.0), (2.0, 1.0, 0.5)))
    path = tmp_path / "cfg.yaml"
    cfg.save_yaml(path)
    data = yaml.safe_load(path.read_text())
    assert data["grid"]["x_range"] == [-20.0, 20.0] and data["horizon"]["n_output"] == 4
    back = Config.load_yaml(path)
    assert back == cfg
    assert back.grid.shape_zyx == (8, 40, 80)
    assert load_config(path) == cfg and load_config(str(path)) == cfg


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_every_preset_loads_and_round_trips(name, tmp_path):
    cfg = preset(name)
    assert load_config(name) is cfg and cfg.name == name
    z, y, x = cfg.grid.shape_zyx
    assert z > 0 and y > 0 and x > 0
    assert len(cfg.horizon.output_times_s) == cfg.horizon.n_output
    assert cfg.horizon.input_times_s[-1] == 0.0
    cfg.save_yaml(tmp_path / f"{name}.yaml")
    assert Config.load_yaml(tmp_path / f"{name}.yaml") == cfg


def test_paper_presets_have_the_paper_grid_and_horizons():
    for name in ("nuscenes-1s", "nuscenes-3s", "kitti-1s", "kitti-3s", "av2-1s", "av2-3s"):
        assert PRESETS[name].grid.shape_zyx == (45, 700, 700)
    assert PRESETS["kitti-3s"].horizon.output_times_s == (0.6, 1.2, 1.8, 2.4, 3.0)
    assert PRESETS["nuscenes-1s"].horizon.output_times_s == (0.5, 1.0)


@pytest.mark.parametrize("data, pattern", [
    ({"grid": {"voxel_size": 0}}, r"grid.voxel_size = 0 is out of range: allowed \(0, 10\]"),
    ({"grid": {"voxel_size": "big"}}, r"grid.voxel_size = 'big' is not a finite number"),
    ({"grid": {"x_range": [5, 1]}}, r"grid.x_range\[1\] = 1 is out of range: allowed \(5, 1000\]"),
    ({"grid": {"x_range": [-2000, 1]}}, r"grid.x_range\[0\] = -2000 is out of range: allowed \[-1000, 1000\]"),
    ({"grid": {"x_range": [0, 1, 2]}}, r"grid.x_range = \(0, 1, 2\) must be \[min, max\]"),
    ({"grid": {"x_range": 5}}, r"grid.x_range = 5 must be a list"),
    ({"grid": {"x_range": [0, 1.1], "voxel_size": 0.2}}, r"grid.x_range = \[0, 1.1\] is not a whole number of voxels"),
    ({"horizon": {"n_input": 0}}, r"horizon.n_input = 0 is out of range: allowed \[1, 32\]"),
    ({"horizon": {"n_output": 2.5}}, r"horizon.n_output = 2.5 must be an integer in \[1, 32\]"),
    ({"horizon": {"input_period_s": -1}}, r"horizon.input_period_s = -1 is out of range: allowed \(0, 10\]"),
    ({"horizon": {"tolerance_s": 0.2}}, r"horizon.tolerance_s = 0.2 is out of range: allowed \[0, 0.1\]"),
    ({"model": {"variant": "huge"}}, r"model.variant = 'huge' is not one of static, dynamic, residual"),
    ({"model": {"encoder_widths": [1, 2]}}, r"model.encoder_widths = \[1, 2\] must have 5 entries"),
    ({"model": {"encoder_widths": 3}}, r"model.encoder_widths = 3 must be a list"),
    ({"model": {"encoder_layers": [1, 1, 1, 1, 0]}}, r"model.encoder_layers\[4\] = 0 is out of range: allowed \[1, 64\]"),
    ({"train": {"loss": "huber"}}, r"train.loss = 'huber' is not one of l1, l2, absrel"),
    ({"train": {"learning_rate": 2}}, r"train.learning_rate = 2 is out of range: allowed \(0, 1\]"),
    ({"train": {"batch_size": True}}, r"train.batch_size = True must be an integer in \[1, 4096\]"),
    ({"train": {"epochs": 0}}, r"train.epochs = 0 is out of range: allowed \[1, 100000\]"),
    ({"samples": {"ego_box_min": [0, 0]}}, r"samples.ego_box_min = \(0, 0\) must be \[x, y, z\]"),
    ({"samples": {"ego_box_max": [0, 0, 500]}}, r"samples.ego_box_max\[2\] = 500 is out of range: allowed \[-100, 100\]"),
    ({"samples": {"ego_box_min": [5, 0, 0]}}, r"samples.ego_box_min\[0\] = 5.0 is above samples.ego_box_max\[0\] = 3.0"),
    ({"grid": 3}, r"grid must be a mapping, got 3"),
    ({"gird": {}}, r"unknown key gird \(allowed: name, grid, horizon"),
    ({"grid": {"voxel": 1}}, r"unknown key grid.voxel \(allowed: grid.x_range, grid.y_range"),
])
def test_bad_values_name_key_and_range(data, pattern):
    with pytest.raises(ConfigError, match=pattern):
        Config.from_dict(data)


def test_yaml_file_errors_name_the_file(tmp_path):
    with pytest.raises(ConfigError, match=r"nope.yaml: no such config file"):
        Config.load_yaml(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("grid: [unclosed\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: not valid YAML"):
        Config.load_yaml(bad)
    bad.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: expected a mapping at the top level"):
        Config.load_yaml(bad)
    bad.write_text("horizon:\n  n_input: 99\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: horizon.n_input = 99 is out of range: allowed \[1, 32\]"):
        Config.load_yaml(bad)
    with pytest.raises(ConfigError, match=r"unknown preset 'kitty-1s' \(known: nuscenes-1s,"):
        load_config("kitty-1s")
    with pytest.raises(ConfigError, match=r"unknown preset 'kitty-1s' \(known: "):
        preset("kitty-1s")


def test_differences_name_the_fields():
    a, b = PRESETS["kitti-1s"], PRESETS["kitti-3s"]
    assert a.differences(b) == ["horizon.input_period_s: 0.2 != 0.6",
                                "horizon.output_period_s: 0.2 != 0.6"]
    assert a.differences(a) == []
