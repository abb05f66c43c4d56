"""Rays as origin + depth * unit direction: the one place a point along a ray is formed."""
from __future__ import annotations

import numpy as np


def row_norms(v: np.ndarray) -> np.ndarray:
    """
    Return the Euclidean length of each row of a float (N, 3) array, as (N,).

    ``np.linalg.norm(v, axis=1)`` bit for bit: numpy sums a short row's squares left to
    right, as here (test/test_metrics_fast_path.py holds it to that), but reduces rows
    of 3 one at a time; by columns it takes less than half the time.
    """
    v = np.asarray(v)
    out = v[:, 0] * v[:, 0]
    for j in range(1, v.shape[1]):
        out += v[:, j] * v[:, j]
    return np.sqrt(out, out=out)


def unit_rows(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return (unit vectors (N, 3), lengths (N,)) of the rows of v; a zero row gives NaN."""
    n = row_norms(v)
    with np.errstate(divide="ignore", invalid="ignore"):
        return v / n[:, None], n


def rows_all(mask: np.ndarray) -> np.ndarray:
    """
    Return the rows of a boolean (N, C) array that are True in every column, as (N,) bool.

    Column by column: the same answer as ``mask.all(axis=1)`` several times faster on
    rows of 3 (numpy reduces short rows one at a time).
    """
    out = np.ones(len(mask), dtype=bool)
    for j in range(mask.shape[1]):
        out &= mask[:, j]
    return out


def finite_rows(points: np.ndarray) -> np.ndarray:
    """(N,) bool: the rows of (N, C) ``points`` whose every coordinate is finite."""
    return rows_all(np.isfinite(points))


def frame_rows(t_index: np.ndarray) -> list[tuple[int, slice | np.ndarray]]:
    """
    Return (step, rows) for each future step in ``t_index`` (K,), in increasing order.

    ``rows`` is a slice where the step's rays are contiguous (a sample's rays come frame
    after frame), else a boolean mask: the same rows either way, without a mask and a
    copy per array and frame.
    """
    t_index = np.asarray(t_index).reshape(-1)
    steps = np.unique(t_index)
    if np.all(t_index[1:] >= t_index[:-1]):
        starts = np.searchsorted(t_index, steps, side="left")
        ends = np.searchsorted(t_index, steps, side="right")
        return [(int(k), slice(int(a), int(b))) for k, a, b in zip(steps, starts, ends)]
    return [(int(k), t_index == k) for k in steps]


def point_at_depth(origins: np.ndarray, directions: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """Return origin + depth * direction for unit directions (..., 3) and depths (...) in metres."""
    return origins + directions * depth[..., None]


def points_along_rays(origins: np.ndarray, ends: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """
    Predicted points P = O + lambda_hat * d, d = (Q - O) / |OQ|, as (N, 3) float64.

    ``depth`` (N,) is lambda_hat in metres (a rendered or fitted depth); a NaN depth, or
    a zero-length ray, gives a NaN row ("no prediction" for the metrics).
    """
    o = as_points("origins", origins)
    q = as_points("ends", ends)
    lam = np.asarray(depth, dtype=np.float64).reshape(-1)
    if not (len(o) == len(q) == len(lam)):
        raise ValueError(f"origins ({len(o)}), ends ({len(q)}) and depth ({len(lam)}) must match")
    d, _ = unit_rows(q - o)
    return point_at_depth(o, d, lam)


def as_points(name: str, a: np.ndarray) -> np.ndarray:
    """Return ``a`` as an (N, 3) float64 array; ValueError naming it when it has another shape."""
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name} must have shape (N, 3), got {arr.shape}")
    return arr
