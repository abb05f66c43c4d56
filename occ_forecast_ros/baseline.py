"""Aggregation ray-tracing baseline (Khurana et al. 2023, section 4).

Every past return of a sample (all input time indices, already in the reference frame)
goes into one binary occupancy grid; the future query rays are rendered through it as
an opaque world (density ``render.OCCUPIED_SIGMA`` on occupied voxels, 0 elsewhere).
A ray therefore stops at the first voxel that held a past return; a ray that meets
none escapes and gets the distance at which it leaves the grid, as the renderer
defines (the escape probability is placed at the boundary). It knows the future sensor
poses (like every method here) but nothing about motion in the scene.
"""
from __future__ import annotations

import numpy as np
import torch

from .config import GridConfig
from .frames import Sample
from .metrics import points_along_rays
from .render import OCCUPIED_SIGMA, render
from .voxelize import voxelize

__all__ = ["aggregate_occupancy", "ray_tracing_depths", "ray_tracing_points",
           "EARLY_STOP_EPS"]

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


def ray_tracing_depths(sample: Sample, grid: GridConfig, *,
                       device: torch.device | str | None = None,
                       early_stop_eps: float = EARLY_STOP_EPS) -> tuple[np.ndarray, np.ndarray]:
    """Depth of each future query ray of ``sample`` through its aggregated past returns.

    Returns:
        (pred_depth (K,) float64 metres from the ray's origin along the direction of its
        real return, valid (K,) bool). Invalid rays (the ray never enters the grid, or
        has zero length) have depth NaN. K = len(sample.output_points), same order.
    """
    origins, ends, _ = sample.output_rays()
    k = len(ends)
    if k == 0:
        return np.zeros(0), np.zeros(0, bool)
    occupancy = aggregate_occupancy(sample, grid, device=device)
    dev = occupancy.device
    result = render(
        occupancy * OCCUPIED_SIGMA,
        torch.as_tensor(np.asarray(origins, np.float32), device=dev)[None],
        torch.as_tensor(np.asarray(ends, np.float32), device=dev)[None],
        torch.zeros(1, k, dtype=torch.int64, device=dev),  # one grid for every future time
        torch.ones(1, k, dtype=torch.bool, device=dev),
        grid, early_stop_eps=early_stop_eps)
    depth = result.depth[0].detach().cpu().numpy().astype(np.float64)
    valid = result.valid[0].cpu().numpy().astype(bool)
    depth[~valid] = np.nan
    return depth, valid


def ray_tracing_points(sample: Sample, grid: GridConfig, **kwargs) -> np.ndarray:
    """Predicted points P = O + depth * d (K, 3) of the baseline, NaN rows where invalid.

    The form ``metrics.MetricAccumulator.add_sample`` takes as ``pred_ends``.
    """
    origins, ends, _ = sample.output_rays()
    depth, _ = ray_tracing_depths(sample, grid, **kwargs)
    return points_along_rays(origins, ends, depth)
