"""
The fast evaluation path gives exactly the reference figures.

Chamfer distances (pykdtree, shared real trees, near field from the same queries) are
checked against plain scipy cKDTree computations, the numba clamp against the array
version of the slab method it replaced, and the nearest-angle baseline against cKDTree.
"""
import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from occ_forecast_ros.evaluation import metrics
from occ_forecast_ros.evaluation.baseline import nearest_angle_ranges
from occ_forecast_ros.evaluation.accumulator import MetricAccumulator, json_safe
from occ_forecast_ros.evaluation.metrics import (NEAR_FIELD_MARGIN_M, PAPER_BOX_TOLERANCE_M,
                                                 chamfer_distance, chamfer_near_field, clamp_rays,
                                                 inside_volume, paper_clamp)

LO = np.array([-10.0, -8.0, -2.0])
HI = np.array([10.0, 8.0, 3.0])


def reference_chamfer(pred, gt):
    """Return the former chamfer_distance: cKDTree both ways, distances squared."""
    a = pred[np.isfinite(pred).all(axis=1)]
    b = gt[np.isfinite(gt).all(axis=1)]
    if len(a) == 0 or len(b) == 0:
        return math.nan
    d_ba, _ = cKDTree(a).query(b, k=1)
    d_ab, _ = cKDTree(b).query(a, k=1)
    return float(0.5 * np.mean(d_ba ** 2) + 0.5 * np.mean(d_ab ** 2))


def reference_near_field(pred, gt):
    a = pred[np.isfinite(pred).all(axis=1)]
    b = gt[np.isfinite(gt).all(axis=1)]
    return reference_chamfer(a[inside_volume(a, (LO, HI), NEAR_FIELD_MARGIN_M)],
                             b[inside_volume(b, (LO, HI), NEAR_FIELD_MARGIN_M)])


def reference_clamp(o, e, lower, upper):
    """Return the former array version of clamp_rays (slab method)."""
    lower = lower.reshape(1, 3)
    upper = upper.reshape(1, 3)
    d = e - o
    parallel = d == 0.0
    in_slab = (o >= lower) & (o <= upper)
    safe_d = np.where(parallel, 1.0, d)
    t_a = (lower - o) / safe_d
    t_b = (upper - o) / safe_d
    t_lo = np.where(parallel, np.where(in_slab, -np.inf, np.inf), np.minimum(t_a, t_b))
    t_hi = np.where(parallel, np.where(in_slab, np.inf, -np.inf), np.maximum(t_a, t_b))
    t_near = np.maximum(t_lo.max(axis=1), 0.0)
    t_far = np.minimum(t_hi.min(axis=1), 1.0)
    valid = np.isfinite(o).all(axis=1) & np.isfinite(e).all(axis=1) & (t_near <= t_far)
    t_near = np.where(valid, t_near, 0.0)
    t_far = np.where(valid, t_far, 0.0)
    with np.errstate(invalid="ignore"):  # inf * 0 on the rows with an infinite end
        o_c = np.clip(o + t_near[:, None] * d, lower, upper)
        e_c = np.clip(o + t_far[:, None] * d, lower, upper)
    o_c[~valid] = np.nan
    e_c[~valid] = np.nan
    return o_c, e_c, valid


def reference_paper_clamp(o, e):
    o_c, e_c, _ = reference_clamp(o, e, LO, HI)
    o_near = inside_volume(o, (LO, HI), -PAPER_BOX_TOLERANCE_M)
    e_near = inside_volume(e, (LO, HI), -PAPER_BOX_TOLERANCE_M)
    o_c = np.where(o_near[:, None], o, o_c)
    e_c = np.where(e_near[:, None], e, e_c)
    valid = np.isfinite(o_c).all(axis=1) & np.isfinite(e_c).all(axis=1)
    o_c[~valid] = np.nan
    e_c[~valid] = np.nan
    return o_c, e_c, valid


def hard_segments(rng, n):
    """Return segments with the awkward cases: on faces, parallel to axes, zero length, NaN, inf."""
    o = rng.uniform(-15, 15, (n, 3))
    e = rng.uniform(-15, 15, (n, 3))
    k = n // 8
    o[:k, 0] = LO[0]                      # origin on a face
    e[k:2 * k, 1] = o[k:2 * k, 1]         # parallel to the y slab
    e[2 * k:3 * k] = o[2 * k:3 * k]       # zero length
    e[3 * k:4 * k, 2] = HI[2] + rng.uniform(-0.03, 0.03, k)  # near the top face
    o[4 * k:4 * k + 5, 1] = np.nan
    e[4 * k + 5:4 * k + 10, 2] = np.inf
    return np.round(o, 2), np.round(e, 2)  # rounded: many exact hits of faces and slabs


def test_clamp_kernels_match_the_array_version_bit_for_bit():
    o, e = hard_segments(np.random.default_rng(1), 4000)
    for got, want in ((clamp_rays(o, e, LO, HI), reference_clamp(o, e, LO, HI)),
                      (paper_clamp(o, e, (LO, HI)), reference_paper_clamp(o, e))):
        for a, b in zip(got, want):
            np.testing.assert_array_equal(a, b)


def clouds(rng, n_pred, n_gt):
    """Return a real cloud partly outside the volume and a prediction near it, some on faces."""
    gt = rng.uniform(-14, 14, (n_gt, 3))
    pred = gt[rng.integers(0, n_gt, n_pred)] + rng.normal(0, 0.3, (n_pred, 3))
    pred[: n_pred // 10, 0] = HI[0]  # escaped rays end on a face
    pred[n_pred // 10: n_pred // 10 + 3] = np.nan
    return np.round(pred, 3), np.round(gt, 3)  # rounded: ties between neighbours


@pytest.mark.parametrize("seed", range(4))
def test_chamfer_is_the_ckdtree_figure_exactly(seed):
    rng = np.random.default_rng(seed)
    pred, gt = clouds(rng, 3000, 2500)
    assert chamfer_distance(pred, gt) == reference_chamfer(pred, gt)
    assert chamfer_near_field(pred, gt, (LO, HI)) == reference_near_field(pred, gt)


def test_accumulator_with_shared_real_trees_matches_reference_per_frame():
    rng = np.random.default_rng(7)
    times = (0.5, 1.0)
    accs = [MetricAccumulator(times) for _ in range(3)]
    frames = [clouds(rng, 2000 + 100 * k, 1800) for k in range(len(times))]
    gt = np.concatenate([g for _, g in frames])
    t_index = np.repeat(np.arange(len(times)), [len(g) for _, g in frames])
    origins = np.zeros_like(gt)
    for m, acc in enumerate(accs):  # three methods scored against the same real cloud
        preds = [p[:len(g)] + 0.1 * m for p, g in frames]
        acc.add_sample(t_index, origins, gt, np.concatenate(preds), (LO, HI))
        row = acc.summary()
        for k, key in enumerate(acc.keys):
            g = frames[k][1]
            assert row[key]["chamfer"] == reference_chamfer(preds[k], g)
            assert row[key]["chamfer_near_field"] == reference_near_field(preds[k], g)


def test_near_field_of_clouds_entirely_inside_is_the_vanilla_figure():
    rng = np.random.default_rng(3)
    gt = rng.uniform(-1, 1, (500, 3))
    pred = gt + rng.normal(0, 0.05, gt.shape)
    assert chamfer_near_field(pred, gt, (LO, HI)) == chamfer_distance(pred, gt)
    assert chamfer_distance(pred[:1], gt[:1]) == reference_chamfer(pred[:1], gt[:1])


def test_nearest_angle_ranges_match_ckdtree():
    rng = np.random.default_rng(5)
    past = rng.uniform(-20, 20, (5000, 3))
    origin = np.array([0.5, -0.2, 0.1])
    ends = rng.uniform(-20, 20, (3000, 3))
    ends[:3] = origin  # zero-length rays
    v = past - origin
    r = np.linalg.norm(v, axis=1)
    u = ends - origin
    q = np.linalg.norm(u, axis=1)
    ok = q > 0
    want = np.full(len(ends), np.nan)
    want[ok] = r[cKDTree(v / r[:, None]).query(u[ok] / q[ok, None], k=1)[1]]
    np.testing.assert_array_equal(nearest_angle_ranges(past, origin, ends), want)


def test_real_cloud_cache_matches_by_content():
    cache = metrics._RealClouds(size=2)
    a = np.arange(12.0).reshape(4, 3)
    first = cache.get(a, (LO, HI))
    assert cache.get(a.copy(), (LO, HI)) is first
    assert cache.get(a + 1.0, (LO, HI)) is not first
    assert cache.get(a, (LO - 1.0, HI)) is not first  # another volume, another mask


def fresh_caches(monkeypatch):
    """Give metrics empty shared caches: every figure computed from scratch."""
    monkeypatch.setattr(metrics, "_REAL_CLOUDS", metrics._RealClouds())
    monkeypatch.setattr(metrics, "_REAL_RAYS", metrics._LastRays())


def mixed_methods(rng, n_frames=2, n_rays=2500):
    """
    Return (t_index, origins, real ends, {name: predicted points}) of one sample.

    "mixed" takes, ray by ray, the point of "near" or of "far" (as "model + past
    returns" takes the ray tracing's or the model's), with a few rays of neither.
    """
    gt = np.round(rng.uniform(-14, 14, (n_frames * n_rays, 3)), 3)
    t_index = np.repeat(np.arange(n_frames), n_rays)
    origins = np.zeros_like(gt)
    near = np.round(gt + rng.normal(0, 0.05, gt.shape), 3)
    far = np.round(gt + rng.normal(0, 1.0, gt.shape), 3)
    far[:: 7, 0] = HI[0]  # escaped rays on a face
    near[5:9] = np.nan
    pick = rng.random(len(gt)) < 0.7
    mixed = np.where(pick[:, None], near, far)
    return t_index, origins, gt, {"near": near, "far": far, "mixed": mixed}


@pytest.mark.parametrize("seed", range(3))
def test_reused_queries_give_the_reference_chamfer(seed, monkeypatch):
    fresh_caches(monkeypatch)
    rng = np.random.default_rng(seed)
    t_index, origins, gt, preds = mixed_methods(rng)
    if seed == 2:  # a point of neither method: nothing to reuse on that frame
        preds["mixed"][3] += 0.5
    for name, pred in preds.items():  # the mixed method last, as evaluate scores it
        acc = MetricAccumulator((0.5, 1.0))
        acc.add_sample(t_index, origins, gt, pred, (LO, HI))
        row = acc.summary()
        for k, key in enumerate(acc.keys):
            sel = t_index == k
            assert row[key]["chamfer"] == reference_chamfer(pred[sel], gt[sel]), name
            assert row[key]["chamfer_near_field"] == reference_near_field(pred[sel], gt[sel])


@pytest.mark.parametrize("protocol", ["paper", "pooled"])
@pytest.mark.parametrize("interleaved", [False, True])
def test_shared_real_rays_give_the_figures_of_a_fresh_start(protocol, interleaved, monkeypatch):
    rng = np.random.default_rng(11)
    t_index, origins, gt, preds = mixed_methods(rng, n_frames=3, n_rays=800)
    origins = rng.uniform(-12, 12, gt.shape)  # some outside the volume
    if interleaved:  # rays not in frame order: the frames are masks, not slices
        t_index = np.tile(np.arange(3), 800)
    times = (0.2, 0.4, 0.6)
    shared = {}
    fresh_caches(monkeypatch)
    for name, pred in preds.items():  # one method after the other, caches shared
        acc = MetricAccumulator(times, protocol)
        acc.add_sample(t_index, origins, gt, pred, (LO, HI))
        shared[name] = acc.summary()
    for name, pred in preds.items():
        fresh_caches(monkeypatch)  # every method on its own: the figures as computed alone
        acc = MetricAccumulator(times, protocol)
        acc.add_sample(t_index, origins, gt, pred, (LO, HI))
        assert json_safe(acc.summary()) == json_safe(shared[name])  # NaN as None


def test_frame_rows_are_slices_in_frame_order_and_masks_otherwise():
    from occ_forecast_ros.core.rays import frame_rows
    t = np.array([0, 0, 1, 1, 1, 3])
    assert frame_rows(t) == [(0, slice(0, 2)), (1, slice(2, 5)), (3, slice(5, 6))]
    shuffled = np.array([1, 0, 1, 0])
    rows = frame_rows(shuffled)
    assert [k for k, _ in rows] == [0, 1]
    np.testing.assert_array_equal(rows[0][1], shuffled == 0)
    assert frame_rows(np.zeros(0, np.int64)) == []


def reference_paper_ray_errors(o, q, p):
    """Return the former paper_ray_errors: the scored rows gathered, then measured."""
    has_pred = np.isfinite(p).all(axis=1)
    counted = (np.linalg.norm(q - o, axis=1) > metrics.MIN_RAY_LENGTH_M) & has_pred
    o_c, q_c, q_valid = reference_paper_clamp(o, q)
    _, p_c, p_valid = reference_paper_clamp(o, np.where(has_pred[:, None], p, o))
    p_c = np.where(p_valid[:, None], p_c, o_c)
    clamped_length = np.linalg.norm(q_c - o_c, axis=1)
    scored = counted & q_valid & (np.nan_to_num(clamped_length) > metrics.MIN_RAY_LENGTH_M)
    l1 = np.full(len(o), np.nan)
    absrel = np.full(len(o), np.nan)
    l1[scored] = np.linalg.norm(p_c[scored] - q_c[scored], axis=1)
    absrel[scored] = l1[scored] / clamped_length[scored]
    return l1, absrel, counted, scored


def test_paper_ray_errors_match_the_former_version_bit_for_bit():
    rng = np.random.default_rng(4)
    o, q = hard_segments(rng, 4000)
    p = o + rng.uniform(0, 1.5, (len(o), 1)) * (q - o)  # short, exact and long depths
    p[::11] = np.nan
    for got, want in zip(metrics.paper_ray_errors(o, q, p, (LO, HI)),
                         reference_paper_ray_errors(o, q, p)):
        np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_row_norms_and_rows_all_are_numpys_bit_for_bit(dtype):
    from occ_forecast_ros.core.rays import finite_rows, row_norms, rows_all
    rng = np.random.default_rng(6)
    scale = rng.choice([1e-3, 1.0, 30.0, 1e3], size=(200_000, 4))
    v = (rng.normal(size=(200_000, 4)) * scale).astype(dtype)
    v[:5, 1] = [np.nan, np.inf, -np.inf, 0.0, -0.0]
    for rows in (v[:, :3], np.ascontiguousarray(v[:, 1:])):  # strided and contiguous
        np.testing.assert_array_equal(row_norms(rows), np.linalg.norm(rows, axis=1))
        assert row_norms(rows).dtype == np.linalg.norm(rows, axis=1).dtype
        np.testing.assert_array_equal(finite_rows(rows), np.isfinite(rows).all(axis=1))
        np.testing.assert_array_equal(rows_all(rows > 0), (rows > 0).all(axis=1))


def test_inside_volume_is_the_box_test_of_every_axis():
    o, e = hard_segments(np.random.default_rng(8), 4000)
    for margin in (0.0, NEAR_FIELD_MARGIN_M, -PAPER_BOX_TOLERANCE_M):
        want = np.all((e >= LO + margin) & (e <= HI - margin), axis=1)
        np.testing.assert_array_equal(inside_volume(e, (LO, HI), margin), want)
