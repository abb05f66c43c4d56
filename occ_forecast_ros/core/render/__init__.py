"""
Differentiable voxel renderer: density grid + rays -> expected LiDAR depth.

For a ray from origin o to end point e (range lambda = |e - o|) the renderer walks the
voxels of the grid the half-line from o through e crosses, up to the grid boundary. For
the i-th voxel crossed, d_i is the distance at which the ray leaves it, delta_i its
length inside it, S_i = sum_{j<=i} sigma_j delta_j and p_i = exp(-S_(i-1)) - exp(-S_i):

    depth  = sum_i p_i d_i + exp(-S_n) d_exit      (escape mass placed at the boundary)
    target = min(lambda, d_exit)

sigma is per voxel length; distances are returned in metres. The gradient with respect
to sigma has a closed form evaluated by a second sweep along each ray, so memory is
O(grid + rays). The backend follows sigma's device: compiled numba kernels on the CPU
(``render.cpu``), numba.cuda kernels on a GPU (``render.cuda``), with a one-time
warning and a CPU fallback when CUDA kernels cannot run. ``render.reference`` is a
plain PyTorch implementation used by the tests.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import torch

from ...config import GridConfig
from ...choices import DEPTH_ESTIMATES
from . import cpu as _cpu
from . import cuda as _cuda

__all__ = ["OCCUPIED_SIGMA", "MEDIAN_EARLY_STOP_EPS", "DEPTH_ESTIMATES", "RenderResult",
           "check_depth_estimate", "render", "depth_loss",
           "occupancy_probability", "ray_visibility"]

# Density (per voxel length) that renders a binary grid as opaque: a ray crossing even
# 1e-3 of a voxel of it stops with probability 1 - exp(-10); large enough to be opaque,
# small enough that sigma * delta never overflows float32.
OCCUPIED_SIGMA = 1.0e4

# Stopping a ray once its transmittance is below this leaves its median depth as it is:
# the median is fixed where the transmittance reaches 1/2, on the same step or before.
# Only the expectation (``depth``) changes, so renders that keep the median alone stop
# there instead of walking to the grid's boundary.
MEDIAN_EARLY_STOP_EPS = 0.25

LOSS_KINDS = ("l1", "l2", "absrel")


@dataclass
class RenderResult:
    """
    Per-ray output of ``render``; all (B, R), distances in metres.

    depth: expected depth, differentiable w.r.t. sigma. median: median termination
    distance (where the transmittance reaches 1/2, d_exit when it never does; not
    differentiable). target: min(|end - origin|, d_exit). d_exit: distance from the origin
    at which the ray leaves the grid. valid: the given valid flag AND the ray enters the
    grid AND its length is > 0 (invalid rays have depth = target = d_exit = 0). steps:
    voxels visited per ray (diagnostics).
    """

    depth: torch.Tensor
    median: torch.Tensor
    target: torch.Tensor
    d_exit: torch.Tensor
    valid: torch.Tensor
    steps: torch.Tensor

    def estimate(self, kind: str) -> torch.Tensor:
        """Return the per-ray depth forecast of ``kind`` (one of DEPTH_ESTIMATES)."""
        check_depth_estimate(kind)
        return self.median if kind == "median" else self.depth


def check_depth_estimate(kind: str) -> str:
    """Return ``kind`` when it is one of DEPTH_ESTIMATES; raise ValueError naming them if not."""
    if kind not in DEPTH_ESTIMATES:
        raise ValueError(f"depth_estimate = {kind!r} is not one of {', '.join(DEPTH_ESTIMATES)}")
    return kind


# ------------------------------------------------------------------------ dispatching

class _CpuBackend:
    """Runs the numba kernels on CPU copies of the tensors (zero-copy when on the CPU)."""

    name = "cpu"
    device = torch.device("cpu")

    @staticmethod
    def forward(sigma, origins, ends, t_index, valid, rays_per_batch, grid, eps):
        params = _params(grid, eps, sigma.dtype)
        out = _cpu.forward(sigma.reshape(-1).numpy(), sigma.shape[1], grid.shape_zyx,
                           origins.numpy(), ends.numpy(), t_index.numpy(), valid.numpy(),
                           rays_per_batch, params, eps > 0)
        return tuple(torch.from_numpy(a) for a in out)

    @staticmethod
    def backward(sigma, origins, ends, t_index, valid, rays_per_batch, grid, eps,
                 depth, grad_depth):
        params = _params(grid, eps, sigma.dtype)
        # numpy makes the (often broadcast) upstream gradient contiguous single-threaded.
        grad = np.ascontiguousarray(grad_depth.numpy(), dtype=params.dtype)
        g = _cpu.backward(sigma.reshape(-1).numpy(), sigma.shape[1], grid.shape_zyx,
                          origins.numpy(), ends.numpy(), t_index.numpy(), valid.numpy(),
                          rays_per_batch, params, eps > 0, depth.numpy(), grad)
        return torch.from_numpy(g).view(sigma.shape)


class _CudaBackend:
    """numba.cuda kernels on the tensors' own GPU memory (``render.cuda``)."""

    name = "cuda"

    def __init__(self, device: torch.device):
        self.device = device

    def forward(self, sigma, origins, ends, t_index, valid, rays_per_batch, grid, eps):
        params = torch.from_numpy(_params(grid, eps, sigma.dtype)).to(sigma.device)
        return _cuda.forward(sigma.reshape(-1), sigma.shape[1], grid.shape_zyx, origins,
                             ends, t_index, valid, rays_per_batch, params, eps > 0)

    def backward(self, sigma, origins, ends, t_index, valid, rays_per_batch, grid, eps,
                 depth, grad_depth):
        params = torch.from_numpy(_params(grid, eps, sigma.dtype)).to(sigma.device)
        g = _cuda.backward(sigma.reshape(-1), sigma.shape[1], grid.shape_zyx, origins,
                           ends, t_index, valid, rays_per_batch, params, eps > 0,
                           depth, grad_depth.to(sigma.dtype).contiguous())
        return g.view(sigma.shape)


_fallback_warned = False


def _backend_for(device: torch.device):
    """
    Return the backend for tensors on ``device``.

    CPU with a one-time warning when the device is not the CPU and no kernel for it can run.
    """
    global _fallback_warned
    if device.type == "cpu":
        return _CpuBackend()
    if device.type == "cuda":
        ok, why = _cuda.available()
        if ok:
            ok, why = _cuda.self_test()
        if ok:
            return _CudaBackend(device)
    else:
        why = f"no renderer kernels for device type {device.type!r}"
    if not _fallback_warned:
        _fallback_warned = True
        warnings.warn(f"occ_forecast_ros.core.render: {why}; rendering on the CPU instead "
                      "(tensors are copied to the CPU and back)", RuntimeWarning,
                      stacklevel=3)
    return _CpuBackend()


def _params(grid: GridConfig, eps: float, dtype: torch.dtype) -> np.ndarray:
    """Return the kernels' copy of the grid (corner, voxel size, shape) in the compute dtype."""
    np_dtype = np.float32 if dtype == torch.float32 else np.float64
    return _cpu.make_params(grid.lower, grid.voxel_size, grid.shape_zyx, eps, np_dtype)


class _RenderFunction(torch.autograd.Function):
    """
    Forward and closed-form backward; only sigma receives a gradient.

    On the CPU no torch operation runs over the rays here: after a parallel op torch's
    OpenMP threads keep spinning for milliseconds (libgomp's default wait policy) and
    would take the cores from the kernel threads that start right after it.
    """

    @staticmethod
    def forward(ctx, sigma, origins, ends, t_index, valid, rays_per_batch, grid, eps,
                backend):
        home = sigma.device
        dev = backend.device
        args = [x.detach().to(dev).contiguous() for x in (sigma, origins, ends, t_index, valid)]
        outs = backend.forward(*args, rays_per_batch, grid, eps)
        depth, valid_out = outs[0], outs[4]
        ctx.save_for_backward(*args[:4], valid_out, depth)
        ctx.rays_per_batch = rays_per_batch
        ctx.grid = grid
        ctx.eps = eps
        ctx.backend = backend
        ctx.home = home
        outs = tuple(o.to(home) for o in outs)
        ctx.mark_non_differentiable(*outs[1:])
        return outs

    @staticmethod
    def backward(ctx, grad_depth, *_unused):
        sigma, origins, ends, t_index, valid_out, depth = ctx.saved_tensors
        if grad_depth is None:
            return (None,) * 9
        grad_sigma = ctx.backend.backward(sigma, origins, ends, t_index, valid_out,
                                          ctx.rays_per_batch, ctx.grid, ctx.eps,
                                          depth, grad_depth.to(sigma.device))
        return (grad_sigma.to(ctx.home),) + (None,) * 8


# ------------------------------------------------------------------------ public API

def render(sigma: torch.Tensor, origins: torch.Tensor, ends: torch.Tensor,
           t_index: torch.Tensor, valid: torch.Tensor, grid: GridConfig, *,
           early_stop_eps: float = 0.0) -> RenderResult:
    """
    Compute the expected and median depth of rays through the density grid ``sigma``.

    sigma: [B, T, Z, Y, X] density >= 0 per voxel length (float32 or float64; other
        float types compute in float32); T may be 1 (one grid shared by all times).
    origins, ends: [B, R, 3] metres, grid frame. t_index: [B, R] int, the time slice of
        sigma each ray reads. valid: [B, R] bool (padding rays False).
    early_stop_eps: > 0 stops a ray once its transmittance drops below it (the remaining
        mass is placed at the stopping distance, an error below eps * d_exit); 0 walks
        every ray to the grid boundary.
    """
    if sigma.dim() != 5:
        raise ValueError(f"render: sigma must be [B, T, Z, Y, X], got shape {tuple(sigma.shape)}")
    if tuple(sigma.shape[2:]) != tuple(grid.shape_zyx):
        raise ValueError(f"render: sigma spatial shape {tuple(sigma.shape[2:])} does not match "
                         f"grid.shape_zyx {grid.shape_zyx}")
    b, n_t = sigma.shape[:2]
    if origins.dim() != 3 or origins.shape[0] != b or origins.shape[2] != 3:
        raise ValueError(f"render: origins must be [B={b}, R, 3], got {tuple(origins.shape)}")
    n_r = origins.shape[1]
    for name, x, shape in (("ends", ends, (b, n_r, 3)), ("t_index", t_index, (b, n_r)),
                           ("valid", valid, (b, n_r))):
        if tuple(x.shape) != shape:
            raise ValueError(f"render: {name} must have shape {shape}, got {tuple(x.shape)}")
    if not early_stop_eps >= 0.0:
        raise ValueError(f"render: early_stop_eps = {early_stop_eps!r} must be >= 0")
    if t_index.dtype.is_floating_point or t_index.dtype == torch.bool:
        raise ValueError(f"render: t_index must be an integer tensor, got {t_index.dtype}")
    valid = valid.to(torch.bool)
    t_index = t_index.to(torch.int64)
    if n_t > 1:
        _check_time_index(t_index, valid, n_t)
    work = sigma if sigma.dtype in (torch.float32, torch.float64) else sigma.float()
    origins = origins.to(work.dtype)
    ends = ends.to(work.dtype)
    backend = _backend_for(sigma.device)
    depth, median, target, d_exit, valid_out, steps = _RenderFunction.apply(
        work, origins.reshape(-1, 3), ends.reshape(-1, 3), t_index.reshape(-1),
        valid.reshape(-1), n_r, grid, float(early_stop_eps), backend)
    shape = (b, n_r)
    return RenderResult(depth.view(shape).to(sigma.dtype), median.view(shape).to(sigma.dtype),
                        target.view(shape), d_exit.view(shape), valid_out.view(shape),
                        steps.view(shape))


def _check_time_index(t_index: torch.Tensor, valid: torch.Tensor, n_t: int) -> None:
    """Raise unless every valid ray's time index is in [0, n_t)."""
    if t_index.device.type == "cpu":  # numpy: single-threaded, see _RenderFunction
        t, v = t_index.numpy(), valid.numpy()
        if not v.any():
            return
        lo, hi = int(t[v].min()), int(t[v].max())
    else:
        if not bool(valid.any()):
            return
        lo, hi = int(t_index[valid].min()), int(t_index[valid].max())
    if lo < 0 or hi >= n_t:
        raise ValueError(f"render: t_index of valid rays spans [{lo}, {hi}] but sigma "
                         f"has T = {n_t} time slices")


def depth_loss(result: RenderResult, kind: str = "l1") -> torch.Tensor:
    """
    Return the mean depth error over valid rays.

    Mean over valid rays of |depth - target| ("l1"), (depth - target)^2 ("l2") or
    |depth - target| / target ("absrel"); 0 (still differentiable) without valid rays.
    """
    if kind not in LOSS_KINDS:
        raise ValueError(f"depth_loss: kind = {kind!r} is not one of {', '.join(LOSS_KINDS)}")
    mask = result.valid
    err = result.depth[mask] - result.target[mask]
    if kind == "l1":
        per_ray = err.abs()
    elif kind == "l2":
        per_ray = err * err
    else:
        per_ray = err.abs() / result.target[mask].clamp_min(1e-6)
    if per_ray.numel() == 0:
        return result.depth.sum() * 0.0
    return per_ray.mean()


def occupancy_probability(sigma: torch.Tensor) -> torch.Tensor:
    """1 - exp(-sigma): probability that a ray crossing one voxel length stops in it."""
    # Not -expm1(-sigma): torch's expm1 is not vectorised on the CPU and took 1.5x as long
    # for cpu-1s's 2.4 M voxels; the two differ by under 1e-7 (absolute).
    return 1.0 - torch.exp(-sigma)


def ray_visibility(origins, ends, grid: GridConfig):
    """
    Return the voxels the rays cross (``free``) and those holding an end point (``hit``).

    Voxels each ray crosses before reaching its end point (``free``) and voxels that
    hold an end point (``hit``), as bool [Z, Y, X] numpy arrays.

    origins, ends: (R, 3) metres (numpy or torch). A voxel is free when some ray leaves
    it before its end point; rays that miss the grid or have zero length mark nothing
    free (an end point inside the grid still marks its voxel hit).
    """
    o = _as_numpy(origins, "origins")
    e = _as_numpy(ends, "ends")
    if o.shape != e.shape:
        raise ValueError(f"ray_visibility: origins {o.shape} and ends {e.shape} differ")
    params = _params(grid, 0.0, torch.float64)
    free, hit = _cpu.visibility(grid.shape_zyx, o, e, params)
    shape = grid.shape_zyx
    return free.view(np.bool_).reshape(shape), hit.view(np.bool_).reshape(shape)


def _as_numpy(x, name: str) -> np.ndarray:
    if isinstance(x, torch.Tensor):
        x = x.detach().cpu().numpy()
    a = np.ascontiguousarray(x, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"ray_visibility: {name} must be (R, 3), got {a.shape}")
    return a
