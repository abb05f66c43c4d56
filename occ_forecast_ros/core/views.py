"""
Depth along rays cast from viewpoints into a forecast density: the rendered future scans.

One path for every view of a forecast: the online forecaster's future scans of a LiDAR
model (online/forecaster.Forecaster), and the novel views of ``occ-forecast render``
(LiDAR models and pinhole cameras, core/camera.py). A view is rays given by an origin and
a unit direction, per future step; each is rendered through that step's density with
``render.render`` up to the grid boundary (its end point is put past the grid, so that
the target length never clips the depth). Three outcomes per ray:
  surface   the depth lies before the boundary: a point at origin + depth * direction;
  escaped   the depth is within ESCAPE_MARGIN_VOXELS of where the ray leaves the grid: the
            renderer puts the escape probability at the boundary, so this is no surface
            (the median depth is the boundary distance itself when more than half the mass
            escapes);
  outside   the ray never enters the grid (a viewpoint outside it looking away, say): no
            depth at all, NaN here.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from ..config import GridConfig
from . import render as render_mod
from . import rays
from .past_returns import PastReturnRule, past_return_depths

# A rendered depth this close to where the ray leaves the grid (in voxels) means the ray
# (mostly) escaped: there is no surface to put a point on.
ESCAPE_MARGIN_VOXELS = 0.5
EARLY_STOP_EPS = 1e-4  # as the online future scans render: remaining mass below 1e-4
# Per-ray outcome codes (RayDepths.status): the flags image of a camera view.
SURFACE, ESCAPED, OUTSIDE = 0, 1, 2


@dataclass
class RayDepths:
    """
    Rendered rays of T views, Q rays each; everything (T, Q), metres, reference frame.

    origins, directions: (T, Q, 3) float64 (unit directions). depth: float64 rendered depth
    (NaN where the ray never enters the grid). d_exit: distance at which the ray leaves the
    grid (NaN likewise). entered: the ray enters the grid. escaped: entered, and the depth
    is within ESCAPE_MARGIN_VOXELS of d_exit (no surface).
    """

    origins: np.ndarray
    directions: np.ndarray
    depth: np.ndarray
    d_exit: np.ndarray
    entered: np.ndarray
    escaped: np.ndarray

    @property
    def surface(self) -> np.ndarray:
        """(T, Q) bool: rays whose depth is a surface inside the grid."""
        return self.entered & ~self.escaped

    def status(self) -> np.ndarray:
        """(T, Q) uint8 per-ray outcome: SURFACE (0), ESCAPED (1) or OUTSIDE (2)."""
        out = np.full(self.depth.shape, SURFACE, dtype=np.uint8)
        out[self.escaped] = ESCAPED
        out[~self.entered] = OUTSIDE
        return out

    def points(self) -> np.ndarray:
        """(T, Q, 3) float64 origin + depth * direction (NaN rows where the ray never entered)."""
        return rays.point_at_depth(self.origins, self.directions, self.depth)


def pose_rays(T_ref_views: np.ndarray, origins_local: np.ndarray, directions_local: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
    """
    Return the (T, Q, 3) origins and directions of one ray pattern placed at T poses.

    T_ref_views (T, 4, 4): the viewpoints in the reference frame; origins_local,
    directions_local (Q, 3): the pattern in the viewer's frame.
    """
    T_ref_views = np.asarray(T_ref_views, dtype=np.float64)
    o = np.asarray(origins_local, dtype=np.float64)
    d = np.asarray(directions_local, dtype=np.float64)
    rot, trans = T_ref_views[:, :3, :3], T_ref_views[:, :3, 3]
    # One BLAS product per step. np.einsum (and a batched matmul with 3x3 blocks) loop
    # without BLAS: measured 30 ms each for 5 x 20000 rays on the 2-core CPU, against
    # under 2 ms.
    directions = np.stack([d @ r.T for r in rot])
    origins = np.stack([o @ r.T for r in rot]) + trans[:, None, :]
    return origins, directions


def render_rays(sigma: torch.Tensor, origins: np.ndarray, directions: np.ndarray,
                grid: GridConfig, depth_estimate: str = "median") -> RayDepths:
    """
    Render rays (T, Q, 3) through sigma [1, T, Z, Y, X]; ray set k reads time slice k.

    depth_estimate: "median" or "expected" (render.DEPTH_ESTIMATES). Rays stop once their
    transmittance is below EARLY_STOP_EPS, or for the median once it is fixed
    (render.MEDIAN_EARLY_STOP_EPS: the same median, fewer voxel steps).
    """
    origins = np.asarray(origins, dtype=np.float64)
    directions = np.asarray(directions, dtype=np.float64)
    n_t, q = origins.shape[:2]
    if sigma.dim() != 5 or sigma.shape[:2] != (1, n_t):
        raise ValueError(f"sigma must be [1, {n_t}, Z, Y, X] for {n_t} views, got "
                         f"{tuple(sigma.shape)}")
    extent = float(np.linalg.norm(np.subtract(grid.upper, grid.lower)))
    finite = np.abs(origins[np.isfinite(origins)])
    ray_len = extent + float(finite.max(initial=0.0))
    ends = origins + directions * ray_len
    dev = sigma.device
    o_t = torch.from_numpy(origins.reshape(1, -1, 3).astype(np.float32)).to(dev)
    e_t = torch.from_numpy(ends.reshape(1, -1, 3).astype(np.float32)).to(dev)
    t_idx = torch.arange(n_t, dtype=torch.int64).repeat_interleave(q).reshape(1, -1).to(dev)
    valid = torch.ones_like(t_idx, dtype=torch.bool)
    with torch.inference_mode():
        eps = (render_mod.MEDIAN_EARLY_STOP_EPS if depth_estimate == "median"
               else EARLY_STOP_EPS)
        res = render_mod.render(sigma, o_t, e_t, t_idx, valid, grid, early_stop_eps=eps)
    depth = res.estimate(depth_estimate)[0].float().cpu().numpy().reshape(n_t, q)
    d_exit = res.d_exit[0].float().cpu().numpy().reshape(n_t, q)
    entered = res.valid[0].cpu().numpy().reshape(n_t, q)
    escaped = entered & (depth >= d_exit - ESCAPE_MARGIN_VOXELS * grid.voxel_size)
    depth = np.where(entered, depth, np.nan).astype(np.float64)
    d_exit = np.where(entered, d_exit, np.nan).astype(np.float64)
    return RayDepths(origins, directions, depth, d_exit, entered, escaped)


def with_past_returns(res: RayDepths, past: np.ndarray, rule: PastReturnRule = PastReturnRule()
                      ) -> tuple[RayDepths, np.ndarray]:
    """
    Return the rendered rays kept sharp by the past returns, and where they were (T, Q).

    core/past_returns.past_return_depths per view, seen from the view's mean ray origin
    (one sensor: its beams' origins lie centimetres apart): a ray that entered the grid
    and whose nearest past returns lie on one surface takes the nearest one's range and
    becomes a surface; every other ray keeps its rendered depth. ``past`` (M, 3): every
    past return in the reference frame.
    """
    depth, escaped = res.depth.copy(), res.escaped.copy()
    from_past = np.zeros(depth.shape, dtype=bool)
    for k in range(depth.shape[0]):
        rays_k = np.flatnonzero(res.entered[k])
        if not len(rays_k):
            continue
        origin = res.origins[k, rays_k].mean(axis=0)
        ends = origin + res.directions[k, rays_k]
        depth[k, rays_k], from_past[k, rays_k] = past_return_depths(
            depth[k, rays_k], past, origin, ends, rule)
    escaped &= ~from_past
    return RayDepths(res.origins, res.directions, depth, res.d_exit, res.entered,
                     escaped), from_past
