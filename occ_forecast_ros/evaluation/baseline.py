"""
The two ray-tracing baselines: the paper's nearest-angle one, and a voxel one.

Both aggregate every past return of a sample (all input time indices, already in the
reference frame); both know the future sensor poses (like every method here) and
nothing about motion in the scene.

* ``ray_tracing`` (:func:`nearest_angle_depths`), the paper's baseline (Khurana et al.
  2023, section 4; the authors' raytracing_baseline.py with
  ``compute_ray_errors(..., return_interpolated_pcd=True)``): for each future query ray
  it takes, seen from the ray's future origin, the aggregated return nearest in angle
  and places the point at that return's range along the query ray. There is no grid
  and no bound: the range can lie beyond the volume, and the metrics clamp it like any
  prediction. The authors measure the angle in the plane (atan2(x, y), atan2(z, y)) of
  nuScenes axes, which is close to the true angle ahead of the vehicle and has seams
  behind it; here the angle is the true angle between directions (the nearest unit
  vector by chord length, found with pykdtree's exact k-d tree).
* ``voxel_ray_tracing`` (:func:`voxel_ray_tracing_depths`): one binary grid of the past
  returns rendered as an opaque world (density ``render.OCCUPIED_SIGMA`` on occupied
  voxels). A ray stops in the first voxel that held a past return, and a ray that
  meets none escapes to the grid boundary. Sparse clouds leak (a ray passes between
  the voxels of a thin surface), so it is a weaker baseline than the paper's. It is
  rendered in float64: on an opaque grid the float32 walk can pick the neighbouring
  voxel on grazing rays, which moves the depth by metres (BENCHMARKS.md "Renderer").
"""
from __future__ import annotations

import numpy as np
import torch

from ..config import GridConfig
from ..io.frames import Sample
from ..core.past_returns import nearest_angle_returns
from ..core.rays import frame_rows
from ..core.render import OCCUPIED_SIGMA, render
from ..core.voxelize import voxelize

__all__ = ["aggregate_occupancy", "nearest_angle_depths", "nearest_angle_ranges",
           "voxel_ray_tracing_depths", "EARLY_STOP_EPS"]

#: Transmittance below which a ray stops walking the grid: behind an occupied voxel of
#: density OCCUPIED_SIGMA the transmittance is exp(-1e4 * delta), so this changes the
#: depth by less than 1e-4 of the ray's length while skipping the rest of the walk.
EARLY_STOP_EPS = 1e-4


def aggregate_occupancy(sample: Sample, grid: GridConfig,
                        device: torch.device | str | None = None) -> torch.Tensor:
    """[1, 1, Z, Y, X] float32 grid: 1 where any past return of the sample lands."""
    pts = np.array(sample.input_points, dtype=np.float32, copy=True).reshape(-1, 4)
    pts[:, 3] = 0.0  # every input time into the one grid
    return voxelize([pts], 1, grid, device=device)


def nearest_angle_depths(sample: Sample, workers: int = -1) -> np.ndarray:
    """
    Return the paper's ray-tracing baseline: a depth for each future query ray of ``sample``.

    For the rays of future step k, seen from the sensor origin O_k: the range from O_k
    of the aggregated past return nearest in angle to the ray's direction. Past returns
    within 1 cm of O_k carry no direction and are left out, as in the authors' code.

    Returns
    -------
    (K,) float64 metres along each query ray (same order as ``sample.output_points``);
    NaN for a zero-length query ray, or when no past return is left to choose from.

    """
    _, ends, t_index = sample.output_rays()
    depth = np.full(len(ends), np.nan)
    past = np.asarray(sample.input_points[:, :3], dtype=np.float64)  # once, not per frame
    for k, rays in frame_rows(t_index):
        depth[rays] = nearest_angle_ranges(past, sample.output_origins[k], ends[rays], workers)
    return depth


def nearest_angle_ranges(past: np.ndarray, origin: np.ndarray, ends: np.ndarray,
                         workers: int = -1) -> np.ndarray:
    """
    Return the range from ``origin`` of the point of ``past`` nearest in angle to each ray.

    For rays from ``origin`` towards ``ends`` (K, 3): the range from ``origin`` of the
    point of ``past`` (M, 3) nearest in angle (NaN for a zero-length ray, or when no past
    point lies farther than 1 cm from the origin). ``workers`` is kept for compatibility:
    pykdtree's threads are OpenMP's.
    """
    return nearest_angle_returns(past, origin, ends, k=1)[0][:, 0]


def voxel_ray_tracing_depths(sample: Sample, grid: GridConfig, *,
                             device: torch.device | str | None = None,
                             early_stop_eps: float = EARLY_STOP_EPS) -> np.ndarray:
    """
    Return the voxel baseline: depths through the opaque grid of the aggregated past returns.

    Depth of each future query ray through the opaque grid of the aggregated past returns,
    rendered in float64.

    Returns
    -------
    (K,) float64 metres from the ray's origin along the direction of its real return
    (K = len(sample.output_points), same order); NaN where the ray never enters the
    grid or has zero length.

    """
    origins, ends, _ = sample.output_rays()
    k = len(ends)
    if k == 0:
        return np.zeros(0)
    occupancy = aggregate_occupancy(sample, grid, device=device)
    dev = occupancy.device
    result = render(
        occupancy.double() * OCCUPIED_SIGMA,
        torch.as_tensor(np.asarray(origins, np.float64), device=dev)[None],
        torch.as_tensor(np.asarray(ends, np.float64), device=dev)[None],
        torch.zeros(1, k, dtype=torch.int64, device=dev),  # one grid for every future time
        torch.ones(1, k, dtype=torch.bool, device=dev),
        grid, early_stop_eps=early_stop_eps)
    depth = result.depth[0].detach().cpu().numpy().astype(np.float64)
    depth[~result.valid[0].cpu().numpy()] = np.nan
    return depth
