"""Typed config: YAML round trip, presets, and error texts that name the key and range."""
from __future__ import annotations

import numpy as np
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
    ({"grid": {"x_range": [-2000, 1]}},
     r"grid.x_range\[0\] = -2000 is out of range: allowed \[-1000, 1000\]"),
    ({"grid": {"x_range": [0, 1, 2]}}, r"grid.x_range = \(0, 1, 2\) must be \[min, max\]"),
    ({"grid": {"x_range": 5}}, r"grid.x_range = 5 must be a list"),
    ({"grid": {"x_range": [0, 1.1], "voxel_size": 0.2}},
     r"grid.x_range = \[0, 1.1\] is not a whole number of voxels"),
    ({"horizon": {"n_input": 0}}, r"horizon.n_input = 0 is out of range: allowed \[1, 32\]"),
    ({"horizon": {"n_output": 2.5}}, r"horizon.n_output = 2.5 must be an integer in \[1, 32\]"),
    ({"horizon": {"input_period_s": -1}},
     r"horizon.input_period_s = -1 is out of range: allowed \(0, 10\]"),
    ({"horizon": {"tolerance_s": 0.2}},
     r"horizon.tolerance_s = 0.2 is out of range: allowed \[0, 0.1\]"),
    ({"model": {"variant": "huge"}},
     r"model.variant = 'huge' is not one of static, dynamic, residual"),
    ({"model": {"encoder_widths": [1, 2]}}, r"model.encoder_widths = \[1, 2\] must have 5 entries"),
    ({"model": {"encoder_widths": 3}}, r"model.encoder_widths = 3 must be a list"),
    ({"model": {"skip_kernel": 5}}, r"model.skip_kernel = 5 must be 1 or 3"),
    ({"model": {"head_kernel": "1"}}, r"model.head_kernel = '1' must be 1 or 3"),
    ({"model": {"encoder_layers": [1, 1, 1, 1, 0]}},
     r"model.encoder_layers\[4\] = 0 is out of range: allowed \[1, 64\]"),
    ({"train": {"loss": "huber"}}, r"train.loss = 'huber' is not one of l1, l2, absrel"),
    ({"train": {"learning_rate": 2}}, r"train.learning_rate = 2 is out of range: allowed \(0, 1\]"),
    ({"train": {"batch_size": True}}, r"train.batch_size = True must be an integer in \[1, 4096\]"),
    ({"train": {"epochs": 0}}, r"train.epochs = 0 is out of range: allowed \[1, 100000\]"),
    ({"samples": {"ego_box_min": [0, 0]}}, r"samples.ego_box_min = \(0, 0\) must be \[x, y, z\]"),
    ({"samples": {"ego_box_max": [0, 0, 500]}},
     r"samples.ego_box_max\[2\] = 500 is out of range: allowed \[-100, 100\]"),
    ({"samples": {"ego_box_min": [5, 0, 0]}},
     r"samples.ego_box_min\[0\] = 5.0 is above samples.ego_box_max\[0\] = 3.0"),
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
    with pytest.raises(ConfigError, match=r"bad.yaml: horizon.n_input = 99 is out of range: "
                                          r"allowed \[1, 32\]"):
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


# ---------------------------------------------------------------------------------------
# Grid and time math owned by the config types (hand-computed cases)

# x in [-2, 2], y in [-1, 1], z in [-0.5, 0.5] at 0.5 m: 8 x 4 x 2 voxels.
SMALL_GRID = GridConfig((-2.0, 2.0), (-1.0, 1.0), (-0.5, 0.5), 0.5)


def test_index_of_floors_into_half_open_voxels():
    nan, far = float("nan"), 1e30
    points = np.array([
        [0.0, 0.0, 0.0],       # the centre of the grid: a corner shared by 8 voxels
        [-1.5, -1.0, -0.5],    # on faces: the upper voxel of x, the first of y and z
        [-0.3, -0.6, -0.2],    # negative coordinates inside
        [1.99, 0.99, 0.49],    # the last voxel
        [2.0, 0.0, 0.0],       # the grid's upper x face: outside
        [-2.1, 0.0, 0.0],      # below x_min: outside
        [0.0, 0.0, far],       # far away: clipped, outside
        [nan, 0.0, 0.0],       # not finite: outside
    ])
    idx, inside = SMALL_GRID.index_of(points)
    assert idx.dtype == np.int64 and idx.shape == (8, 3)
    assert idx[:4].tolist() == [[4, 2, 1], [1, 0, 0], [3, 0, 0], [7, 3, 1]]
    assert inside.tolist() == [True] * 4 + [False] * 4
    assert idx[4:].tolist() == [[8, 2, 1], [-1, 2, 1], [4, 2, 8], [-1, 2, 1]]


def test_index_of_takes_extra_columns_and_torch_tensors():
    torch = pytest.importorskip("torch")
    rng = np.random.default_rng(3)
    points = np.concatenate([rng.uniform(-3, 3, (500, 3)), rng.integers(0, 4, (500, 1))], 1)
    points[:50, :3] = np.round(points[:50, :3] * 2) / 2  # exactly on voxel faces
    want_idx, want_inside = SMALL_GRID.index_of(points)
    idx, inside = SMALL_GRID.index_of(torch.from_numpy(points).float())
    assert isinstance(idx, torch.Tensor) and idx.dtype == torch.int64
    # The tensor path computes in float64 too: float32 inputs on a face stay on it.
    float32_idx, _ = SMALL_GRID.index_of(points.astype(np.float32))
    assert np.array_equal(idx.numpy(), float32_idx)
    assert np.array_equal(inside.numpy(), want_inside)
    assert np.array_equal(idx.numpy()[want_inside], want_idx[want_inside])


def test_voxel_centres_and_faces():
    c = SMALL_GRID.voxel_centres(np.array([0, 7]), np.array([0, 3]), np.array([0, 1]))
    assert c.dtype == np.float64
    assert c.tolist() == [[-1.75, -0.75, -0.25], [1.75, 0.75, 0.25]]
    assert SMALL_GRID.voxel_centres(0, 0, 0).tolist() == [-1.75, -0.75, -0.25]
    assert SMALL_GRID.centres(0, [0, 4]).tolist() == [-1.75, 0.25]
    assert SMALL_GRID.lower_faces(1, [0, 3]).tolist() == [-1.0, 0.5]
    assert SMALL_GRID.z_centres.tolist() == [-0.25, 0.25]
    assert SMALL_GRID.shape_xyz == (8, 4, 2)
    assert SMALL_GRID.bev_extent == (-2.0, 2.0, -1.0, 1.0)


def test_every_voxel_centre_indexes_back_to_its_voxel():
    nz, ny, nx = SMALL_GRID.shape_zyx
    iz, iy, ix = (a.ravel() for a in np.indices((nz, ny, nx)))
    idx, inside = SMALL_GRID.index_of(SMALL_GRID.voxel_centres(ix, iy, iz))
    assert inside.all() and np.array_equal(idx, np.stack([ix, iy, iz], 1))


def test_layers_between_is_a_closed_band_of_layer_centres():
    assert SMALL_GRID.layers_between(-0.25, 0.0).tolist() == [True, False]
    assert SMALL_GRID.layers_between(-0.25, 0.25).tolist() == [True, True]
    assert SMALL_GRID.layers_between(0.3, 1.0).tolist() == [False, False]
    assert SMALL_GRID.layers_between(1.0, -1.0).tolist() == [False, False]


def test_index_span_runs_from_the_voxel_of_low_to_the_voxel_of_high():
    assert SMALL_GRID.index_span(0, -1.6, 0.1) == (0, 5)
    assert SMALL_GRID.index_span(0, -1.5, -1.0) == (1, 3)  # faces: the upper voxels
    assert SMALL_GRID.index_span(0, -5.0, 5.0) == (0, 8)   # clipped to the grid
    a, b = SMALL_GRID.index_span(2, 0.6, 1.0)              # above the grid: empty
    assert a >= b


def test_horizon_offsets_and_spans():
    h = HorizonConfig(3, 2, 0.1, 0.2, 0.02)
    assert h.input_times_s == (-0.2, -0.1, 0.0)
    assert h.input_offsets_ns == (-200_000_000, -100_000_000, 0)
    assert h.output_offsets_ns == (200_000_000, 400_000_000) and h.tolerance_ns == 20_000_000
    assert (h.input_span_s, h.output_span_s, h.window_span_s) == (0.2, 0.4, 0.6)
    # 0.6 s periods: 3 * 0.6 is 1.7999999999999998 in floating point; the offsets are exact.
    k = preset("kitti-3s").horizon
    assert k.input_offsets_ns == (-2_400_000_000, -1_800_000_000, -1_200_000_000,
                                  -600_000_000, 0)
    assert k.output_offsets_ns[-1] == 3_000_000_000
    assert (k.input_span_s, k.output_span_s, k.window_span_s) == (2.4, 3.0, 5.4)
    one = HorizonConfig(1, 1, 0.5, 0.5, 0.1)
    assert one.input_offsets_ns == (0,) and one.input_span_s == 0.0 and one.window_span_s == 0.5
