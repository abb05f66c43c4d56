"""
One sample's figures: every method's forecast scored, pictured and added up.

``evaluate`` (evaluate.py) scores a log's samples one after another in its own process,
or spreads them over worker processes (workers.py); either way each sample goes through
``score_sample`` into a ``Scores``. A worker scores each sample into fresh accumulators
and the main process merges them in sample order (``Scores.merge``): every sum then
grows by the same terms in the same order as in one process, so the figures are the
same bit for bit.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..config import Config
from ..core.render import ray_visibility
from ..io.frames import Sample
from .breakdown import Breakdown, plot_breakdown
from .classes import ClassScores
from .accumulator import MetricAccumulator
from .occupancy_metrics import OccupancyAccumulator
from .plots import plot_bev_forecast, plot_rendered_vs_real
from .predictors import (METHOD_LABELS, PastReturnsPredictor, Prediction, Predictor,
                         score_depths)

__all__ = ["OccupancyScores", "Scores", "score_sample", "scoring_order"]


def scoring_order(names: Sequence[str]) -> list[str]:
    """
    Return the methods in the order their metrics are added: "model + past returns" last.

    Its points are the model's and the ray tracing's, ray for ray; scored after both, its
    Chamfer distances reuse their nearest-neighbour queries (metrics._RealClouds). Each
    method has its own accumulator, so the order changes no figure.
    """
    return sorted(names, key=lambda name: name == PastReturnsPredictor.name)


class OccupancyScores:
    """Occupancy IoU / AP against ground truth, per grid method (simulated bags only)."""

    def __init__(self, config: Config):
        self.grid = config.grid
        self.times = config.horizon.output_times_s
        self.by_method: dict[str, Any] = {}
        self.samples = 0

    def add(self, truth, sample: Sample, predictions: dict[str, Prediction]) -> None:
        gt = np.stack([truth.occupancy(int(s), sample.T_world_ref, self.grid)
                       for s in sample.output_stamps_ns])
        t_in = sample.input_points[:, 3].astype(np.int64)
        free, hit = ray_visibility(sample.input_origins[t_in], sample.input_points[:, :3],
                                   self.grid)
        for name, prediction in predictions.items():
            if prediction.occupancy is None:
                continue
            acc = self.by_method.setdefault(name, OccupancyAccumulator(self.times))
            acc.add(prediction.occupancy.astype(np.float32, copy=False), gt, free | hit)
        self.samples += 1

    def report(self) -> dict[str, Any]:
        return {**{name: acc.summary() for name, acc in self.by_method.items()},
                "samples": self.samples}

    def merge(self, other: OccupancyScores) -> None:
        """Add another OccupancyScores' samples (one sample's: the same sums as add)."""
        for name, acc in other.by_method.items():
            self.by_method.setdefault(name, OccupancyAccumulator(self.times)).merge(acc)
        self.samples += other.samples


@dataclass
class Scores:
    """
    Every accumulator of an evaluation, or of one sample scored in a worker.

    ``by_method``: the ray metrics of each method (its name: MetricAccumulator);
    ``occupancy``: IoU / AP against ground truth (simulated bags); ``rays``: the per-ray
    breakdown (``--breakdown``); ``classes``: the scores per class (``--by-class``).
    """

    by_method: dict[str, MetricAccumulator]
    occupancy: OccupancyScores
    rays: Breakdown | None = None
    classes: ClassScores | None = None

    @classmethod
    def new(cls, config: Config, methods: Sequence[str], protocol: str,
            breakdown: bool = False, by_class: bool = False) -> Scores:
        """Return empty accumulators for ``methods`` (names, in table order)."""
        times = config.horizon.output_times_s
        return cls({name: MetricAccumulator(times, protocol) for name in methods},
                   OccupancyScores(config),
                   Breakdown(config.grid, list(methods)) if breakdown else None,
                   ClassScores(times, protocol, list(methods)) if by_class else None)

    def merge(self, other: Scores) -> None:
        """
        Add the sums of ``other``, one sample's scores (workers.py), to these.

        Merged sample by sample in sample order, the figures are those of scoring every
        sample here. Scores per class are not merged (``--by-class`` runs in one process).
        """
        if other.classes is not None:
            raise ValueError("scores per class are kept in one process, not merged")
        for name, acc in other.by_method.items():
            self.by_method[name].merge(acc)
        self.occupancy.merge(other.occupancy)
        if other.rays is not None:
            self.rays.merge(other.rays)


def score_sample(sample: Sample, index: int, methods: Sequence[Predictor], scores: Scores,
                 truth, config: Config, out_dir: Path, n_plots: int) -> None:
    """
    Forecast ``sample`` with every method, add its figures to ``scores``, plot the first few.

    ``index``: the sample's place in the evaluation (the first ``n_plots`` are pictured:
    bev_<index>.png, cloud_<index>.png, with ``scores.rays`` also the breakdown's);
    ``truth``: the bag's GroundTruth, or None (real logs: no occupancy scores).
    """
    predictions = {m.name: m.predict(sample) for m in methods}
    scored = {name: score_depths(scores.by_method[name], sample, predictions[name].depth,
                                 config.grid) for name in scoring_order(predictions)}
    points = {name: scored[name] for name in predictions}
    if truth is not None:
        scores.occupancy.add(truth, sample, predictions)
    if scores.classes is not None:
        scores.classes.add(sample, {name: p.depth for name, p in predictions.items()},
                           config.grid)
    if index < n_plots:
        _plot_sample(sample, predictions, points, config, out_dir, index)
    if scores.rays is not None:
        depths = {name: p.depth for name, p in predictions.items()}
        table = scores.rays.add_sample(sample, depths)
        if index < n_plots:
            plot_breakdown(table, sample, depths, config.grid, out_dir, index, METHOD_LABELS)


def _plot_sample(sample: Sample, predictions: dict[str, Prediction],
                 points: dict[str, np.ndarray], config: Config, out_dir: Path, i: int) -> None:
    """
    Write the plots of one sample.

    bev_<i>.png: the first grid method's occupancy beside the real future scan;
    cloud_<i>.png: the first method's rendered future cloud beside the real one.
    """
    grid, times = config.grid, config.horizon.output_times_s
    t_index = sample.output_points[:, 3].astype(np.int64)
    real = [sample.output_points[t_index == k, :3] for k in range(len(times))]
    grid_method = next((name for name, p in predictions.items() if p.occupancy is not None), None)
    if grid_method is None:
        return
    label = METHOD_LABELS.get(grid_method, grid_method)
    t0 = f"t0 = {sample.stamp_ns * 1e-9:.2f} s"
    # The road: the height below which 10% of the past returns lie; the BEV shows what
    # stands above it (one voxel of margin).
    z_min = None
    title = f"{label} forecast vs real scan, {t0}"
    if len(sample.input_points):
        z_min = float(np.percentile(sample.input_points[:, 2], 10)) + grid.voxel_size
        title = f"{label} forecast (max over z above {z_min:.1f} m) vs real scan, {t0}"
    plot_bev_forecast(predictions[grid_method].occupancy, real, sample.output_origins, grid,
                      times, out_dir / f"bev_{i}.png", title=title, z_min_m=z_min)
    first = next(iter(points))
    pred = points[first]
    finite = np.isfinite(pred).all(axis=1)
    rendered = [pred[(t_index == k) & finite] for k in range(len(times))]
    plot_rendered_vs_real(rendered, real, grid, times, out_dir / f"cloud_{i}.png",
                          title=f"rendered ({METHOD_LABELS.get(first, first)}) "
                                f"vs real future cloud, {t0}")
