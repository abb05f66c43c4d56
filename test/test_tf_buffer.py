"""
The ROS-free TF buffer, its look-ups against bagio's, and the horizon grid's values.

The ROS-free TF buffer: chains, static vs dynamic, interpolation, failures; and its
look-ups against bagio's /tf_static chain-following. Also the horizon grid's values.
"""
from __future__ import annotations

import numpy as np
import pytest

from occ_forecast_ros.io.bags import _tf_chain
from occ_forecast_ros.online.forecaster import Forecast, bev_values, horizon_probability
from occ_forecast_ros.io.tf_buffer import TfBuffer, TransformLookupError
from occ_forecast_ros.io.transforms import interpolate_pose, invert, make_transform, rotation_exp

S = 1_000_000_000


def random_T(rng) -> np.ndarray:
    return make_transform(rotation_exp(rng.normal(size=3)), rng.normal(size=3) * 2)


def test_static_lookups_agree_with_bagio_chain_following():
    rng = np.random.default_rng(3)
    frames = [f"f{i}" for i in range(12)]
    edges = {}
    buf = TfBuffer()
    for i in range(1, len(frames)):  # a random tree: each frame hangs off an earlier one
        parent = frames[rng.integers(0, i)]
        T = random_T(rng)
        edges[frames[i]] = (parent, T)
        buf.set_transform(parent, frames[i], 0, T, static=True)
    for a in frames:
        for b in frames:
            np.testing.assert_allclose(buf.lookup(a, b, 123 * S), _tf_chain(edges, a, b), atol=1e-9)


def test_chain_through_a_dynamic_link_is_interpolated_at_the_stamp():
    rng = np.random.default_rng(1)
    T_base_mount, T_mount_lidar = random_T(rng), random_T(rng)
    T0, T1 = random_T(rng), random_T(rng)
    buf = TfBuffer()
    buf.set_transform("base_link", "mount", 0, T_base_mount, static=True)
    buf.set_transform("/mount", "velodyne", 0, T_mount_lidar, static=True)  # leading slash ignored
    buf.set_transform("odom", "base_link", 10 * S, T0, static=False)
    buf.set_transform("odom", "base_link", 10 * S + S // 10, T1, static=False)
    stamp = 10 * S + S // 40  # a quarter of the way
    expected = interpolate_pose(T0, T1, 0.25) @ T_base_mount @ T_mount_lidar
    np.testing.assert_allclose(buf.lookup("odom", "velodyne", stamp), expected, atol=1e-9)
    np.testing.assert_allclose(buf.lookup("velodyne", "odom", stamp), invert(expected), atol=1e-9)
    np.testing.assert_allclose(buf.lookup("odom", "velodyne", 10 * S),
                               T0 @ T_base_mount @ T_mount_lidar, atol=1e-9)
    # Static links answer at any stamp; the dynamic one only within its data (tf2: no
    # extrapolation by default).
    np.testing.assert_allclose(buf.lookup("base_link", "velodyne", 0), T_base_mount @ T_mount_lidar)
    with pytest.raises(TransformLookupError, match="'odom' -> 'base_link'.*after the last pose"):
        buf.lookup("odom", "velodyne", 11 * S)
    with pytest.raises(TransformLookupError, match="before the first pose"):
        buf.lookup("odom", "velodyne", 9 * S)
    # Forgetting /tf (a looped bag) keeps /tf_static.
    buf.clear_dynamic()
    with pytest.raises(TransformLookupError, match="not connected"):
        buf.lookup("odom", "velodyne", stamp)
    np.testing.assert_allclose(buf.lookup("base_link", "velodyne", stamp),
                               T_base_mount @ T_mount_lidar)


def test_bounded_extrapolation_cache_and_gaps():
    buf = TfBuffer(cache_s=1.0, max_extrapolation_s=0.05, max_gap_s=0.5)
    for k in range(30):  # 3 s of odom -> base_link at 10 Hz, moving 1 m/s along x
        buf.set_transform("odom", "base_link", k * S // 10, make_transform(t=(k * 0.1, 0, 0)),
                          False)
    got = buf.lookup("odom", "base_link", 29 * S // 10 + S // 50)  # 20 ms past the newest
    assert got[0, 3] == pytest.approx(2.92)
    with pytest.raises(TransformLookupError, match="extrapolation"):
        buf.lookup("odom", "base_link", 3 * S)
    with pytest.raises(TransformLookupError, match="before the first pose"):
        buf.lookup("odom", "base_link", S)  # older than the 1 s cache
    buf.set_transform("odom", "base_link", 35 * S // 10, make_transform(t=(3.5, 0, 0)), False)
    with pytest.raises(TransformLookupError, match="gap of 0.600 s"):
        buf.lookup("odom", "base_link", 32 * S // 10)


def test_unconnected_frames_and_bad_transforms_are_named():
    buf = TfBuffer()
    buf.set_transform("base_link", "lidar", 0, np.eye(4), static=True)
    with pytest.raises(TransformLookupError, match="'camera'.*'base_link'.*not connected.*lidar"):
        buf.lookup("base_link", "camera", 0)
    with pytest.raises(ValueError, match="two different frame ids"):
        buf.set_transform("", "lidar", 0, np.eye(4), static=True)
    # A later static transform of the same child replaces the parent (tf2 semantics).
    buf.set_transform("mount", "lidar", 0, make_transform(t=(0, 0, 1)), static=True)
    with pytest.raises(TransformLookupError):
        buf.lookup("base_link", "lidar", 0)
    assert buf.lookup("mount", "lidar", 0)[2, 3] == 1.0
    assert buf.frames() == {"mount", "lidar"}  # base_link was only the old parent


def test_horizon_is_the_discounted_maximum_over_future_steps():
    prob = np.zeros((3, 2, 1, 2), np.float32)  # T, Z, Y, X
    prob[0, :, 0, 0] = [0.2, 0.6]
    prob[2, 1, 0, 0] = 0.9
    prob[1, 0, 0, 1] = 0.5
    sigma = -np.log1p(-prob)  # the Forecast holds the density; probability = 1 - exp(-sigma)
    fc = Forecast(0, "lidar", (0.1, 0.2, 0.3), sigma, np.eye(4), np.zeros((3, 4, 4)),
                  np.zeros((3, 4, 4)), [], np.array([[True, False]]), np.zeros(1))
    np.testing.assert_allclose(horizon_probability(fc), [[0.9, 0.5]], atol=1e-6)
    np.testing.assert_allclose(horizon_probability(fc, discount=0.5), [[0.6, 0.25]], atol=1e-6)
    np.testing.assert_allclose(horizon_probability(fc, np.array([True, False])), [[0.2, 0.5]],
                               atol=1e-6)
    assert bev_values(horizon_probability(fc), fc.observed_columns).tolist() == [[90, -1]]
    with pytest.raises(ValueError, match="discount"):
        horizon_probability(fc, discount=1.5)
