"""Points -> binary occupancy grid [B, T, Z, Y, X] (1 where at least one point lands)."""
from __future__ import annotations

from typing import Sequence

import numpy as np
import torch
from numba import njit

from ..config import GridConfig


@njit(cache=True)
def _mark_cpu(points, b, n_time, n_slices, lower, voxel_size, nz, ny, nx, out):
    """
    Mark voxels on the CPU path of voxelize for one batch element.

    One pass over the points, no temporaries (the torch path makes about ten full-size
    passes; 20 ms against 1 ms for 250k points).
    Same arithmetic as GridConfig.index_of: float64 floor((p - lower) / voxel_size).
    Returns the row of the first bad time index, or -1.
    """
    for i in range(points.shape[0]):
        t = np.float64(points[i, 3])
        if np.floor(t) != t or t < 0 or t >= n_time:  # NaN fails the first test
            return i
        fx = np.floor((np.float64(points[i, 0]) - lower[0]) / voxel_size)
        fy = np.floor((np.float64(points[i, 1]) - lower[1]) / voxel_size)
        fz = np.floor((np.float64(points[i, 2]) - lower[2]) / voxel_size)
        # Written so that NaN compares False: outside.
        if not (fx >= 0 and fx < nx and fy >= 0 and fy < ny and fz >= 0 and fz < nz):
            continue
        lin = (((b * n_slices + int(t)) * nz + int(fz)) * ny + int(fy)) * nx + int(fx)
        out[lin] = 1.0
    return -1


def voxelize(points_list: Sequence[np.ndarray | torch.Tensor], n_time: int, grid: GridConfig,
             device: torch.device | str | None = None, slices: int | None = None
             ) -> torch.Tensor:
    """
    Binary occupancy of each batch element's points.

    points_list: one (M, 4) array per batch element with columns x, y, z (metres, grid
        frame) and an integer time index in [0, n_time). Points outside the grid are
        ignored; a time index outside [0, n_time) or not an integer raises ValueError.
    Returns a float32 tensor [len(points_list), slices, Z, Y, X] on ``device`` (default:
    the device of the first tensor input, else the CPU). ``slices`` (default n_time): more
    than n_time leaves the slices after the points' zero, for the caller to fill in place
    (the network's free-space slice) instead of concatenating a copy. Voxel indices are
    ``GridConfig.index_of``'s, computed in float64 so that points on a voxel boundary
    fall on the same side on every device.
    """
    if not isinstance(n_time, int) or n_time < 1:
        raise ValueError(f"voxelize: n_time = {n_time!r} must be a positive integer")
    slices = n_time if slices is None else slices
    if not isinstance(slices, int) or slices < n_time:
        raise ValueError(f"voxelize: slices = {slices!r} must be an integer >= n_time {n_time}")
    if device is None:
        device = next((p.device for p in points_list if isinstance(p, torch.Tensor)), "cpu")
    device = torch.device(device)
    nz, ny, nx = grid.shape_zyx
    batch = len(points_list)
    out = torch.zeros(batch * slices * nz * ny * nx, dtype=torch.float32, device=device)
    lower = np.asarray(grid.lower, np.float64)  # the numba kernel's copy of index_of
    for b, pts in enumerate(points_list):
        p = torch.as_tensor(pts, device=device)
        if p.dim() != 2 or p.shape[1] != 4:
            raise ValueError(f"voxelize: points_list[{b}] must be (M, 4) x, y, z, time_index; "
                             f"got shape {tuple(p.shape)}")
        if p.shape[0] == 0:
            continue
        if device.type == "cpu":
            rows = p.numpy()
            bad_row = _mark_cpu(np.ascontiguousarray(rows), b, n_time, slices, lower,
                                float(grid.voxel_size), nz, ny, nx, out.numpy())
            if bad_row >= 0:
                raise ValueError(f"voxelize: points_list[{b}] has time index "
                                 f"{rows[bad_row, 3].item()!r}; "
                                 f"expected an integer in [0, {n_time})")
            continue
        p = p.to(torch.float64)
        t = p[:, 3]
        t_int = t.round()
        bad = (t != t_int) | (t_int < 0) | (t_int >= n_time)
        if bool(bad.any()):
            raise ValueError(f"voxelize: points_list[{b}] has time index {t[bad][0].item()!r}; "
                             f"expected an integer in [0, {n_time})")
        idx, inside = grid.index_of(p)
        idx = idx[inside]
        lin = (((b * slices + t_int[inside].to(torch.int64)) * nz + idx[:, 2]) * ny
               + idx[:, 1]) * nx + idx[:, 0]
        out[lin] = 1.0
    return out.view(batch, slices, nz, ny, nx)
