"""
The past returns along a ray, and the forecast that keeps them where they agree.

Seen from a future sensor origin, the past returns nearest in angle to a query ray tell
where the ray would end if the world stood still: that is the paper's ray-tracing
baseline (evaluation/baseline.py), which takes the single nearest one. It is sharper
than any voxel grid where the past returns lie on one surface around the ray (a road, a
wall: the range of a return is exact, a voxel's depth on a grazing ray is metres off),
and wrong where they do not: at the edge of an object, in a gap between sparse returns,
or where no past return lies near the ray at all.

``past_return_depths`` makes the forecast of one future frame out of both: a ray whose
``k`` nearest past returns all lie within ``max_angle_deg`` of it, with ranges within a
factor ``max_range_ratio`` of each other, takes the nearest one's range (the baseline's
depth); every other ray takes the network's rendered depth. This goes beyond the paper,
whose model starts from nothing; docs/evaluation.md "The past returns as a prior" gives
what it is worth on a real drive and on the simulated held-out sets.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pykdtree.kdtree import KDTree

from .rays import unit_rows

__all__ = ["MIN_PAST_RANGE_M", "PastReturnRule", "nearest_angle_returns",
           "consistent_past_surface", "past_return_depths"]

#: Past returns this close to the origin carry no direction; left out, as in the
#: authors' ray-tracing baseline.
MIN_PAST_RANGE_M = 0.01
#: Points per leaf of the k-d tree of past directions (BENCHMARKS.md "Evaluation speed").
PAST_LEAF_SIZE = 64


@dataclass(frozen=True)
class PastReturnRule:
    """
    When the past returns around a query ray count as one surface.

    k: how many returns nearest in angle are compared. max_angle_deg: the farthest of
    them may lie this far from the ray (0.4 deg: the beam spacing of a 64-beam LiDAR,
    so a ray in a gap between scan lines does not qualify). max_range_ratio: the
    largest of their ranges over the smallest (1.5: a surface seen at a grazing angle
    spreads its ranges, an object edge in front of a background far more).
    """

    k: int = 4
    max_angle_deg: float = 0.4
    max_range_ratio: float = 1.5

    def __post_init__(self):
        if self.k < 1:
            raise ValueError(f"PastReturnRule.k = {self.k} must be at least 1")
        if not self.max_angle_deg > 0 or not self.max_range_ratio >= 1:
            raise ValueError(f"PastReturnRule: max_angle_deg = {self.max_angle_deg} must be "
                             f"> 0 and max_range_ratio = {self.max_range_ratio} >= 1")


def nearest_angle_returns(past: np.ndarray, origin: np.ndarray, ends: np.ndarray, k: int = 1
                          ) -> tuple[np.ndarray, np.ndarray]:
    """
    Return the ``k`` points of ``past`` nearest in angle to each ray from ``origin``.

    Rays run from ``origin`` (3,) towards ``ends`` (K, 3); ``past`` is (M, 3). Returns
    (ranges (K, k), angles (K, k) in radians), nearest first, both float64: the range from
    ``origin`` of each chosen past point and its angle to the ray. Rows are NaN for a
    zero-length ray; all of it is NaN when no past point lies farther than
    ``MIN_PAST_RANGE_M`` from the origin, and columns beyond the number of past points
    are NaN.
    """
    origin = np.asarray(origin, dtype=np.float64).reshape(3)
    ranges = np.full((len(ends), k), np.nan)
    angles = np.full((len(ends), k), np.nan)
    past_dir, past_range = unit_rows(np.asarray(past, np.float64).reshape(-1, 3) - origin)
    keep = past_range > MIN_PAST_RANGE_M
    query_dir, query_range = unit_rows(np.asarray(ends, np.float64).reshape(-1, 3) - origin)
    ok = query_range > 0
    n_keep = int(keep.sum())
    if not n_keep or not ok.any():
        return ranges, angles
    # For unit vectors the chord |u - v| = 2 sin(angle / 2) grows with the angle, so the
    # Euclidean nearest neighbours are the nearest in angle. pykdtree (exact, float64)
    # builds and queries several times faster than scipy's cKDTree; leaves of 64 points
    # instead of 16 build the tree of 600k past directions in half the time and query it
    # as fast (the same picks: the search is exact).
    n = min(k, n_keep)
    tree = KDTree(_rows(past_dir, keep), leafsize=PAST_LEAF_SIZE)
    chord, nearest = tree.query(_rows(query_dir, ok), k=n)
    chord, nearest = chord.reshape(-1, n), nearest.reshape(-1, n)
    rows = slice(None) if ok.all() else np.flatnonzero(ok)
    ranges[rows, :n] = _rows(past_range, keep)[nearest]
    angles[rows, :n] = 2 * np.arcsin(np.clip(chord / 2, 0, 1))
    return ranges, angles


def _rows(a: np.ndarray, keep: np.ndarray) -> np.ndarray:
    """a[keep], without the copy when every row is kept (nearly always: 600k past rows)."""
    return a if keep.all() else a[keep]


def consistent_past_surface(ranges: np.ndarray, angles: np.ndarray, rule: PastReturnRule
                            ) -> np.ndarray:
    """(K,) bool: the rays whose ``rule.k`` nearest past returns lie on one surface."""
    if ranges.shape[1] < rule.k:
        return np.zeros(len(ranges), dtype=bool)
    r, a = ranges[:, :rule.k], angles[:, :rule.k]
    with np.errstate(invalid="ignore", divide="ignore"):
        near = np.all(a <= np.radians(rule.max_angle_deg), axis=1)
        level = np.max(r, axis=1) <= rule.max_range_ratio * np.min(r, axis=1)
    return near & level


def past_return_depths(model_depth: np.ndarray, past: np.ndarray, origin: np.ndarray,
                       ends: np.ndarray, rule: PastReturnRule = PastReturnRule()
                       ) -> tuple[np.ndarray, np.ndarray]:
    """
    Return the forecast depth of each ray of one future frame, and where it is the past's.

    ``model_depth`` (K,) is the network's rendered depth along the rays from ``origin``
    towards ``ends`` (K, 3); ``past`` (M, 3) holds every past return, in the same frame.
    Returns (depth (K,), from_past (K,) bool): a ray on a consistent past surface
    (``consistent_past_surface``) takes the nearest past return's range, every other ray
    keeps ``model_depth``.
    """
    model_depth = np.asarray(model_depth, dtype=np.float64).reshape(-1)
    if len(model_depth) != len(ends):
        raise ValueError(f"model_depth has {len(model_depth)} rays, ends {len(ends)}")
    ranges, angles = nearest_angle_returns(past, origin, ends, rule.k)
    from_past = consistent_past_surface(ranges, angles, rule)
    return np.where(from_past, ranges[:, 0], model_depth), from_past
