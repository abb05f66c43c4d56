"""Ray clamping, near-field L1/AbsRel, Chamfer distance and accumulation, checked by hand."""
from __future__ import annotations

import math
import time

import numpy as np
import pytest

from occ_forecast_ros.config import GridConfig
from occ_forecast_ros.evaluation.accumulator import MetricAccumulator, format_table, time_key
from occ_forecast_ros.evaluation.metrics import (chamfer_distance, chamfer_near_field, clamp_rays,
                                                 escaped_rays, inside_volume, near_field_errors,
                                                 paper_clamp, volume_bounds)

LO = np.array([0.0, 0.0, 0.0])
HI = np.array([10.0, 10.0, 10.0])


def clamp1(o, e):
    oc, ec, v = clamp_rays(np.array([o], float), np.array([e], float), LO, HI)
    return oc[0], ec[0], bool(v[0])


# --- clamp_rays: the cases of the paper's figure ------------------------------------

def test_both_inside_is_unchanged():
    oc, ec, v = clamp1([1, 2, 3], [4, 5, 6])
    assert v
    np.testing.assert_allclose(oc, [1, 2, 3])
    np.testing.assert_allclose(ec, [4, 5, 6])


def test_origin_outside_moves_to_entry():
    oc, ec, v = clamp1([-5, 5, 5], [5, 5, 5])
    assert v
    np.testing.assert_allclose(oc, [0, 5, 5])
    np.testing.assert_allclose(ec, [5, 5, 5])


def test_end_outside_moves_to_exit():
    oc, ec, v = clamp1([5, 5, 5], [5, 5, 25])
    assert v
    np.testing.assert_allclose(oc, [5, 5, 5])
    np.testing.assert_allclose(ec, [5, 5, 10])


def test_both_outside_crossing():
    # Diagonal through the box in x and y: enters at x=0 (t=0.25), leaves at y=10 (t=0.75).
    oc, ec, v = clamp1([-5, -5 + 5, 2], [15, 15 + 5, 2])
    assert v
    # x(t) = -5 + 20t, y(t) = 20t; enters x=0 at t=0.25 -> y=5; leaves y=10 at t=0.5 -> x=5.
    np.testing.assert_allclose(oc, [0, 5, 2])
    np.testing.assert_allclose(ec, [5, 10, 2])


def test_ray_missing_volume_is_invalid_and_nan():
    oc, ec, v = clamp1([-5, -5, 5], [-1, 20, 5])  # stays at x < 0
    assert not v
    assert np.isnan(oc).all() and np.isnan(ec).all()


def test_segment_ending_before_volume_is_invalid():
    # Points towards the box but stops short of it: the segment never touches.
    _, _, v = clamp1([-5, 5, 5], [-1, 5, 5])
    assert not v


def test_segment_starting_beyond_volume_is_invalid():
    _, _, v = clamp1([15, 5, 5], [20, 5, 5])
    assert not v


def test_axis_parallel_rays():
    # Parallel to x inside the y and z slabs.
    oc, ec, v = clamp1([-3, 4, 4], [30, 4, 4])
    assert v
    np.testing.assert_allclose(oc, [0, 4, 4])
    np.testing.assert_allclose(ec, [10, 4, 4])
    # Parallel to x outside the y slab: misses.
    _, _, v = clamp1([-3, 11, 4], [30, 11, 4])
    assert not v
    # Parallel to z, running down through the whole box.
    oc, ec, v = clamp1([2, 3, 50], [2, 3, -50])
    assert v
    np.testing.assert_allclose(oc, [2, 3, 10])
    np.testing.assert_allclose(ec, [2, 3, 0])


def test_ray_lying_on_a_face_touches():
    oc, ec, v = clamp1([-5, 10, 5], [5, 10, 5])  # on the face y = 10
    assert v
    np.testing.assert_allclose(oc, [0, 10, 5])
    np.testing.assert_allclose(ec, [5, 10, 5])


def test_ray_touching_an_edge_only():
    # x = -5 + 10t, y = 5 - 10t: passes the edge x = 0, y = 0 at t = 0.5, nowhere else in the box.
    oc, ec, v = clamp1([-5, 5, 5], [5, -5, 5])
    assert v
    np.testing.assert_allclose(oc, [0, 0, 5], atol=1e-12)
    np.testing.assert_allclose(ec, [0, 0, 5], atol=1e-12)


def test_end_point_on_face_touches():
    oc, ec, v = clamp1([-5, 5, 5], [0, 5, 5])
    assert v
    np.testing.assert_allclose(oc, [0, 5, 5])
    np.testing.assert_allclose(ec, [0, 5, 5])


def test_zero_length_segments():
    _, ec, v = clamp1([5, 5, 5], [5, 5, 5])
    assert v
    np.testing.assert_allclose(ec, [5, 5, 5])
    _, _, v = clamp1([-1, 5, 5], [-1, 5, 5])
    assert not v


def test_non_finite_input_is_invalid():
    _, _, v = clamp1([np.nan, 5, 5], [5, 5, 5])
    assert not v


def test_clamp_is_vectorised_over_many_rays():
    rng = np.random.default_rng(0)
    o = rng.uniform(-20, 30, (10000, 3))
    e = rng.uniform(-20, 30, (10000, 3))
    oc, ec, v = clamp_rays(o, e, LO, HI)
    assert v.any() and (~v).any()
    assert inside_volume(oc[v], (LO, HI)).all() and inside_volume(ec[v], (LO, HI)).all()
    # Clamped points lie on the original segment, in order O <= O' <= E' <= E.
    d = e - o
    length = np.linalg.norm(d, axis=1)
    s_o = np.einsum("ij,ij->i", oc - o, d)[v] / length[v] ** 2
    s_e = np.einsum("ij,ij->i", ec - o, d)[v] / length[v] ** 2
    assert (s_o >= -1e-9).all() and (s_e <= 1 + 1e-9).all() and (s_o <= s_e + 1e-9).all()
    # Inside points stay put.
    both_in = inside_volume(o, (LO, HI)) & inside_volume(e, (LO, HI))
    np.testing.assert_allclose(oc[both_in], o[both_in])
    np.testing.assert_allclose(ec[both_in], e[both_in])


def test_clamp_matches_dense_sampling_of_the_segment():
    # Independent check of the slab arithmetic: sample each segment densely and take the
    # first and last samples inside the box.
    rng = np.random.default_rng(5)
    o = rng.uniform(-10, 20, (300, 3))
    e = rng.uniform(-10, 20, (300, 3))
    oc, ec, v = clamp_rays(o, e, LO, HI)
    t = np.linspace(0.0, 1.0, 20001)
    pts = o[:, None, :] + t[None, :, None] * (e - o)[:, None, :]
    inside = np.all((pts >= LO) & (pts <= HI), axis=2)
    hits = inside.any(axis=1)
    step = np.linalg.norm(e - o, axis=1) / 20000
    # Segments that only graze the box between samples may be missed by sampling.
    assert (v[hits]).all()
    for i in np.nonzero(hits)[0]:
        first, last = np.argmax(inside[i]), len(t) - 1 - np.argmax(inside[i][::-1])
        assert np.linalg.norm(oc[i] - pts[i, first]) <= step[i] + 1e-9
        assert np.linalg.norm(ec[i] - pts[i, last]) <= step[i] + 1e-9
    assert (~hits & v).sum() <= 2


def test_volume_bounds_from_grid_config():
    grid = GridConfig((-70, 70), (-60, 60), (-4.5, 4.5), 0.5)
    lo, hi = volume_bounds(grid)
    np.testing.assert_allclose(lo, [-70, -60, -4.5])
    np.testing.assert_allclose(hi, [70, 60, 4.5])
    with pytest.raises(TypeError):
        volume_bounds(3.0)


# --- near-field L1 / AbsRel ---------------------------------------------------------

def test_near_field_inside_is_plain_error():
    o = np.array([[5.0, 5, 5]])
    q = np.array([[8.0, 5, 5]])
    p = np.array([[7.0, 5, 5]])
    l1, absrel, v = near_field_errors(o, q, p, (LO, HI))
    assert v[0]
    assert l1[0] == pytest.approx(1.0)
    assert absrel[0] == pytest.approx(1.0 / 3.0)


def test_near_field_both_beyond_volume_gives_zero():
    # Q at 20 m, P at 30 m: both clamp to the exit at x = 10.
    o = np.array([[5.0, 5, 5]])
    l1, absrel, v = near_field_errors(o, np.array([[25.0, 5, 5]]), np.array([[35.0, 5, 5]]),
                                      (LO, HI))
    assert v[0] and l1[0] == pytest.approx(0.0) and absrel[0] == pytest.approx(0.0)


def test_near_field_one_beyond_volume():
    # Q at x = 25 clamps to x = 10; P at x = 7: |P'Q'| = 3, AbsRel = 3 / |OQ| = 3 / 20.
    o = np.array([[5.0, 5, 5]])
    l1, absrel, v = near_field_errors(o, np.array([[25.0, 5, 5]]), np.array([[7.0, 5, 5]]),
                                      (LO, HI))
    assert l1[0] == pytest.approx(3.0)
    assert absrel[0] == pytest.approx(0.15)


def test_near_field_origin_outside():
    # O at x = -10, Q at x = 4, P at x = 12 (clamped to 10): |P'Q'| = 6, |OQ| = 14.
    o = np.array([[-10.0, 5, 5]])
    l1, absrel, v = near_field_errors(o, np.array([[4.0, 5, 5]]), np.array([[12.0, 5, 5]]),
                                      (LO, HI))
    assert l1[0] == pytest.approx(6.0)
    assert absrel[0] == pytest.approx(6.0 / 14.0)
    # P stops before the volume (x = -3): P' is the entry point x = 0, |P'Q'| = 4.
    l1, _, v = near_field_errors(o, np.array([[4.0, 5, 5]]), np.array([[-3.0, 5, 5]]), (LO, HI))
    assert v[0] and l1[0] == pytest.approx(4.0)


def test_near_field_invalid_rays():
    o = np.array([[-5.0, -5, 5], [5, 5, 5], [5, 5, 5]])
    q = np.array([[-1.0, 20, 5], [6, 5, 5], [5, 5, 5]])  # misses; fine; zero length
    p = np.array([[-1.0, 20, 5], [np.nan, np.nan, np.nan], [5, 5, 5]])  # ; no prediction; ;
    l1, absrel, v = near_field_errors(o, q, p, (LO, HI))
    assert not v.any()
    assert np.isnan(l1).all() and np.isnan(absrel).all()


# --- Chamfer ------------------------------------------------------------------------

def test_chamfer_hand_computed():
    gt = np.array([[0.0, 0, 0], [2, 0, 0]])
    pred = np.array([[0.0, 1, 0]])
    # gt -> pred: 1 and 5, mean 3; pred -> gt: 1; d = 3/2 + 1/2 = 2.
    assert chamfer_distance(pred, gt) == pytest.approx(2.0)
    assert chamfer_distance(gt, gt) == 0.0
    # Symmetric by definition.
    assert chamfer_distance(gt, pred) == pytest.approx(2.0)


def test_chamfer_unequal_sizes():
    gt = np.array([[0.0, 0, 0]])
    pred = np.array([[1.0, 0, 0], [3, 0, 0]])
    # gt -> pred: 1; pred -> gt: (1 + 9) / 2 = 5; d = 0.5 + 2.5 = 3.
    assert chamfer_distance(pred, gt) == pytest.approx(3.0)


def test_chamfer_empty_clouds_are_nan():
    pts = np.ones((3, 3))
    assert math.isnan(chamfer_distance(np.zeros((0, 3)), pts))
    assert math.isnan(chamfer_distance(pts, np.zeros((0, 3))))
    assert math.isnan(chamfer_distance(np.zeros((0, 3)), np.zeros((0, 3))))
    assert math.isnan(chamfer_distance(np.full((2, 3), np.nan), pts))  # nothing finite


def test_chamfer_near_field_keeps_inside_points_only():
    gt = np.array([[1.0, 1, 1], [50, 1, 1]])
    pred = np.array([[1.0, 2, 1], [-40, 1, 1]])
    # Inside: gt (1,1,1), pred (1,2,1): d = 0.5 + 0.5 = 1.
    assert chamfer_near_field(pred, gt, (LO, HI)) == pytest.approx(1.0)
    assert math.isnan(chamfer_near_field(np.array([[-40.0, 1, 1]]), gt, (LO, HI)))


def test_chamfer_is_fast_for_100k_points():
    rng = np.random.default_rng(1)
    a = rng.uniform(-70, 70, (100_000, 3))
    b = a + rng.normal(0, 0.05, a.shape)
    t0 = time.perf_counter()
    d = chamfer_distance(a, b)
    elapsed = time.perf_counter() - t0
    assert 0 < d < 0.05
    assert elapsed < 5.0, f"100k x 100k Chamfer took {elapsed:.2f} s"


# --- accumulation and the table -----------------------------------------------------

def test_time_key():
    assert time_key(0.2) == "0.2"
    assert time_key(0.2 * 3) == "0.6"
    assert time_key(1) == "1.0"
    assert time_key(3.0) == "3.0"
    assert time_key(0.25) == "0.25"


def test_pooled_accumulator_per_ray_and_per_sample_means():
    acc = MetricAccumulator([0.5, 1.0], protocol="pooled")
    box = (LO, HI)
    o = np.array([5.0, 5, 5])
    # Sample 1: step 0 has errors 1 and 3 (|OQ| = 2 and 4), step 1 has error 0.
    t = np.array([0, 0, 1])
    q = o + np.array([[2.0, 0, 0], [0, 4, 0], [0, 0, 3]])
    p = o + np.array([[3.0, 0, 0], [0, 1, 0], [0, 0, 3]])
    acc.add_sample(t, np.tile(o, (3, 1)), q, p, box)
    # Sample 2: one ray in step 0 with error 2 (|OQ| = 4), one ray in step 1 missing the volume.
    t2 = np.array([0, 1])
    o2 = np.array([o, [-5.0, -5, 5]])
    q2 = np.array(o + [[4.0, 0, 0]]).tolist() + [[-1.0, 20, 5]]
    p2 = np.array(o + [[2.0, 0, 0]]).tolist() + [[-1.0, 20, 5]]
    acc.add_sample(t2, o2, np.array(q2), np.array(p2), box)
    s = acc.summary()
    assert list(s) == ["0.5", "1.0", "mean"]
    assert s["0.5"]["l1"] == pytest.approx((1 + 3 + 2) / 3)
    assert s["0.5"]["absrel"] == pytest.approx((1 / 2 + 3 / 4 + 2 / 4) / 3)
    assert s["0.5"]["rays"] == 3 and s["0.5"]["rays_total"] == 3
    assert s["1.0"]["l1"] == pytest.approx(0.0)
    assert s["1.0"]["rays"] == 1 and s["1.0"]["rays_outside"] == 1 and s["1.0"]["rays_total"] == 2
    # Chamfer per sample: sample 1 step 0: gt {(7,5,5), (5,9,5)}, pred {(8,5,5), (5,6,5)}:
    #   gt->pred min^2: 1, 9 (nearest to (5,9,5) is (5,6,5)) -> mean 5;
    #   pred->gt: 1, 5 (nearest to (5,6,5) is (7,5,5)) -> mean 3; d = 5/2 + 3/2 = 4.
    # sample 2 step 0: gt (9,5,5), pred (7,5,5): d = 4/2 + 4/2 = 4. Mean over samples = 4.
    assert s["0.5"]["chamfer"] == pytest.approx(4.0)
    assert s["0.5"]["chamfer_near_field"] == pytest.approx(4.0)
    assert s["0.5"]["samples"] == 2
    # Step 1: sample 1 d = 0; sample 2: the lone pred and gt coincide outside the box: vanilla 0,
    # near-field has no points -> NaN, counted.
    assert s["1.0"]["chamfer"] == pytest.approx(0.0)
    assert s["1.0"]["samples"] == 2
    assert s["1.0"]["chamfer_near_field"] == pytest.approx(0.0)
    assert s["1.0"]["samples_near_field"] == 1 and s["1.0"]["samples_no_chamfer_near_field"] == 1
    assert s["mean"]["l1"] == pytest.approx(((1 + 3 + 2) / 3 + 0.0) / 2)
    assert s["mean"]["rays"] == 4 and s["mean"]["rays_outside"] == 1


def test_accumulator_no_prediction_rays_and_empty_steps():
    acc = MetricAccumulator([0.2, 0.4, 0.6])
    o = np.full((2, 3), 5.0)
    q = np.array([[6.0, 5, 5], [5, 7, 5]])
    p = np.array([[np.nan] * 3, [np.nan] * 3])
    acc.add_sample(np.array([0, 0]), o, q, p, (LO, HI))
    s = acc.summary()
    assert s["0.2"]["rays_no_prediction"] == 2 and s["0.2"]["rays"] == 0
    assert math.isnan(s["0.2"]["l1"]) and math.isnan(s["0.2"]["chamfer"])
    assert s["0.2"]["samples_no_chamfer"] == 1
    assert math.isnan(s["0.4"]["l1"]) and s["0.4"]["rays_total"] == 0
    assert math.isnan(s["mean"]["l1"])
    with pytest.raises(ValueError, match="t_index"):
        acc.add_sample(np.array([3]), o[:1], q[:1], q[:1], (LO, HI))


def test_paper_clamp_has_the_authors_2cm_tolerance():
    o = np.full((3, 3), 5.0)
    e = np.array([[10.015, 5, 5], [10.03, 5, 5], [5, 5, -0.019]])
    _, ec, valid = paper_clamp(o, e, (LO, HI))
    assert valid.all()
    np.testing.assert_allclose(ec, [[10.015, 5, 5], [10.0, 5, 5], [5, 5, -0.019]])
    # The plain clamp has no tolerance.
    np.testing.assert_allclose(clamp_rays(o, e, LO, HI)[1], [[10, 5, 5], [10, 5, 5], [5, 5, 0]])


def test_paper_protocol_per_frame_then_over_frames():
    """Every number below is worked out by hand from the definitions in metrics.py."""
    acc = MetricAccumulator([0.5, 1.0])  # protocol="paper" is the default
    box = (LO, HI)
    o = [5.0, 5, 5]
    # Frame A (sample 1, step 0), origin O = (5, 5, 5):
    rays_a = [  # (Q, P)
        ([7, 5, 5], [8, 5, 5]),        # |P'Q'| = 1, |O'Q'| = 2
        ([5, 9, 5], [5, 6, 5]),        # 3, |O'Q'| = 4
        ([5, 25, 5], [5, 8, 5]),       # Q clamped to (5, 10, 5): 2, |O'Q'| = 5 (not 20)
        ([5, 10.01, 5], [5, 9, 5]),    # Q within 2 cm of the face stays: 1.01, |O'Q'| = 5.01
        ([5.005, 5, 5], [5.005, 5, 5]),  # 5 mm long: not a ray of the frame at all
    ]
    # Frame B (sample 1, step 1): one exact ray and one the clamp drops (its segment
    # misses the volume), which still counts in the divisor: L1 = 0 / 2.
    rays_b = [([5, 5, 8], [5, 5, 8]), ([-1, 20, 5], [-1, 20, 5])]
    q = np.array([r[0] for r in rays_a + rays_b], float)
    p = np.array([r[1] for r in rays_a + rays_b], float)
    origins = np.array([o] * 6 + [[-5.0, -5, 5]])
    acc.add_sample(np.array([0] * 5 + [1] * 2), origins, q, p, box)
    # Frame C (sample 2, step 0): 2 / 4 and a prediction on the face z = 10 (escaped),
    # |P'Q'| = 0.5 over |O'Q'| = 4.5.
    q2 = np.array([[9.0, 5, 5], [5, 5, 9.5]])
    p2 = np.array([[7.0, 5, 5], [5, 5, 10]])
    acc.add_sample(np.array([0, 0]), np.array([o, o]), q2, p2, box)
    s = acc.summary()
    l1_a, l1_b, l1_c = (1 + 3 + 2 + 1.01) / 4, 0.0, (2 + 0.5) / 2
    absrel_a = (1 / 2 + 3 / 4 + 2 / 5 + 1.01 / 5.01) / 4
    absrel_c = (2 / 4 + 0.5 / 4.5) / 2
    assert s["0.5"]["frames"] == 2 and s["1.0"]["frames"] == 1
    assert s["0.5"]["l1"] == pytest.approx((l1_a + l1_c) / 2)
    assert s["0.5"]["absrel"] == pytest.approx((absrel_a + absrel_c) / 2)
    assert s["1.0"]["l1"] == pytest.approx(l1_b) and s["1.0"]["rays_outside"] == 1
    # "mean": every frame of every step weighs the same (the paper's "1 s" figure).
    assert s["mean"]["l1"] == pytest.approx((l1_a + l1_b + l1_c) / 3)
    assert s["mean"]["absrel"] == pytest.approx((absrel_a + 0.0 + absrel_c) / 3)
    assert s["mean"]["frames"] == 3
    # Escaped: one of the 7 predicted rays of step 0 (the one on the face).
    assert s["0.5"]["rays_escaped"] == 1 and s["0.5"]["escaped"] == pytest.approx(1 / 7)
    # Near-field Chamfer of frame C leaves out the escaped point on the face:
    # gt (9,5,5) -> (7,5,5): 4; gt (5,5,9.5) -> (7,5,5): 24.25; pred (7,5,5) -> (9,5,5): 4.
    # d = (4 + 24.25) / 4 + 4 / 2 = 9.0625.
    assert chamfer_near_field(p2, q2, box) == pytest.approx(9.0625)
    # The pooled protocol differs on the same rays: ray means, |OQ| in AbsRel, no tolerance.
    pooled = MetricAccumulator([0.5, 1.0], protocol="pooled")
    pooled.add_sample(np.array([0] * 5 + [1] * 2), origins, q, p, box)
    pooled.add_sample(np.array([0, 0]), np.array([o, o]), q2, p2, box)
    assert pooled.summary()["0.5"]["l1"] == pytest.approx((1 + 3 + 2 + 1 + 0 + 2 + 0.5) / 7)


def test_escaped_and_near_field_inside_do_not_depend_on_rounding():
    # Points on a face, a hair inside or outside it (float rounding), all count as
    # escaped and none is inside for the near-field Chamfer distance, in either precision.
    face = np.array([[10.0, 5, 5], [10.0 - 1e-6, 5, 5], [10.0 + 1e-6, 5, 5],
                     [np.float32(10.0) - np.float32(1e-6), 5, 5]])
    assert escaped_rays(face, (LO, HI)).all()
    assert not inside_volume(face, (LO, HI), margin=1e-3).any()
    gt = np.array([[9.0, 5, 5]])
    assert math.isnan(chamfer_near_field(face, gt, (LO, HI)))
    assert not escaped_rays(np.array([[9.99, 5, 5], [np.nan] * 3]), (LO, HI)).any()


def test_format_table_side_by_side():
    model = {"1.0": {"l1": 1.4, "absrel": 0.1037, "chamfer_near_field": 1.41, "chamfer": 2.81}}
    rt = {"1.0": {"l1": 1.5, "absrel": 0.1473, "chamfer_near_field": 0.54, "chamfer": float("nan")}}
    table = format_table({"model": model, "ray tracing": rt})
    lines = table.splitlines()
    assert lines[0].startswith("| horizon (s) | L1 (m) model | L1 (m) ray tracing "
                               "| AbsRel (%) model")
    assert lines[2] == "| 1.0 | 1.40 | 1.50 | 10.37 | 14.73 | 1.41 | 0.54 | 2.81 | n/a |"
    table = format_table({"model": model}, keys=["1.0", "mean"], metrics=["l1"])
    assert table.splitlines()[-1] == "| mean | - |"
