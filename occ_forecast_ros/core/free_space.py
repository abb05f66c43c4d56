"""
Space the newest sweep saw empty, and carving it out of a forecast density.

A LiDAR ray certifies that the voxels it crossed before its return were empty when it
was fired. The network sees only binary occupancy, so it cannot tell space seen empty
from space never observed, and it leaves some density in the former: future rays that
cross it stop early. Carving (``free_space = "carve"``) zeroes the forecast density, at
every future time, in the voxels that a ray of the newest input sweep crossed and that
hold none of its returns. Over a horizon of 1 s little moves into that space; what
does (an oncoming car) is erased, which the evaluation tables measure.

The free mask is traced for at most ``MAX_RAYS`` evenly chosen rays of the sweep (this
bounds the online cost; neighbouring rays cross nearly the same voxels), and every
return of the sweep keeps its voxel, so thinning never carves a surface away.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from numba import njit

from ..choices import FREE_SPACE_MODES
from ..config import GridConfig
from ..io.frames import Sample
from .render import ray_visibility

__all__ = ["MAX_RAYS", "SeenSpace", "check_free_space", "seen_by_newest_sweep", "carve"]

#: Rays of the newest sweep traced for its free space (the node's online budget).
MAX_RAYS = 30000


@dataclass(frozen=True)
class SeenSpace:
    """
    What one sweep saw.

    free: [Z, Y, X] bool, voxels a ray crossed before its return. hit: [Z, Y, X] bool,
    voxels a return lies in. observed_columns: [Y, X] bool, columns a ray crossed or
    ended in (a return above or below the grid marks its column, not a voxel).
    """

    free: np.ndarray
    hit: np.ndarray
    observed_columns: np.ndarray

    @property
    def carvable(self) -> np.ndarray:
        """[Z, Y, X] bool: seen empty and holding no return."""
        return self.free & ~self.hit


def check_free_space(mode: str) -> str:
    """Return ``mode`` if it is one of FREE_SPACE_MODES; raise ValueError naming them if not."""
    if mode not in FREE_SPACE_MODES:
        raise ValueError(f"free_space = {mode!r} is not one of {', '.join(FREE_SPACE_MODES)}")
    return mode


@njit(cache=True)
def _mark_returns(returns, lower, voxel_size, hit, columns):
    """
    Mark the voxel of each return (hit) and its column (columns, any height).

    GridConfig.index_of's arithmetic (float64 floor((p - lower) / voxel_size)) in one pass:
    its temporaries took 11 ms for a 120k-return sweep.
    """
    nz, ny, nx = hit.shape
    for i in range(returns.shape[0]):
        fx = np.floor((np.float64(returns[i, 0]) - lower[0]) / voxel_size)
        fy = np.floor((np.float64(returns[i, 1]) - lower[1]) / voxel_size)
        fz = np.floor((np.float64(returns[i, 2]) - lower[2]) / voxel_size)
        # Written so that NaN compares False: outside.
        if not (fx >= 0 and fx < nx and fy >= 0 and fy < ny):
            continue
        columns[int(fy), int(fx)] = True
        if fz >= 0 and fz < nz:
            hit[int(fz), int(fy), int(fx)] = True


def seen_by_newest_sweep(sample: Sample, grid: GridConfig, max_rays: int = MAX_RAYS
                         ) -> SeenSpace:
    """
    Return the voxels the newest input sweep of ``sample`` saw empty or hit.

    Rays run from that sweep's origin to its returns, in the sample's reference frame.
    """
    returns = np.ascontiguousarray(sample.newest_returns(), dtype=np.float32)
    nz, ny, nx = grid.shape_zyx
    hit = np.zeros((nz, ny, nx), dtype=bool)
    columns = np.zeros((ny, nx), dtype=bool)
    _mark_returns(returns, np.asarray(grid.lower, np.float64), float(grid.voxel_size), hit,
                  columns)
    if max_rays and len(returns) > max_rays:
        returns = returns[np.linspace(0, len(returns) - 1, max_rays).astype(np.int64)]
    origins = np.broadcast_to(np.asarray(sample.input_origins[-1], np.float32), returns.shape)
    free, ray_hit = ray_visibility(np.ascontiguousarray(origins), returns, grid)
    free = np.asarray(free, bool)
    # The kernel places an end point in float32; a return on a voxel face may land in the
    # neighbour there, which its ray then does not mark free: keep both voxels.
    hit |= np.asarray(ray_hit, bool)
    return SeenSpace(free, hit, columns | (free | hit).any(axis=0))


def carve(sigma: torch.Tensor, carvable: np.ndarray | torch.Tensor,
          in_place: bool = False) -> torch.Tensor:
    """
    Return ``sigma`` with zero density in the ``carvable`` voxels at every future time.

    sigma: [B, T, Z, Y, X] or [T, Z, Y, X]; carvable: [Z, Y, X] bool (or [B, Z, Y, X] for a
    batch). A new tensor, ``sigma`` left as it is; or ``in_place``: sigma itself, carved
    (a dense tensor of the caller's own: no new grid, 0.7 ms instead of 5 for cpu-1s's
    under load, as a fresh grid's pages must be faulted in first).
    """
    mask = torch.as_tensor(carvable, dtype=torch.bool, device=sigma.device)
    if sigma.dim() == 5 and mask.dim() == 4:
        mask = mask[:, None]  # [B, 1, Z, Y, X]: one mask for every future time
    # A product with the 0/1 mask, not masked_fill: masked_fill broadcast over the T
    # future times took 6-8 ms for cpu-1s's [1, 5, 12, 200, 200] on 2 cores, the product
    # 0.7-1 ms. The same values for a finite density (the network's is).
    keep = (~mask).to(sigma.dtype)
    return sigma.mul_(keep) if in_place else sigma * keep
