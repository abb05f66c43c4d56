"""Renderer: compiled path vs the PyTorch reference, finite differences, edge cases."""
from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from occ_forecast_ros.config import GridConfig
from occ_forecast_ros.core.render import (
    MEDIAN_EARLY_STOP_EPS, OCCUPIED_SIGMA, RenderResult, depth_loss, occupancy_probability,
    ray_visibility, render)
from occ_forecast_ros.core.render.reference import render_reference
from occ_forecast_ros.core.voxelize import voxelize

SMALL = GridConfig((-4.0, 4.0), (-3.0, 3.0), (-1.0, 1.0), 0.25)  # X=32, Y=24, Z=8
TINY = GridConfig((-1.0, 1.0), (-0.75, 0.75), (-0.5, 0.5), 0.25)  # X=8, Y=6, Z=4
# A reduced grid around the KITTI sensor, so the reference stays fast.
SCAN_GRID = GridConfig((-25.6, 25.6), (-25.6, 25.6), (-3.2, 1.6), 0.4)  # 128 x 128 x 12


def random_rays(grid, b, r, n_t, dtype, seed, spread=1.4):
    """Rays with origins inside and outside the grid, some missing it, some padded."""
    gen = torch.Generator().manual_seed(seed)
    half = torch.tensor([(hi - lo) / 2 for lo, hi in (grid.x_range, grid.y_range, grid.z_range)],
                        dtype=dtype)
    centre = torch.tensor([(hi + lo) / 2 for lo, hi in (grid.x_range, grid.y_range, grid.z_range)],
                          dtype=dtype)
    o = centre + (torch.rand(b, r, 3, generator=gen, dtype=dtype) * 2 - 1) * half * spread
    e = centre + (torch.rand(b, r, 3, generator=gen, dtype=dtype) * 2 - 1) * half * spread
    t = torch.randint(0, n_t, (b, r), generator=gen)
    valid = torch.rand(b, r, generator=gen) > 0.1
    return o, e, t, valid


def random_sigma(grid, b, n_t, dtype, seed, scale=1.0):
    gen = torch.Generator().manual_seed(seed)
    s = torch.rand(b, n_t, *grid.shape_zyx, generator=gen, dtype=dtype) * scale
    s[torch.rand(s.shape, generator=gen) < 0.3] = 0.0  # empty voxels take the fast path
    return s


def kitti_rays(kitti_dir, every=60):
    scan = np.fromfile(kitti_dir / "velodyne" / "000000.bin", np.float32).reshape(-1, 4)
    ends = torch.from_numpy(np.ascontiguousarray(scan[::every, :3]))
    return scan, ends[None], torch.zeros_like(ends)[None]


def grads(depth, sigma, weights):
    g, = torch.autograd.grad((depth * weights).sum(), sigma)
    return g


def assert_close_scaled(actual, expected, rtol):
    """Assert |a - e| <= rtol * max|e| elementwise (gradients hold many exact zeros)."""
    scale = expected.abs().max().item()
    err = (actual.double() - expected.double()).abs().max().item()
    assert err <= rtol * max(scale, 1e-12), f"max error {err:.3g} > {rtol} * {scale:.3g}"


# ------------------------------------------------------------------ fast vs reference

@pytest.mark.parametrize("dtype,depth_rtol,grad_rtol", [(torch.float64, 1e-5, 1e-4),
                                                        (torch.float32, 1e-4, 1e-3)])
@pytest.mark.parametrize("n_t", [1, 3])
def test_matches_reference_on_random_grids(dtype, depth_rtol, grad_rtol, n_t):
    sigma = random_sigma(SMALL, 2, n_t, dtype, seed=1).requires_grad_()
    o, e, t, valid = random_rays(SMALL, 2, 300, 3, dtype, seed=2)
    res = render(sigma, o, e, t, valid, SMALL)
    sigma64 = sigma.detach().double().requires_grad_()
    ref = render_reference(sigma64, o.double(), e.double(), t, valid, SMALL)
    assert torch.equal(res.valid, ref["valid"])
    assert 200 < int(res.valid.sum()) < 600  # a mix of hits, misses and padding
    assert res.depth.dtype == dtype
    for key in ("depth", "median", "target", "d_exit"):
        torch.testing.assert_close(getattr(res, key).double(), ref[key].detach(),
                                   rtol=depth_rtol, atol=depth_rtol)
    w = torch.randn(2, 300, dtype=torch.float64, generator=torch.Generator().manual_seed(3))
    g_fast = grads(res.depth, sigma, w.to(dtype))
    g_ref = grads(ref["depth"], sigma64, w)
    assert_close_scaled(g_fast, g_ref, grad_rtol)
    assert g_fast[~torch.isfinite(g_fast)].numel() == 0


def test_gradcheck_finite_differences_fast_and_reference():
    sigma = random_sigma(TINY, 1, 2, torch.float64, seed=4, scale=2.0).requires_grad_()
    o, e, t, valid = random_rays(TINY, 1, 40, 2, torch.float64, seed=5)
    assert torch.autograd.gradcheck(
        lambda s: render(s, o, e, t, valid, TINY).depth, (sigma,), eps=1e-6, atol=1e-6)
    assert torch.autograd.gradcheck(
        lambda s: render_reference(s, o, e, t, valid, TINY)["depth"], (sigma,), eps=1e-6,
        atol=1e-6, fast_mode=True)


@pytest.mark.parametrize("dtype,depth_rtol,grad_rtol", [(torch.float64, 1e-5, 1e-4),
                                                        (torch.float32, 1e-4, 1e-3)])
def test_matches_reference_on_real_scan_rays(kitti_dir, dtype, depth_rtol, grad_rtol):
    scan, ends, origins = kitti_rays(kitti_dir)
    pts = np.concatenate([scan[:, :3], np.zeros((len(scan), 1), np.float32)], axis=1)
    occ = voxelize([pts], 1, SCAN_GRID)
    # Translucent returns over a faint background: every voxel on a ray gets a gradient.
    sigma = (occ * 1.5 + 0.01).to(dtype).requires_grad_()
    r = ends.shape[1]
    t = torch.zeros(1, r, dtype=torch.int64)
    valid = torch.ones(1, r, dtype=torch.bool)
    res = render(sigma, origins.to(dtype), ends.to(dtype), t, valid, SCAN_GRID)
    sigma64 = sigma.detach().double().requires_grad_()
    ref = render_reference(sigma64, origins.double(), ends.double(), t, valid, SCAN_GRID)
    assert bool(res.valid.all())
    torch.testing.assert_close(res.depth.double(), ref["depth"].detach(), rtol=depth_rtol,
                               atol=depth_rtol)
    torch.testing.assert_close(res.target.double(), ref["target"], rtol=depth_rtol,
                               atol=depth_rtol)
    torch.testing.assert_close(res.median.double(), ref["median"], rtol=depth_rtol,
                               atol=depth_rtol)
    w = torch.rand(1, r, dtype=torch.float64, generator=torch.Generator().manual_seed(6))
    assert_close_scaled(grads(res.depth, sigma, w.to(dtype)), grads(ref["depth"], sigma64, w),
                        grad_rtol)


def test_real_scan_finite_differences(kitti_dir):
    """Central differences on voxels that real rays cross, against the fast gradient."""
    scan, ends, origins = kitti_rays(kitti_dir, every=400)
    pts = np.concatenate([scan[:, :3], np.zeros((len(scan), 1), np.float32)], axis=1)
    sigma = (voxelize([pts], 1, SCAN_GRID) * 1.5 + 0.01).double().requires_grad_()
    r = ends.shape[1]
    args = (origins.double(), ends.double(), torch.zeros(1, r, dtype=torch.int64),
            torch.ones(1, r, dtype=torch.bool), SCAN_GRID)
    w = torch.rand(1, r, dtype=torch.float64, generator=torch.Generator().manual_seed(7))
    g = grads(render(sigma, *args).depth, sigma, w).reshape(-1)
    picked = torch.argsort(g.abs(), descending=True)[:12].tolist() + \
        torch.nonzero(g).reshape(-1)[:: max(1, int((g != 0).sum()) // 8)].tolist()
    flat = sigma.detach().reshape(-1)
    h = 1e-6
    for i in picked:
        plus, minus = flat.clone(), flat.clone()
        plus[i] += h
        minus[i] -= h
        f = [(render(x.view(sigma.shape), *args).depth * w).sum().item() for x in (plus, minus)]
        fd = (f[0] - f[1]) / (2 * h)
        assert fd == pytest.approx(g[i].item(), rel=1e-5, abs=1e-7)


# ------------------------------------------------------------------ exact small cases

def ray(o, e, dtype=torch.float64):
    return (torch.tensor([[o]], dtype=dtype), torch.tensor([[e]], dtype=dtype),
            torch.zeros(1, 1, dtype=torch.int64), torch.ones(1, 1, dtype=torch.bool))


def uniform_depth(sigma, d):
    """Return the closed form for constant density and voxel exit distances d (voxel units)."""
    d = np.asarray(d, dtype=np.float64)
    delta = np.diff(np.concatenate([[0.0], d]))
    s = np.cumsum(sigma * delta)
    trans = np.exp(-s)
    trans_prev = np.concatenate([[1.0], trans[:-1]])
    return float(((trans_prev - trans) * d).sum() + trans[-1] * d[-1])


@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_axis_parallel_rays_in_uniform_density(axis, sign):
    grid = TINY
    n = grid.shape_zyx[::-1][axis]
    vs = grid.voxel_size
    sigma = torch.full((1, 1, *grid.shape_zyx), 0.3, dtype=torch.float64)
    o = [0.01, 0.02, 0.03]  # inside voxel boundaries are at multiples of 0.25 from lower
    e = list(o)
    e[axis] += sign * 0.6
    res = render(sigma, *ray(o, e), grid)
    lo = grid.lower[axis]
    pos = (o[axis] - lo) / vs
    # Exit distances of the voxels crossed, voxel units, from the origin.
    if sign > 0:
        d = [math.floor(pos) + 1 + k - pos for k in range(n - math.floor(pos))]
    else:
        d = [pos - math.floor(pos) + k for k in range(math.floor(pos) + 1)]
    assert res.valid.item()
    assert res.d_exit.item() == pytest.approx(d[-1] * vs, rel=1e-12)
    assert res.depth.item() == pytest.approx(uniform_depth(0.3, d) * vs, rel=1e-12)
    assert res.target.item() == pytest.approx(min(0.6, d[-1] * vs), rel=1e-12)
    # Uniform density from the origin: S(t) = 0.3 t (voxel units) reaches ln 2 at
    # t = ln 2 / 0.3 = 2.31 voxels unless the ray leaves the grid first.
    t_half = math.log(2.0) / 0.3
    expected = t_half if t_half < d[-1] else d[-1]
    assert res.median.item() == pytest.approx(expected * vs, rel=1e-12)


def test_median_depth_by_hand():
    """
    The median is where the transmittance reaches 1/2, checked by hand.

    The median is where the transmittance reaches 1/2, inside the voxel that takes it
    there; d_exit when more than half the mass escapes; the entry face of an opaque wall.
    """
    grid = TINY  # voxel 0.25 m, x boundaries at multiples of 0.25 from lower
    vs = grid.voxel_size
    sigma = torch.zeros(1, 1, *grid.shape_zyx, dtype=torch.float64)
    o, e = [0.01, 0.1, 0.1], [0.9, 0.1, 0.1]  # along +x, from 0.01 to x = 1.0 (exit)
    ix = math.floor((0.3 - grid.lower[0]) / vs)  # the voxel x in [0.25, 0.5)
    iy = math.floor((0.1 - grid.lower[1]) / vs)
    iz = math.floor((0.1 - grid.lower[2]) / vs)
    # sigma 1 per voxel length over one voxel: S = 1 > ln 2 inside it, at a depth of
    # 0.25 - 0.01 m (its entry) + ln 2 voxels.
    sigma[0, 0, iz, iy, ix] = 1.0
    res = render(sigma, *ray(o, e), grid)
    assert res.median.item() == pytest.approx(0.24 + math.log(2.0) * vs, rel=1e-12)
    # sigma 0.5: S = 0.5 < ln 2, more than half escapes: the median is the exit.
    sigma[0, 0, iz, iy, ix] = 0.5
    res = render(sigma, *ray(o, e), grid)
    assert res.median.item() == pytest.approx(res.d_exit.item(), rel=1e-12)
    # Two voxels of 0.5: S crosses ln 2 in the second, (ln 2 - 0.5) / 0.5 voxels in.
    sigma[0, 0, iz, iy, ix + 1] = 0.5
    res = render(sigma, *ray(o, e), grid)
    assert res.median.item() == pytest.approx(0.49 + (math.log(2.0) - 0.5) / 0.5 * vs,
                                              rel=1e-12)
    # An opaque wall: the median is its entry face (the expectation its exit face).
    sigma[0, 0, iz, iy, ix + 1] = 0.0
    sigma[0, 0, iz, iy, ix] = OCCUPIED_SIGMA
    res = render(sigma, *ray(o, e), grid)
    assert res.median.item() == pytest.approx(0.24, abs=1e-4)
    assert res.depth.item() == pytest.approx(0.49, abs=1e-4)
    assert res.estimate("median") is res.median and res.estimate("expected") is res.depth
    with pytest.raises(ValueError, match="'mode' is not one of median, expected"):
        res.estimate("mode")


def test_origin_outside_measures_from_the_origin():
    grid = TINY
    sigma = torch.zeros(1, 1, *grid.shape_zyx, dtype=torch.float64)
    sigma[0, 0, 2, 3, 5] = OCCUPIED_SIGMA  # the voxel x in [0.25, 0.5), y [0, 0.25), z [0, 0.25)
    o, e = [-3.0, 0.1, 0.1], [0.3, 0.1, 0.1]
    res = render(sigma, *ray(o, e), grid)
    assert res.valid.item()
    # Enters at x = -1 (2 m from the origin); the opaque voxel's far side is x = 0.5.
    assert res.depth.item() == pytest.approx(3.5, abs=1e-9)
    assert res.target.item() == pytest.approx(3.3, abs=1e-12)
    assert res.d_exit.item() == pytest.approx(4.0, abs=1e-12)
    # Empty grid: all the mass escapes at the boundary.
    res = render(torch.zeros_like(sigma), *ray(o, e), grid)
    assert res.depth.item() == pytest.approx(4.0, abs=1e-12)


def test_end_beyond_the_grid_targets_the_boundary_and_behind_is_invalid():
    grid = TINY
    sigma = torch.zeros(1, 1, *grid.shape_zyx, dtype=torch.float64)
    res = render(sigma, *ray([0.0, 0.0, 0.0], [10.0, 0.0, 0.0]), grid)
    assert res.valid.item() and res.target.item() == pytest.approx(1.0)
    assert res.d_exit.item() == pytest.approx(1.0)
    # Origin outside, pointing away from the grid: the half-line never enters it.
    res = render(sigma, *ray([3.0, 0.0, 0.0], [4.0, 0.0, 0.0]), grid)
    assert not res.valid.item()


def test_invalid_rays_zero_length_misses_and_padding():
    grid = TINY
    sigma = torch.rand(1, 1, *grid.shape_zyx, dtype=torch.float64).requires_grad_()
    o = torch.tensor([[[0.1, 0.1, 0.1], [5.0, 5.0, 0.0], [5.0, 0.0, 3.0], [0.1, 0.1, 0.1],
                       [0.0, 0.0, 0.0], [float("nan"), 0.0, 0.0]]], dtype=torch.float64)
    e = torch.tensor([[[0.1, 0.1, 0.1], [6.0, 5.0, 0.0], [-5.0, 0.0, 3.0], [0.5, 0.1, 0.1],
                       [0.5, 0.0, 0.0], [0.5, 0.0, 0.0]]], dtype=torch.float64)
    valid = torch.tensor([[True, True, True, False, True, True]])
    res = render(sigma, o, e, torch.zeros(1, 6, dtype=torch.int64), valid, grid)
    # zero length, misses (parallel outside a slab; above the grid), padding, good, NaN
    assert res.valid.tolist() == [[False, False, False, False, True, False]]
    for key in ("depth", "median", "target", "d_exit"):
        assert torch.all(getattr(res, key)[~res.valid] == 0)
    g = grads(res.depth, sigma, torch.tensor([[1.0, 1.0, 1.0, 1.0, 0.0, 1.0]],
                                             dtype=torch.float64))
    assert torch.all(g == 0)  # only the valid ray had weight 0: nothing flows


def test_opaque_binary_grid_stops_at_the_first_occupied_voxel():
    grid = SMALL
    occ = torch.zeros(1, 1, *grid.shape_zyx)
    occ[0, 0, :, :, 24] = 1  # a wall at x in [2.0, 2.25)
    occ[0, 0, :, :, 28] = 1
    r = 50
    gen = torch.Generator().manual_seed(8)
    ends = torch.stack([torch.full((r,), 3.5), torch.rand(r, generator=gen) * 4 - 2,
                        torch.rand(r, generator=gen) * 1.6 - 0.8], dim=1)[None]
    origins = torch.zeros_like(ends)
    res = render(occ * OCCUPIED_SIGMA, origins, ends, torch.zeros(1, r, dtype=torch.int64),
                 torch.ones(1, r, dtype=torch.bool), grid)
    # The mass sits where the ray leaves the wall voxel: x = 2.25 (or a side face).
    direction = ends / ends.norm(dim=2, keepdim=True)
    x_hit = (res.depth * direction[..., 0])
    assert torch.all(x_hit > 2.0 - 1e-5) and torch.all(x_hit <= 2.25 + 1e-5)


def test_shared_sigma_accumulates_gradients_of_all_time_indices():
    sigma1 = random_sigma(SMALL, 1, 1, torch.float64, seed=9).requires_grad_()
    o, e, t, valid = random_rays(SMALL, 1, 200, 3, torch.float64, seed=10)
    res1 = render(sigma1, o, e, t, valid, SMALL)
    sigma3 = sigma1.detach().expand(1, 3, *SMALL.shape_zyx).clone().requires_grad_()
    res3 = render(sigma3, o, e, t, valid, SMALL)
    torch.testing.assert_close(res1.depth, res3.depth, rtol=0, atol=0)
    w = torch.randn(1, 200, dtype=torch.float64)
    g1 = grads(res1.depth, sigma1, w)
    g3 = grads(res3.depth, sigma3, w)
    torch.testing.assert_close(g1, g3.sum(dim=1, keepdim=True), rtol=1e-12, atol=1e-12)


def test_backward_is_race_free_when_all_rays_share_voxels():
    """Thousands of identical rays: lost updates would show as a smaller gradient."""
    sigma = random_sigma(SMALL, 1, 1, torch.float64, seed=11).requires_grad_()
    o, e, t, valid = (x.clone() for x in ray([-3.9, -2.9, -0.9], [3.9, 2.9, 0.9]))
    one = grads(render(sigma, o, e, t, valid, SMALL).depth, sigma,
                torch.ones(1, 1, dtype=torch.float64))
    n = 4096
    many = render(sigma, o.expand(1, n, 3), e.expand(1, n, 3), t.expand(1, n),
                  valid.expand(1, n), SMALL)
    g = grads(many.depth, sigma, torch.ones(1, n, dtype=torch.float64))
    assert int((one != 0).sum()) > 30
    torch.testing.assert_close(g, one * n, rtol=1e-10, atol=1e-12)


def test_batches_read_their_own_grid():
    sigma = random_sigma(SMALL, 3, 2, torch.float64, seed=12)
    o, e, t, valid = random_rays(SMALL, 3, 60, 2, torch.float64, seed=13)
    res = render(sigma, o, e, t, valid, SMALL)
    for b in range(3):
        single = render(sigma[b:b + 1], o[b:b + 1], e[b:b + 1], t[b:b + 1], valid[b:b + 1],
                        SMALL)
        torch.testing.assert_close(res.depth[b:b + 1], single.depth, rtol=0, atol=0)


# ------------------------------------------------------------------ early termination

def test_early_termination_within_a_millimetre_on_the_real_scan(kitti_dir):
    scan = np.fromfile(kitti_dir / "velodyne" / "000000.bin", np.float32).reshape(-1, 4)
    grid = GridConfig((-40.0, 40.0), (-40.0, 40.0), (-3.2, 3.2), 0.2)
    pts = np.concatenate([scan[:, :3], np.zeros((len(scan), 1), np.float32)], axis=1)
    sigma = voxelize([pts], 1, grid) * OCCUPIED_SIGMA
    ends = torch.from_numpy(np.ascontiguousarray(scan[::4, :3]))[None]
    args = (torch.zeros_like(ends), ends, torch.zeros(ends.shape[:2], dtype=torch.int64),
            torch.ones(ends.shape[:2], dtype=torch.bool), grid)
    full = render(sigma, *args)
    early = render(sigma, *args, early_stop_eps=1e-4)
    assert torch.equal(full.valid, early.valid)
    err = (full.depth - early.depth).abs().max().item()
    assert err < 1e-3, f"early termination moved a depth by {err * 1000:.3f} mm"
    assert early.steps.sum() < 0.7 * full.steps.sum()  # and it really stops early


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
def test_stopping_after_the_median_keeps_every_median_bit_for_bit(dtype):
    # Soft random densities (most rays pass several voxels before their median) and
    # rays from inside and outside the grid: evaluate's model renders stop there.
    gen = torch.Generator().manual_seed(3)
    sigma = (torch.rand((2, 3) + SMALL.shape_zyx, generator=gen, dtype=torch.float64) ** 4
             * 3.0).to(dtype)
    origins = (torch.rand(2, 4000, 3, generator=gen, dtype=torch.float64) - 0.5) * 10.0
    ends = (torch.rand(2, 4000, 3, generator=gen, dtype=torch.float64) - 0.5) * 10.0
    t = torch.randint(0, 3, (2, 4000), generator=gen)
    valid = torch.ones(2, 4000, dtype=torch.bool)
    args = (sigma, origins.to(dtype), ends.to(dtype), t, valid, SMALL)
    full = render(*args)
    stopped = render(*args, early_stop_eps=MEDIAN_EARLY_STOP_EPS)
    assert torch.equal(full.valid, stopped.valid)
    assert torch.equal(full.median, stopped.median)
    assert stopped.steps.sum() < 0.8 * full.steps.sum()  # it does stop early
    assert not torch.equal(full.depth, stopped.depth)  # the expectation is what moves


def test_early_termination_gradient_is_exact_for_the_stopped_sum():
    sigma = random_sigma(TINY, 1, 1, torch.float64, seed=14, scale=4.0).requires_grad_()
    o, e, t, valid = random_rays(TINY, 1, 30, 1, torch.float64, seed=15)
    eps = 0.05
    stopped = render(sigma, o, e, t, valid, TINY, early_stop_eps=eps)
    full = render(sigma, o, e, t, valid, TINY)
    assert (stopped.steps < full.steps).any()
    assert torch.autograd.gradcheck(
        lambda s: render(s, o, e, t, valid, TINY, early_stop_eps=eps).depth, (sigma,),
        eps=1e-7, atol=1e-5)


# ------------------------------------------------------------------ API details

def test_depth_loss_kinds():
    depth = torch.tensor([[2.0, 5.0, 9.0]], requires_grad=True)
    target = torch.tensor([[1.0, 4.0, 1.0]])
    valid = torch.tensor([[True, True, False]])
    res = RenderResult(depth=depth, median=depth, target=target, d_exit=target, valid=valid,
                       steps=torch.zeros(1, 3, dtype=torch.int64))
    assert depth_loss(res, "l1").item() == pytest.approx(1.0)
    assert depth_loss(res, "l2").item() == pytest.approx(1.0)
    assert depth_loss(res, "absrel").item() == pytest.approx((1.0 + 0.25) / 2)
    depth_loss(res, "l1").backward()
    assert depth.grad.tolist() == [[0.5, 0.5, 0.0]]
    with pytest.raises(ValueError, match="kind = 'huber'"):
        depth_loss(res, "huber")
    none = RenderResult(depth=depth, median=depth, target=target, d_exit=target,
                        valid=torch.zeros_like(valid), steps=res.steps)
    loss = depth_loss(none, "l1")
    assert loss.item() == 0.0 and loss.requires_grad


def test_loss_trains_the_density_towards_the_target():
    """A few gradient steps on an L1 loss move rendered depth towards the LiDAR range."""
    grid = SMALL
    sigma_param = torch.full((1, 1, *grid.shape_zyx), -2.0, requires_grad=True)
    o, e, t, valid = random_rays(grid, 1, 200, 1, torch.float32, seed=16, spread=0.9)
    opt = torch.optim.Adam([sigma_param], lr=0.3)
    losses = []
    for _ in range(15):
        res = render(torch.nn.functional.softplus(sigma_param), o, e, t, valid, grid)
        loss = depth_loss(res, "l1")
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(loss.item())
    assert losses[-1] < 0.5 * losses[0]


def test_occupancy_probability():
    sigma = torch.tensor([0.0, 1.0, 1e-8, OCCUPIED_SIGMA])
    p = occupancy_probability(sigma)
    torch.testing.assert_close(p, torch.tensor([0.0, 1 - math.exp(-1), 1e-8, 1.0]))


def test_ray_visibility():
    grid = TINY
    o = np.array([[-0.9, 0.1, 0.1], [0.1, -0.6, 0.1], [5.0, 5.0, 5.0]])
    e = np.array([[0.3, 0.1, 0.1], [0.1, -0.6, 0.1], [5.0, 5.0, 6.0]])
    free, hit = ray_visibility(o, e, grid)
    assert free.shape == grid.shape_zyx and free.dtype == np.bool_
    # Ray 0 walks x voxels 0..5 at (z 2, y 3) and ends in voxel 5.
    expected_free = np.zeros(grid.shape_zyx, bool)
    expected_free[2, 3, 0:5] = True
    expected_hit = np.zeros(grid.shape_zyx, bool)
    expected_hit[2, 3, 5] = True
    expected_hit[2, 0, 4] = True  # the zero-length ray still marks its end point
    assert np.array_equal(free, expected_free)
    assert np.array_equal(hit, expected_hit)
    free_t, hit_t = ray_visibility(torch.from_numpy(o), torch.from_numpy(e), grid)
    assert np.array_equal(free_t, free) and np.array_equal(hit_t, hit)


def test_input_validation_names_the_problem():
    sigma = torch.zeros(1, 2, *TINY.shape_zyx)
    o, e, t, valid = random_rays(TINY, 1, 5, 2, torch.float32, seed=17)
    with pytest.raises(ValueError, match="spatial shape"):
        render(torch.zeros(1, 1, 3, 3, 3), o, e, t, valid, TINY)
    with pytest.raises(ValueError, match="ends must have shape"):
        render(sigma, o, e[:, :3], t, valid, TINY)
    bad_t = t.clone()
    bad_t[0, 0] = 2
    valid[0, 0] = True
    with pytest.raises(ValueError, match=r"t_index of valid rays spans \[\d, 2\]"):
        render(sigma, o, e, bad_t, valid, TINY)
    with pytest.raises(ValueError, match="early_stop_eps"):
        render(sigma, o, e, t, valid, TINY, early_stop_eps=-1.0)


def test_rays_on_voxel_boundary_planes_and_through_edges():
    """
    Rays on voxel boundary planes and through edges and corners agree with the reference.

    Origins on boundary planes, axis-parallel rays inside a plane, and diagonals that
    cross voxel edges and corners exactly (ties between axes) agree with the reference.
    """
    grid = TINY  # boundaries every 0.25 m from (-1, -0.75, -0.5): 0.0 is a plane on every axis
    sigma = random_sigma(grid, 1, 1, torch.float64, seed=18, scale=2.0).requires_grad_()
    o = torch.tensor([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [-1.0, -0.75, -0.5],
                      [0.25, 0.0, 0.25], [0.0, 0.0, 0.0], [1.0, 0.75, 0.5], [-2.0, 0.0, 0.0]],
                     dtype=torch.float64)[None]
    e = torch.tensor([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.5, 0.5, 0.0], [1.0, 0.75, 0.5],
                      [0.5, 0.25, 0.5], [-0.5, -0.5, -0.5], [0.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
                     dtype=torch.float64)[None]
    n = o.shape[1]
    t = torch.zeros(1, n, dtype=torch.int64)
    valid = torch.ones(1, n, dtype=torch.bool)
    res = render(sigma, o, e, t, valid, grid)
    ref = render_reference(sigma, o, e, t, valid, grid)
    assert bool(res.valid.all()) and bool(ref["valid"].all())
    torch.testing.assert_close(res.depth, ref["depth"], rtol=1e-12, atol=1e-12)
    torch.testing.assert_close(res.d_exit, ref["d_exit"], rtol=1e-12, atol=1e-12)
    w = torch.ones(1, n, dtype=torch.float64)
    torch.testing.assert_close(grads(res.depth, sigma, w), grads(ref["depth"], sigma, w),
                               rtol=1e-10, atol=1e-12)
    # The corner-to-corner diagonal spans the whole grid: d_exit is its full length.
    assert res.d_exit[0, 3].item() == pytest.approx(math.sqrt(2.0**2 + 1.5**2 + 1.0**2))
