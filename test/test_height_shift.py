"""
Height augmentation: a Sample's heights moved as an error of the LiDAR-height estimate would.

Shifting a sample by dz gives the sample the pipeline builds when the mount rule puts the
LiDAR dz higher above the road (core/height_shift.py against core/samples.make_sample);
training draws one shift per sample, within the bound, the same ones on every run
(train.height_shifted), and a bad bound is refused with the field's name.
"""
from __future__ import annotations

import numpy as np
import pytest

from occ_forecast_ros.config import ConfigError, TrainConfig, load_config
from occ_forecast_ros.core.height_shift import shift_heights
from occ_forecast_ros.core.samples import make_sample
from occ_forecast_ros.io.frames import Frame
from occ_forecast_ros.io.transforms import make_transform
from occ_forecast_ros.learning.train import augmented, height_shifted

from helpers.poses import rot_x


def _frames(height: float, n: int, rng: np.random.Generator) -> list[Frame]:
    """Sweeps of a LiDAR driving along a yawed heading, pitched 3 deg on its mount."""
    mount = make_transform(rot_x(np.radians(3.0)), [0.4, 0.0, 1.6])
    yaw = np.radians(30.0)
    frames = []
    for k in range(n):
        T_world_base = make_transform(
            np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]]),
            [1.0 * k * np.cos(yaw), 1.0 * k * np.sin(yaw), 0.2])
        points = rng.uniform(-30, 30, (3000, 3)).astype(np.float32)
        frames.append(Frame(stamp_ns=100_000_000 * k, points=points,
                            T_world_sensor=T_world_base @ mount, frame_id="lidar",
                            T_base_sensor=mount, sensor_height_m=height))
    return frames


def test_a_shift_is_the_sample_of_an_estimate_that_much_higher():
    config = load_config("cpu-1s")
    h = config.horizon
    frames = _frames(1.73, h.n_input + h.n_output, np.random.default_rng(0))
    dz = 0.037
    sample = make_sample(frames[:h.n_input], frames[h.n_input:], config)
    higher = [Frame(f.stamp_ns, f.points, f.T_world_sensor, frame_id=f.frame_id,
                    T_base_sensor=f.T_base_sensor, sensor_height_m=1.73 + dz) for f in frames]
    expected = make_sample(higher[:h.n_input], higher[h.n_input:], config)
    shifted = shift_heights(sample, dz)
    for name in ("input_points", "input_origins", "output_points", "output_origins",
                 "T_ref_output", "T_world_ref"):
        np.testing.assert_allclose(getattr(shifted, name), getattr(expected, name),
                                   atol=1e-5, err_msg=name)
    # Only heights move, and the sample it came from is left as it was.
    np.testing.assert_array_equal(shifted.input_points[:, [0, 1, 3]],
                                  sample.input_points[:, [0, 1, 3]])
    np.testing.assert_allclose(shifted.input_points[:, 2] - sample.input_points[:, 2], dz,
                               atol=1e-5)
    assert not np.shares_memory(shifted.input_points, sample.input_points)
    np.testing.assert_allclose(sample.output_points, expected.output_points
                               - np.array([0, 0, dz, 0], np.float32), atol=1e-5)


def test_training_shifts_every_sample_within_the_bound_the_same_way_each_run():
    config = load_config("cpu-1s")
    h = config.horizon
    frames = _frames(1.0, h.n_input + h.n_output, np.random.default_rng(1))
    sample = make_sample(frames[:h.n_input], frames[h.n_input:], config)
    assert height_shifted(sample, TrainConfig(), 0, 3) is sample  # the paper's training
    tc = TrainConfig(height_jitter_m=0.05)

    def shift(epoch: int, index: int) -> float:
        out = height_shifted(sample, tc, epoch, index)
        return float(out.input_origins[-1, 2] - sample.input_origins[-1, 2])

    shifts = [shift(0, i) for i in range(200)]
    assert all(abs(s) <= 0.05 + 1e-6 for s in shifts)
    assert min(shifts) < -0.04 and max(shifts) > 0.04  # the whole bound, both ways
    assert shifts == [shift(0, i) for i in range(200)]
    assert shifts != [shift(1, i) for i in range(200)]
    # With thinning too, the shift is the same draw: the two use their own generators.
    both = augmented(sample, TrainConfig(height_jitter_m=0.05, thin_inputs=1.0), 0, 7)
    assert len(both.input_points) < len(sample.input_points)
    assert both.input_origins[-1, 2] - sample.input_origins[-1, 2] == pytest.approx(shifts[7])


@pytest.mark.parametrize("value", [-0.01, 1.5, float("nan")])
def test_a_bad_height_jitter_names_the_field(value):
    with pytest.raises(ConfigError, match=r"train\.height_jitter_m"):
        TrainConfig(height_jitter_m=value)
