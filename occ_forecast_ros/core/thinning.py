"""
Fewer returns a sweep: the voxel filter that SLAM tools apply to their keyframes.

Real logs often keep their sweeps voxel-downsampled (an OS1-64's SLAM keyframes hold
about 13k of its 65k returns), and a network trained on full sweeps alone fills space
differently from them. ``voxel_filter`` keeps the first return of each occupied cube of
a given edge; ``voxel_thin`` searches the edge that leaves about a target count (what
`convert/forms` writes as the thinned forms of a real drive); ``thin_inputs`` filters
every input sweep of a Sample, as training's density augmentation does
(``train.thin_inputs``: docs/training.md).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..io.frames import Sample

__all__ = ["voxel_filter", "voxel_thin", "thin_inputs"]


def voxel_filter(points: np.ndarray, edge: float) -> np.ndarray:
    """Return the sorted indices of the first return in each occupied cube of ``edge`` metres."""
    pts = np.asarray(points, np.float64).reshape(-1, 3)
    if len(pts) == 0:
        return np.arange(0)
    ijk = np.floor(pts / edge).astype(np.int64)
    ijk -= ijk.min(axis=0)
    span = ijk.max(axis=0) + 1
    key = (ijk[:, 0] * span[1] + ijk[:, 1]) * span[2] + ijk[:, 2]  # one integer per cube
    _, first = np.unique(key, return_index=True)
    return np.sort(first)


def voxel_thin(points: np.ndarray, target: int) -> np.ndarray:
    """
    Return the indices of about ``target`` returns, one per occupied cube (a voxel filter).

    The cube's edge is searched per cloud (bisection on its logarithm) so that the number
    of occupied cubes comes within 5 % of target; the first return of each cube is kept,
    in the cloud's order. A cloud of no more than target returns is kept whole.
    """
    pts = np.asarray(points, np.float64).reshape(-1, 3)
    if len(pts) <= target:
        return np.arange(len(pts))
    lo, hi = np.log(0.01), np.log(10.0)
    best = voxel_filter(pts, np.exp(hi))
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        kept = voxel_filter(pts, np.exp(mid))
        if abs(len(kept) - target) <= 0.05 * target:
            return kept
        if len(kept) > target:
            lo = mid
        else:
            hi, best = mid, kept
    return best


def thin_inputs(sample: Sample, edge: float) -> Sample:
    """
    Return ``sample`` with every input sweep voxel-filtered at ``edge`` metres.

    Each sweep is filtered on its own (its returns, in the reference frame), as a SLAM
    tool filters each keyframe; the future returns, which a forecast is scored on, are
    left as they are.
    """
    pts = sample.input_points
    keep = []
    for t in range(sample.n_input):
        rows = np.flatnonzero(pts[:, 3] == t)
        keep.append(rows[voxel_filter(pts[rows, :3], edge)])
    return replace(sample, input_points=pts[np.concatenate(keep)])
