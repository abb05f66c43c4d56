"""
Predictors: every method that `evaluate`, training validation and `make demo` score.

A predictor turns a Sample into a depth along each of its future query rays (origin =
the future sensor origin, direction = towards the real return); ``score_depths`` turns
the depths into predicted points and feeds them to ``accumulator.MetricAccumulator``, the
one accumulator of every figure. Grid methods also give an occupancy probability grid,
which the occupancy metrics and the BEV pictures use.

    name                label                 what
    model               model                 the network's density, carved where the newest
                                              sweep saw empty space (free_space.py), rendered
                                              (median depth, or the expectation)
    model_past          model + past returns  the model's depth where the past returns around
                                              a ray disagree, the nearest one's range where
                                              they lie on one surface (core/past_returns.py)
    ray_tracing         ray tracing (paper)   nearest-angle past return (baseline.py)
    voxel_ray_tracing   voxel ray tracing     opaque grid of past returns (baseline.py)
    node                node (rendered points) published points through a surface fit
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, Protocol

import numpy as np
import torch

from .baseline import aggregate_occupancy, nearest_angle_depths, voxel_ray_tracing_depths
from ..config import Config
from ..core.batch import collate_samples
from ..core.engines import Engine, TorchEngine
from ..core.free_space import carve, check_free_space, seen_by_newest_sweep
from ..io.frames import Sample
from .accumulator import MetricAccumulator
from ..core.past_returns import PastReturnRule, consistent_past_surface, nearest_angle_returns
from ..core.rays import as_points, frame_rows, point_at_depth, unit_rows
from ..core.render import (MEDIAN_EARLY_STOP_EPS, check_depth_estimate, occupancy_probability,
                           render)
from .surface_fit import depths_from_points

__all__ = ["Prediction", "Predictor", "ModelPredictor", "PastNeighbours", "PastReturnsPredictor",
           "RayTracingPredictor",
           "VoxelRayTracingPredictor", "PublishedPointsPredictor", "score_depths",
           "predictors_for", "labelled", "METHOD_LABELS"]

#: Table labels of the metrics.json method keys.
METHOD_LABELS = {
    "model": "model",
    "model_past": "model + past returns",
    "ray_tracing": "ray tracing (paper)",
    "voxel_ray_tracing": "voxel ray tracing",
    "node": "node (rendered points)",
}


@dataclass
class Prediction:
    """
    A method's forecast for one sample: depth per query ray and, optionally, occupancy.

    depth: (K,) float64 metres along each query ray of the sample, NaN where the
    method has none. occupancy: [T_out, Z, Y, X] probability, or None (no grid).
    """

    depth: np.ndarray
    occupancy: np.ndarray | None = None


class Predictor(Protocol):
    name: str

    def predict(self, sample: Sample) -> Prediction: ...


def score_depths(acc: MetricAccumulator, sample: Sample, depth: np.ndarray, grid) -> np.ndarray:
    """Add one sample's predicted depths to ``acc``; returns the predicted points (K, 3)."""
    origins, ends, t_index, directions = _SAMPLE_RAYS(sample)
    lam = np.asarray(depth, dtype=np.float64).reshape(-1)
    if len(lam) != len(ends):
        raise ValueError(f"{len(ends)} query rays, {len(lam)} depths")
    pred = point_at_depth(origins, directions, lam)  # = points_along_rays(origins, ends, depth)
    acc.add_sample(t_index, origins, ends, pred, grid)
    return pred


class _LastSampleRays:
    """
    The query rays of the last sample scored, in float64, with their unit directions.

    Every method of a sample is scored on the same rays: converted and normalised once
    (as points_along_rays forms them) instead of once per method.
    """

    def __init__(self):
        self._last: tuple[Sample, tuple[np.ndarray, ...]] | None = None

    def __call__(self, sample: Sample) -> tuple[np.ndarray, ...]:
        if self._last is None or self._last[0] is not sample:
            origins, ends, t_index = sample.output_rays()
            o, q = as_points("origins", origins), as_points("ends", ends)
            self._last = (sample, (o, q, t_index, unit_rows(q - o)[0]))
        return self._last[1]


_SAMPLE_RAYS = _LastSampleRays()


class ModelPredictor:
    """
    The network: density from the past occupancy, rendered along the query rays.

    free_space "carve" zeroes the density where the newest input sweep saw empty space
    (core/free_space.py), "keep" renders the network's density as it is. The depth of a
    ray is its median termination distance or its expectation. ``engine`` runs the network
    (core/engines.py: torch, OpenVINO or ONNX Runtime); None = the torch model in fp32.
    """

    name = "model"

    def __init__(self, model: torch.nn.Module, config: Config, device: torch.device | str = "cpu",
                 depth_estimate: str = "median", free_space: str = "carve",
                 engine: Engine | None = None):
        self.depth_estimate = check_depth_estimate(depth_estimate)
        self.free_space = check_free_space(free_space)
        self.device = torch.device(device)
        self.model = model.to(self.device).eval()
        self.config = config
        self._last: tuple[Sample, Prediction] | None = None  # PastReturnsPredictor reuses it
        self.engine = engine if engine is not None else TorchEngine(self.model)

    def predict(self, sample: Sample) -> Prediction:
        if self._last is not None and self._last[0] is sample:
            return self._last[1]
        prediction = self._predict(sample)
        self._last = (sample, prediction)
        return prediction

    def _predict(self, sample: Sample) -> Prediction:
        with torch.inference_mode():
            # The newest sweep is traced once, for carving and the network's input alike.
            needs_trace = self.free_space == "carve" or self.config.model.free_space_input
            seen = seen_by_newest_sweep(sample, self.config.grid) if needs_trace else None
            batch = collate_samples([sample], self.config, self.device,
                                    seen=[seen] if seen is not None else None)
            sigma = self.engine(batch.occupancy).float()
            if self.free_space == "carve":
                sigma = carve(sigma, seen.carvable)
            # The median alone is kept: it is the same with the walk stopped after it.
            eps = MEDIAN_EARLY_STOP_EPS if self.depth_estimate == "median" else 0.0
            result = render(sigma, batch.origins, batch.ends, batch.t_index, batch.valid,
                            self.config.grid, early_stop_eps=eps)
            depth = result.estimate(self.depth_estimate)[0].cpu().numpy().astype(np.float64)
            depth[~result.valid[0].cpu().numpy()] = np.nan
            prob = occupancy_probability(sigma)[0].cpu().numpy()
        return Prediction(depth[:len(sample.output_points)], prob)


class PastNeighbours:
    """
    The ``k`` past returns nearest in angle to every query ray of a sample, once per sample.

    Per future frame, seen from its origin (core/past_returns.nearest_angle_returns):
    (ranges, angles), each (K, k), in the sample's ray order. ``ray_tracing`` reads the
    first column, ``model_past`` all of them; sharing the one k-d tree per frame saves the
    second (the first column is the k = 1 query's answer: the same exact search).
    """

    def __init__(self, k: int):
        self.k = k
        self._last: tuple[Sample, tuple[np.ndarray, np.ndarray]] | None = None

    def __call__(self, sample: Sample) -> tuple[np.ndarray, np.ndarray]:
        if self._last is not None and self._last[0] is sample:
            return self._last[1]
        _, ends, t_index = sample.output_rays()
        ranges = np.full((len(ends), self.k), np.nan)
        angles = np.full((len(ends), self.k), np.nan)
        past = np.asarray(sample.input_points[:, :3], dtype=np.float64)  # once, not per frame
        for k, rays in frame_rows(t_index):
            ranges[rays], angles[rays] = nearest_angle_returns(
                past, sample.output_origins[k], ends[rays], self.k)
        self._last = (sample, (ranges, angles))
        return ranges, angles


class PastReturnsPredictor:
    """
    The network's forecast, kept sharp by the past returns where they agree (beyond the paper).

    A query ray whose nearest past returns (seen from the future origin) lie on one
    surface (core/past_returns.consistent_past_surface) takes the nearest one's range, the
    paper baseline's depth; every other ray the model's rendered depth. The model's
    prediction of the same sample is computed once and shared with ``model``, the past
    returns with ``ray_tracing`` (``neighbours``).
    """

    name = "model_past"

    def __init__(self, model: ModelPredictor, rule: PastReturnRule = PastReturnRule(),
                 neighbours: PastNeighbours | None = None):
        self.model = model
        self.rule = rule
        self.neighbours = neighbours if neighbours is not None else PastNeighbours(rule.k)

    def predict(self, sample: Sample) -> Prediction:
        forecast = self.model.predict(sample)
        ranges, angles = self.neighbours(sample)
        from_past = consistent_past_surface(ranges, angles, self.rule)
        return Prediction(np.where(from_past, ranges[:, 0], forecast.depth), forecast.occupancy)


class RayTracingPredictor:
    """
    The paper's baseline: the past return nearest in angle (no grid).

    ``neighbours``: take it from the past returns another method of the same samples
    looks up (PastNeighbours); None: look it up here (baseline.nearest_angle_depths).
    """

    name = "ray_tracing"

    def __init__(self, neighbours: PastNeighbours | None = None):
        self.neighbours = neighbours

    def predict(self, sample: Sample) -> Prediction:
        if self.neighbours is None:
            return Prediction(nearest_angle_depths(sample))
        return Prediction(self.neighbours(sample)[0][:, 0].copy())


class VoxelRayTracingPredictor:
    """The opaque grid of past returns, rendered in float64."""

    name = "voxel_ray_tracing"

    def __init__(self, config: Config):
        self.grid = config.grid
        self.n_output = config.horizon.n_output

    def predict(self, sample: Sample) -> Prediction:
        grid = aggregate_occupancy(sample, self.grid)[0, 0].cpu().numpy()
        return Prediction(voxel_ray_tracing_depths(sample, self.grid),
                          np.broadcast_to(grid, (self.n_output,) + grid.shape))


class PublishedPointsPredictor:
    """
    Point-cloud forecasts (the node's ``~/output/future_points``) through a surface fit.

    The surface fit of ``surface_fit.depths_from_points``, the paper's way of scoring point
    clouds.

    ``points_for(sample)`` gives the forecast made at the sample's t0 as a list of
    (N_k, 3) arrays in the sample's reference frame, one per future step, or None when
    no forecast was made then (every depth NaN).
    """

    name = "node"

    def __init__(self, points_for: Callable[[Sample], list[np.ndarray] | None]):
        self.points_for = points_for

    def predict(self, sample: Sample) -> Prediction:
        origins, ends, t_index = sample.output_rays()
        depth = np.full(len(ends), np.nan)
        steps = self.points_for(sample)
        if steps is None:
            return Prediction(depth)
        for k, points in enumerate(steps):
            rays = t_index == k
            if rays.any() and len(points):
                depth[rays] = depths_from_points(points, sample.output_origins[k],
                                                 ends[rays] - origins[rays])
        return Prediction(depth)


def predictors_for(config: Config, model: torch.nn.Module | None = None,
                   device: torch.device | str = "cpu", depth_estimate: str = "median",
                   free_space: str = "carve", past_returns: bool = True,
                   engine: Engine | None = None) -> list[Predictor]:
    """
    Return the model (when given) and both baselines, in the order the tables show them.

    ``past_returns``: with a model, also the model kept sharp by the past returns
    (PastReturnsPredictor). ``engine`` runs the model's network (ModelPredictor).
    """
    methods: list[Predictor] = []
    neighbours = None
    if model is not None:
        network = ModelPredictor(model, config, device, depth_estimate, free_space, engine)
        methods.append(network)
        if past_returns:
            rule = PastReturnRule()
            neighbours = PastNeighbours(rule.k)
            methods.append(PastReturnsPredictor(network, rule, neighbours))
    methods += [RayTracingPredictor(neighbours), VoxelRayTracingPredictor(config)]
    return methods


def labelled(summaries: Mapping[str, dict]) -> dict[str, dict]:
    """{table label: summary} of {method name: summary}, for accumulator.format_table."""
    return {METHOD_LABELS.get(name, name): s for name, s in summaries.items()}
