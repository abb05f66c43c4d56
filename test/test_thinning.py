"""
Density augmentation: sweeps voxel-filtered as SLAM keyframes are (core/thinning.py).

The filter keeps exactly one return per occupied cube; a Sample's input sweeps are each
filtered on their own and its future returns left alone; training thins the share of
samples it is told to, the same ones on every run (train.thinned), and a bad setting is
refused with the field's name.
"""
from __future__ import annotations

import numpy as np
import pytest

from occ_forecast_ros.config import ConfigError, TrainConfig
from occ_forecast_ros.core.thinning import thin_inputs, voxel_filter
from occ_forecast_ros.io.frames import Sample
from occ_forecast_ros.learning.train import thinned


def _sample(rng: np.random.Generator, n_input: int = 3, per_sweep: int = 4000) -> Sample:
    sweeps = [np.c_[rng.uniform(-20, 20, (per_sweep, 3)), np.full(per_sweep, t)]
              for t in range(n_input)]
    future = np.c_[rng.uniform(-20, 20, (500, 3)), np.zeros(500)]
    eye = np.eye(4)
    return Sample(stamp_ns=0, input_points=np.concatenate(sweeps).astype(np.float32),
                  input_origins=np.zeros((n_input, 3), np.float32),
                  output_points=future.astype(np.float32),
                  output_origins=np.zeros((1, 3), np.float32), T_ref_output=eye[None],
                  T_world_ref=eye, input_stamps_ns=np.arange(n_input, dtype=np.int64),
                  output_stamps_ns=np.array([10], np.int64))


def test_voxel_filter_keeps_the_first_return_of_each_cube():
    pts = np.array([[0.1, 0.1, 0.1], [0.9, 0.2, 0.3], [1.1, 0.0, 0.0], [0.5, 0.5, 0.5],
                    [-0.1, 0.0, 0.0]])
    # cubes of 1 m: (0,0,0) holds rows 0, 1 and 3; (1,0,0) row 2; (-1,0,0) row 4
    assert voxel_filter(pts, 1.0).tolist() == [0, 2, 4]
    assert voxel_filter(pts, 0.01).tolist() == [0, 1, 2, 3, 4]
    assert voxel_filter(np.zeros((0, 3)), 1.0).tolist() == []


def test_thin_inputs_filters_each_sweep_and_keeps_the_future():
    sample = _sample(np.random.default_rng(0))
    thin = thin_inputs(sample, 4.0)
    for t in range(sample.n_input):
        before = sample.input_points[sample.input_points[:, 3] == t, :3]
        after = thin.input_points[thin.input_points[:, 3] == t, :3]
        # one return per occupied 4 m cube of this sweep alone (10^3 cubes, nearly all hit)
        cubes = {tuple(c) for c in np.floor(before / 4.0).astype(int)}
        assert len(after) == len(cubes) and 900 <= len(after) <= 1000
        assert {tuple(c) for c in np.floor(after / 4.0).astype(int)} == cubes
    assert thin.output_points is sample.output_points
    assert thin.input_origins is sample.input_origins


def test_training_thins_the_share_asked_the_same_samples_each_run():
    sample = _sample(np.random.default_rng(1), n_input=2, per_sweep=2000)
    off = TrainConfig()
    assert thinned(sample, off, epoch=0, index=3) is sample  # the paper's training: never
    half = TrainConfig(thin_inputs=0.5, thin_edge_m=(2.0, 4.0))
    picks = [thinned(sample, half, 0, i) is not sample for i in range(200)]
    assert 70 <= sum(picks) <= 130
    again = [thinned(sample, half, 0, i) is not sample for i in range(200)]
    assert picks == again
    other_epoch = [thinned(sample, half, 1, i) is not sample for i in range(200)]
    assert picks != other_epoch
    i = picks.index(True)
    a, b = thinned(sample, half, 0, i), thinned(sample, half, 0, i)
    assert np.array_equal(a.input_points, b.input_points)
    assert len(a.input_points) < len(sample.input_points)


@pytest.mark.parametrize("kwargs, field", [
    ({"thin_inputs": 1.5}, "train.thin_inputs"),
    ({"thin_inputs": -0.1}, "train.thin_inputs"),
    ({"thin_edge_m": (0.0, 0.5)}, "train.thin_edge_m[0]"),
    ({"thin_edge_m": (0.8, 0.4)}, "train.thin_edge_m[1]"),
    ({"thin_edge_m": (0.4,)}, "train.thin_edge_m"),
])
def test_bad_thinning_settings_name_the_field(kwargs, field):
    with pytest.raises(ConfigError, match=field.replace("[", r"\[").replace("]", r"\]")):
        TrainConfig(**kwargs)
