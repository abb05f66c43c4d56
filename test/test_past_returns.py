"""The past returns as a prior: hand-built walls, edges and gaps; the predictor in evaluate."""
from __future__ import annotations

import numpy as np
import pytest

from occ_forecast_ros.core.past_returns import (PastReturnRule, consistent_past_surface,
                                                nearest_angle_returns, past_return_depths)
from occ_forecast_ros.evaluation.baseline import nearest_angle_ranges


def wall(x: float, step_deg: float = 0.1, half_deg: float = 10.0) -> np.ndarray:
    """Past returns on the plane x = ``x``, one every ``step_deg`` of azimuth and elevation."""
    a = np.radians(np.arange(-half_deg, half_deg + 1e-9, step_deg))
    az, el = np.meshgrid(a, a)
    d = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], -1)
    return (d * (x / d[..., 0:1])).reshape(-1, 3)


def toward(azimuth_deg: float, elevation_deg: float = 0.0, r: float = 30.0) -> np.ndarray:
    az, el = np.radians(azimuth_deg), np.radians(elevation_deg)
    return r * np.array([[np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)]])


def test_a_ray_into_a_dense_wall_takes_the_past_range_not_the_model_depth():
    past = wall(10.0)
    ends = toward(2.03, 1.01)
    depth, from_past = past_return_depths(np.array([7.0]), past, np.zeros(3), ends)
    assert from_past.tolist() == [True]
    # the nearest past return (azimuth 2.0, elevation 1.0 deg) lies on the wall
    expected = 10.0 / (np.cos(np.radians(1.0)) * np.cos(np.radians(2.0)))
    assert depth[0] == pytest.approx(expected, rel=1e-12)


def test_at_an_object_edge_and_in_a_gap_the_model_depth_is_kept():
    # a post at 5 m in front of the wall at 20 m: azimuths 0-1 deg hit the post
    background = wall(20.0)
    az = np.degrees(np.arctan2(background[:, 1], background[:, 0]))
    post = wall(5.0)
    post_az = np.degrees(np.arctan2(post[:, 1], post[:, 0]))
    past = np.r_[background[(az < 0) | (az > 1)], post[(post_az >= 0) & (post_az <= 1)]]
    edge = toward(1.04)  # nearest returns: some on the post, some on the wall
    inside_post = toward(0.52)
    gap = toward(30.0)  # 20 deg from every past return
    ends = np.r_[edge, inside_post, gap]
    model = np.array([6.0, 6.0, 9.0])
    depth, from_past = past_return_depths(model, past, np.zeros(3), ends)
    assert from_past.tolist() == [False, True, False]
    assert depth[0] == 6.0 and depth[2] == 9.0
    assert depth[1] == pytest.approx(5.0, rel=1e-3)


def test_the_rule_thresholds_decide():
    ranges = np.array([[10.0, 10.5, 11.0, 14.9], [10.0, 10.5, 11.0, 15.1], [10.0] * 4])
    angles = np.radians([[0.1, 0.2, 0.3, 0.39], [0.1] * 4, [0.1, 0.1, 0.1, 0.41]])
    assert consistent_past_surface(ranges, angles, PastReturnRule()).tolist() == [
        True, False, False]
    loose = PastReturnRule(k=3, max_angle_deg=1.0, max_range_ratio=2.0)
    assert consistent_past_surface(ranges, angles, loose).tolist() == [True, True, True]
    # fewer columns than k, or NaN rows: never consistent
    assert not consistent_past_surface(ranges[:, :2], angles[:, :2], PastReturnRule()).any()
    nan = np.full((1, 4), np.nan)
    assert not consistent_past_surface(nan, nan, PastReturnRule()).any()


@pytest.mark.parametrize("kwargs, message", [
    ({"k": 0}, "PastReturnRule.k = 0 must be at least 1"),
    ({"max_angle_deg": 0.0}, "max_angle_deg = 0.0 must be > 0"),
    ({"max_range_ratio": 0.9}, "max_range_ratio = 0.9 >= 1"),
])
def test_a_bad_rule_names_the_field(kwargs, message):
    with pytest.raises(ValueError, match=message):
        PastReturnRule(**kwargs)


def test_nearest_angle_returns_edge_cases_and_the_baseline_is_its_first_column():
    rng = np.random.default_rng(0)
    past = rng.normal(size=(500, 3)) * 10
    origin = np.array([0.5, -0.2, 0.1])
    ends = np.r_[rng.normal(size=(50, 3)) * 10, origin[None]]  # the last ray has no length
    ranges, angles = nearest_angle_returns(past, origin, ends, k=4)
    assert np.isnan(ranges[-1]).all() and np.isnan(angles[-1]).all()
    assert (np.diff(angles[:-1], axis=1) >= 0).all()  # nearest first
    # brute force: the angle to every past point
    u = (past - origin) / np.linalg.norm(past - origin, axis=1, keepdims=True)
    q = (ends[:-1] - origin) / np.linalg.norm(ends[:-1] - origin, axis=1, keepdims=True)
    brute = np.arccos(np.clip(q @ u.T, -1, 1))
    np.testing.assert_allclose(angles[:-1], np.sort(brute, axis=1)[:, :4], atol=1e-6)
    np.testing.assert_array_equal(nearest_angle_ranges(past, origin, ends), ranges[:, 0])
    # fewer past points than k: the missing columns are NaN; none at all: all NaN
    r2, _ = nearest_angle_returns(past[:2], origin, ends[:3], k=4)
    assert np.isfinite(r2[:, :2]).all() and np.isnan(r2[:, 2:]).all()
    r0, a0 = nearest_angle_returns(origin[None], origin, ends[:3], k=4)
    assert np.isnan(r0).all() and np.isnan(a0).all()
    with pytest.raises(ValueError, match="model_depth has 2 rays, ends 51"):
        past_return_depths(np.zeros(2), past, origin, ends)
