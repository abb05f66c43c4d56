"""
Occupancy forecasts scored against ground-truth occupancy (simulated data).

Real LiDAR logs have no ground-truth occupancy, which is why the paper evaluates through
rendered depths; a simulator knows the world, so there the forecast probability of
each voxel can be compared with the truth directly, for any method (the network's
``occupancy_probability(sigma)``, or the ray-tracing baseline's binary grid):

* **IoU** at a threshold: predicted occupied = probability >= threshold;
  IoU = TP / (TP + FP + FN), pooled over every voxel of every sample of a horizon.
* **AP** (average precision): the exact step-wise area under the precision-recall curve
  over the sorted probabilities, AP = sum_n (R_n - R_(n-1)) P_n over the distinct
  probability thresholds (the definition of scikit-learn's ``average_precision_score``;
  ties are one threshold). AP is computed exactly per sample and horizon and averaged
  over samples: pooling exact AP over hundreds of full grids would need every
  probability of every sample in memory.

Each metric is reported over the whole grid (``all``) and split by a ``visible`` mask
given by the caller (voxels seen at t0, e.g. crossed by or holding a t0 ray, vs the
``occluded`` rest), because forecasting what was never seen is the harder half.
A sample whose region holds no occupied voxel has no AP there (counted, left out).
"""
from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from .accumulator import time_key

__all__ = ["average_precision", "iou_counts", "OccupancyAccumulator", "REGIONS",
           "format_occupancy_table"]

REGIONS = ("all", "visible", "occluded")


def _to_numpy(a: Any) -> np.ndarray:
    if hasattr(a, "detach"):  # torch.Tensor, without importing torch here
        a = a.detach().cpu().numpy()
    return np.asarray(a)


def average_precision(scores: np.ndarray, labels: np.ndarray) -> float:
    """
    Exact step-wise average precision, AP = sum_n (R_n - R_(n-1)) P_n.

    Thresholds are the distinct scores in descending order; at each, precision P_n and
    recall R_n count every item scoring at least that threshold (tied scores enter
    together). Same value as ``sklearn.metrics.average_precision_score``.
    Returns NaN when there is no positive label (recall is undefined).
    """
    s = _to_numpy(scores).reshape(-1)
    # Sort in the scores' own precision (float32 grids sort twice as fast as float64).
    s = s.astype(np.float32 if s.dtype == np.float32 else np.float64, copy=False)
    y = _to_numpy(labels).reshape(-1).astype(bool)
    if s.shape != y.shape:
        raise ValueError(f"scores ({s.size}) and labels ({y.size}) must have the same size")
    n_pos = int(y.sum())
    if n_pos == 0:
        return math.nan
    order = np.argsort(-s)
    s, y = s[order], y[order]
    # Last index of every run of equal scores: the thresholds.
    last = np.r_[np.nonzero(np.diff(s))[0], s.size - 1]
    tp = np.cumsum(y)[last]
    precision = tp / (last + 1)
    recall = tp / n_pos
    return float(np.sum(np.diff(np.r_[0.0, recall]) * precision))


def iou_counts(prob: np.ndarray, gt: np.ndarray, threshold: float) -> tuple[int, int, int]:
    """(TP, FP, FN) of ``prob >= threshold`` against boolean ``gt`` (same shape)."""
    pred = _to_numpy(prob) >= threshold
    truth = _to_numpy(gt).astype(bool)
    tp = int(np.count_nonzero(pred & truth))
    fp = int(np.count_nonzero(pred & ~truth))
    fn = int(np.count_nonzero(~pred & truth))
    return tp, fp, fn


class OccupancyAccumulator:
    """
    IoU and AP of forecast occupancy per future time and region, over samples.

    Parameters
    ----------
    times_s
        Future times of the T forecast steps, seconds.
    threshold
        Probability at or above which a voxel counts as occupied for IoU.

    """

    def __init__(self, times_s: Sequence[float], threshold: float = 0.5):
        self.times_s = tuple(float(t) for t in times_s)
        if not self.times_s:
            raise ValueError("times_s must name at least one future time")
        if not 0.0 < threshold <= 1.0:
            raise ValueError(f"threshold = {threshold!r} must be in (0, 1]")
        self.threshold = float(threshold)
        self.keys = tuple(time_key(t) for t in self.times_s)
        self._acc = [{r: {"tp": 0, "fp": 0, "fn": 0, "ap_sum": 0.0, "ap_samples": 0,
                          "ap_undefined": 0, "voxels": 0} for r in REGIONS}
                     for _ in self.times_s]
        self.samples = 0

    def add(self, prob: Any, gt: Any, visible: Any | None = None) -> None:
        """
        Add one sample.

        Parameters
        ----------
        prob
            [T, Z, Y, X] forecast occupancy probability in [0, 1] (numpy or torch).
        gt
            [T, Z, Y, X] bool true occupancy at the same times, same grid.
        visible
            [Z, Y, X] bool voxels visible at t0, or None (then only ``all``).

        """
        p = _to_numpy(prob).astype(np.float32, copy=False)
        g = _to_numpy(gt).astype(bool, copy=False)
        T = len(self.times_s)
        if p.ndim != 4 or p.shape[0] != T:
            raise ValueError(f"prob must be [T={T}, Z, Y, X], got shape {p.shape}")
        if g.shape != p.shape:
            raise ValueError(f"gt shape {g.shape} does not match prob shape {p.shape}")
        masks: dict[str, np.ndarray | None] = {"all": None}
        if visible is not None:
            vis = _to_numpy(visible).astype(bool, copy=False)
            if vis.shape != p.shape[1:]:
                raise ValueError(f"visible shape {vis.shape} does not match the grid {p.shape[1:]}")
            masks["visible"] = vis
            masks["occluded"] = ~vis
        for k in range(T):
            for region, mask in masks.items():
                pk = p[k] if mask is None else p[k][mask]
                gk = g[k] if mask is None else g[k][mask]
                acc = self._acc[k][region]
                tp, fp, fn = iou_counts(pk, gk, self.threshold)
                acc["tp"] += tp
                acc["fp"] += fp
                acc["fn"] += fn
                acc["voxels"] += int(pk.size)
                ap = average_precision(pk, gk)
                if math.isnan(ap):
                    acc["ap_undefined"] += 1
                else:
                    acc["ap_sum"] += ap
                    acc["ap_samples"] += 1
        self.samples += 1

    def merge(self, other: OccupancyAccumulator) -> None:
        """Add the counts and sums of ``other`` (the same times and threshold) to these."""
        if (other.times_s, other.threshold) != (self.times_s, self.threshold):
            raise ValueError(f"cannot merge occupancy scores of times {other.times_s}, "
                             f"threshold {other.threshold} into times {self.times_s}, "
                             f"threshold {self.threshold}")
        for mine, theirs in zip(self._acc, other._acc):
            for region in REGIONS:
                for name, value in theirs[region].items():
                    mine[region][name] += value
        self.samples += other.samples

    def summary(self) -> dict[str, dict[str, dict[str, float]]]:
        """
        Return IoU and AP per time and region, and their mean; NaN where no data.

        {"<time>": {region: {"iou", "ap", "tp", "fp", "fn", "voxels", "ap_samples",
        "ap_undefined"}}, ..., "mean": {region: {"iou", "ap"}}}; NaN where no data.
        """
        out: dict[str, dict[str, dict[str, float]]] = {}
        for key, acc_k in zip(self.keys, self._acc):
            out[key] = {}
            for region in REGIONS:
                a = acc_k[region]
                union = a["tp"] + a["fp"] + a["fn"]
                out[key][region] = {
                    "iou": a["tp"] / union if union else math.nan,
                    "ap": a["ap_sum"] / a["ap_samples"] if a["ap_samples"] else math.nan,
                    **{n: a[n] for n in ("tp", "fp", "fn", "voxels", "ap_samples", "ap_undefined")},
                }
        mean: dict[str, dict[str, float]] = {}
        for region in REGIONS:
            mean[region] = {}
            for name in ("iou", "ap"):
                vals = [out[k][region][name] for k in self.keys
                        if not math.isnan(out[k][region][name])]
                mean[region][name] = float(np.mean(vals)) if vals else math.nan
        out["mean"] = mean
        return out


def format_occupancy_table(summaries: Mapping[str, Mapping[str, Any]],
                           keys: Sequence[str] | None = None,
                           regions: Sequence[str] = REGIONS, digits: int = 3) -> str:
    """
    Return a Markdown table: rows = horizons, columns = (region, metric, method).

    Methods side by side.

    Parameters
    ----------
    summaries
        {method name: OccupancyAccumulator.summary()}.
    keys
        Rows; default every key of the first summary.
    regions
        The regions shown, in order.
    digits
        Decimals.

    """
    if not summaries:
        raise ValueError("format_occupancy_table needs at least one summary")
    methods = list(summaries)
    if keys is None:
        keys = list(next(iter(summaries.values())))
    cols = [(r, m, name) for r in regions for m in ("iou", "ap") for name in methods]
    header = ["horizon (s)"] + [f"{m.upper() if m == 'ap' else 'IoU'} {r} {name}"
                                for r, m, name in cols]
    lines = ["| " + " | ".join(header) + " |",
             "|" + "|".join(["---"] + ["---:"] * len(cols)) + "|"]
    for key in keys:
        cells = [str(key)]
        for r, m, name in cols:
            value = summaries[name].get(key, {}).get(r, {}).get(m)
            if value is None:
                cells.append("-")
            else:
                cells.append("n/a" if math.isnan(value) else f"{value:.{digits}f}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
