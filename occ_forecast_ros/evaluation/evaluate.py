"""
The paper's metrics for a checkpoint and both ray-tracing baselines.

The command is ``occ-forecast evaluate`` (commands/evaluate.py):

    occ-forecast evaluate --checkpoint CK --out DIR BAG...
    occ-forecast evaluate --baseline-only --preset NAME --out DIR BAG...

For every sample of the bags, each method (predictors.py: the model, the model kept
sharp by the past returns, the paper's nearest-angle ray tracing, the voxel ray
tracing) gives a depth along every future
query ray (origin = the sensor at the future time, end = the real return), and one
``metrics.MetricAccumulator`` per method scores P = O + depth * direction: near-field
L1, AbsRel, near-field and vanilla Chamfer, escaped rays, per horizon, under
``--protocol paper`` (default: the authors' averaging) or ``pooled``. Outputs:

* DIR/metrics.json: {"model": {"<horizon s>": {"l1", "absrel", "chamfer_near_field",
  "chamfer", "escaped", counts}, ..., "mean": {...}}, "model_past": {...}, "ray_tracing": {...},
  "voxel_ray_tracing": {...}, plus "occupancy" (IoU/AP per horizon) when the bag carries
  ground truth, and the run's settings ("protocol", "poses", ...) with, under "logs",
  each bag's pose source and LiDAR height above the road (core/samples.LogFrames);
* DIR/metrics.md: the Markdown table (metrics.format_table), also printed;
* DIR/bev_<i>.png (forecast occupancy per horizon beside the real future scan) and
  DIR/cloud_<i>.png (rendered future cloud beside the real one) for a few samples;
* with ``--forecasts`` (forecasts.py): each forecast's figures under its name, beside
  the other methods, and under "forecasts" what was read and dropped;
* with ``by_class=True`` (``--by-class``): metrics.json's "by_class" and metrics.md's
  class tables, the ray metrics per class of what each ray hit (classes.py);
* with ``breakdown=True`` (``--breakdown``): DIR/breakdown.md and DIR/breakdown.json,
  every method's per-ray L1 binned by range, surface, geometry and occlusion
  (breakdown.py), and DIR/breakdown_bev_<i>.png, DIR/breakdown_scanline_<i>.png.

Future sensor poses: ``--poses gt`` (default) uses the logged poses, as the paper does;
``--poses constant-velocity`` replaces them, for every method, by a constant-velocity
extrapolation of the last two input poses, as the online node must: every query ray
then starts at the extrapolated sensor origin and points at the real return.
"""
from __future__ import annotations

import json
import sys
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any, Iterator, Sequence

import numpy as np
import torch
from tqdm import tqdm

from ..io.bags import resolve_bags
from ..config import Config, ConfigError
from ..core.samples import (DatasetError, LogFrames, LogOptions, frames_from_bag,
                            samples_from_frames)
from ..io.frames import Frame, Sample
from .groundtruth import GroundTruth, GroundTruthMissing
from .metrics import METRIC_NAMES, PROTOCOLS, MetricAccumulator, format_table, json_safe
from .occupancy_metrics import OccupancyAccumulator, format_occupancy_table
from .breakdown import Breakdown, plot_breakdown
from .classes import ClassScores, format_class_tables
from .plots import plot_bev_forecast, plot_rendered_vs_real
from .predictors import (METHOD_LABELS, PastReturnsPredictor, Prediction, Predictor, labelled,
                         predictors_for, score_depths)
from ..core.engines import Selection
from ..core.render import ray_visibility
from ..io.transforms import extrapolate_constant_velocity, invert

POSE_MODES = ("gt", "constant-velocity")


def with_constant_velocity_poses(sample: Sample, input_poses_world: np.ndarray) -> Sample:
    """
    Return the sample with its future sensor poses replaced by a constant-velocity extrapolation.

    The real returns stay (they are the ground truth); the ray origins move to the
    extrapolated sensor positions.
    """
    poses_world = extrapolate_constant_velocity(sample.input_stamps_ns, input_poses_world,
                                                sample.output_stamps_ns)
    T_ref_output = invert(sample.T_world_ref) @ poses_world
    return replace(sample, T_ref_output=T_ref_output,
                   output_origins=T_ref_output[:, :3, 3].astype(np.float32))


def bag_samples(frames: LogFrames, config: Config, poses: str, stride: int) -> Iterator[Sample]:
    """Return the samples of one log's frames, with their future poses as ``poses`` asks."""
    pose_by_stamp: dict[int, np.ndarray] = {}

    def recording(frames: Iterator[Frame]) -> Iterator[Frame]:
        for f in frames:  # every frame's pose by stamp (small: 16 floats)
            pose_by_stamp[int(f.stamp_ns)] = np.asarray(f.T_world_sensor, dtype=np.float64)
            yield f

    for sample in samples_from_frames(recording(frames), config, stride, frames.bag):
        if poses == "constant-velocity":
            sample = with_constant_velocity_poses(
                sample, np.stack([pose_by_stamp[int(s)] for s in sample.input_stamps_ns]))
        if len(sample.output_points):
            yield sample


def scoring_order(names: Sequence[str]) -> list[str]:
    """
    Return the methods in the order their metrics are added: "model + past returns" last.

    Its points are the model's and the ray tracing's, ray for ray; scored after both, its
    Chamfer distances reuse their nearest-neighbour queries (metrics._RealClouds). Each
    method has its own accumulator, so the order changes no figure.
    """
    return sorted(names, key=lambda name: name == PastReturnsPredictor.name)


def ground_truth_of(bag: Path):
    """Return the GroundTruth of a simulated bag, or None when the bag has none (real logs)."""
    try:
        return GroundTruth.from_bag(bag)
    except GroundTruthMissing:
        return None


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


def evaluate(bags: Sequence[str | Path], config: Config, out_dir: str | Path,
             model: torch.nn.Module | None = None, protocol: str = "paper", poses: str = "gt",
             stride: int = 1, max_samples: int = 0, n_plots: int = 3,
             device: str | torch.device = "cpu", progress: bool = True,
             methods: Sequence[Predictor] | None = None,
             depth_estimate: str = "median", free_space: str = "carve",
             log: LogOptions | None = None, breakdown: bool = False,
             past_returns: bool = True, engine: Selection | None = None,
             by_class: bool = False) -> dict[str, Any]:
    """
    Score `model` (None: baselines only) and both baselines, or the given ``methods``.

    ``log``: how each bag's frames are posed and levelled (core/samples.LogOptions); its
    pose source and LiDAR height are printed (with progress) and kept in metrics.json.
    ``methods``: predictors.Predictor; writes the DIR files. ``depth_estimate``: the model's
    depth per ray, its median termination distance or its expectation
    (render.DEPTH_ESTIMATES). ``free_space``: "carve" zeroes the model's density where the
    newest input sweep saw empty space, "keep" does not (core/free_space.py).
    ``breakdown``: also bin every method's per-ray errors (breakdown.py) into
    breakdown.md / breakdown.json and the report's "breakdown" key. ``past_returns``:
    with a model, also score it kept sharp by the past returns ("model_past",
    predictors.PastReturnsPredictor). ``engine``: the model's inference engine as
    core/engines.select_engine chose it (None: the torch model in fp32); the choice, its
    reasons and the CPU's features go into the report's "engine" key and metrics.md.
    ``by_class``: also score every method per class of what the rays hit (classes.py;
    each bag needs labels).
    """
    if poses not in POSE_MODES:
        raise ConfigError(f"--poses {poses!r} is not one of {', '.join(POSE_MODES)}")
    if protocol not in PROTOCOLS:
        raise ConfigError(f"--protocol {protocol!r} is not one of {', '.join(PROTOCOLS)}")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    times = config.horizon.output_times_s
    if methods is None:
        methods = predictors_for(config, model, device, depth_estimate, free_space, past_returns,
                                 engine.engine if engine is not None else None)
    scores = {m.name: MetricAccumulator(times, protocol) for m in methods}
    occupancy = OccupancyScores(config)
    rays = Breakdown(config.grid, [m.name for m in methods]) if breakdown else None
    classes = ClassScores(times, protocol, [m.name for m in methods]) if by_class else None
    bag_paths = resolve_bags(bags)
    bar = _progress_bar(progress, max_samples)
    n_done = 0
    logs = []
    for bag in bag_paths:
        truth = ground_truth_of(bag)
        frames = (frames_from_bag(bag, log, config.grid) if classes is None
                  else classes.frames_of(bag, truth, log, config.grid))
        if progress:
            print(frames.describe(), file=sys.stderr, flush=True)
        for sample in bag_samples(frames, config, poses, stride):
            if max_samples and n_done >= max_samples:
                break
            predictions = {m.name: m.predict(sample) for m in methods}
            scored = {name: score_depths(scores[name], sample, predictions[name].depth,
                                         config.grid) for name in scoring_order(predictions)}
            points = {name: scored[name] for name in predictions}
            if truth is not None:
                occupancy.add(truth, sample, predictions)
            if classes is not None:
                classes.add(sample, {name: p.depth for name, p in predictions.items()},
                            config.grid)
            if n_done < n_plots:
                _plot_sample(sample, predictions, points, config, out_dir, n_done)
            if rays is not None:
                depths = {name: p.depth for name, p in predictions.items()}
                table = rays.add_sample(sample, depths)
                if n_done < n_plots:
                    plot_breakdown(table, sample, depths, config.grid, out_dir, n_done,
                                   METHOD_LABELS)
            n_done += 1
            bar.update(1)
        logs.append(frames.record())
    bar.close()
    if n_done == 0:
        raise DatasetError(f"{', '.join(map(str, bag_paths))}: no sample with future returns "
                           "to evaluate")
    report: dict[str, Any] = {name: acc.summary() for name, acc in scores.items()}
    # What predictors that read other methods' forecasts read and dropped (forecasts.py).
    inputs = {m.name: m.record() for m in methods if callable(getattr(m, "record", None))}
    if inputs:
        report["forecasts"] = inputs
    if occupancy.samples:
        report["occupancy"] = occupancy.report()
    report.update(samples=n_done, protocol=protocol, poses=poses,
                  depth_estimate=depth_estimate if model is not None else None,
                  free_space=free_space if model is not None else None,
                  past_returns=next((asdict(m.rule) for m in methods
                                     if isinstance(m, PastReturnsPredictor)), None),
                  bags=[str(b) for b in bag_paths], logs=logs, config=config.to_dict())
    if engine is not None and model is not None:
        report["engine"] = engine.to_dict()
    if classes is not None:
        report["by_class"] = classes.report()
    report["table"] = _write_report(out_dir, report, [m.name for m in methods])
    if rays is not None:
        report["breakdown"] = rays.write(out_dir, METHOD_LABELS)
    return report


def _progress_bar(enabled: bool, total: int):
    return tqdm(desc="evaluate", unit="sample", total=total or None, file=sys.stderr,
                disable=not enabled)


def _write_report(out_dir: Path, report: dict[str, Any], methods: list[str]) -> str:
    """metrics.json and metrics.md; returns the Markdown text."""
    table = format_table(labelled({name: report[name] for name in methods}),
                         metrics=METRIC_NAMES + ("escaped",))
    estimate = (f", model depth: {report['depth_estimate']}, free space: "
                f"{report['free_space']}" if report.get("depth_estimate") else "")
    rule = report.get("past_returns")
    if rule:
        estimate += (f", past returns kept where the {rule['k']} nearest lie within "
                     f"{rule['max_angle_deg']} deg and a range ratio of "
                     f"{rule['max_range_ratio']}")
    logs = "".join(f"- {r['bag']}: poses from {r['poses']}; {r['mount']['note']}\n"
                   for r in report.get("logs", []))
    logs += "".join(f"- {name}: {r['note']}\n" for name, r in report.get("forecasts", {}).items())
    text = (f"{report['samples']} samples, protocol: {report['protocol']}, "
            f"poses: {report['poses']}{estimate}\n\n{logs}{engine_line(report)}\n{table}\n")
    if "occupancy" in report:
        occ = {k: v for k, v in report["occupancy"].items() if k != "samples"}
        text += (f"\nOccupancy against ground truth ({report['occupancy']['samples']} samples)"
                 f"\n\n{format_occupancy_table(labelled(occ))}\n")
    if "by_class" in report:
        text += format_class_tables(report["by_class"], METHOD_LABELS)
    (out_dir / "metrics.json").write_text(json.dumps(json_safe(report), indent=1))
    (out_dir / "metrics.md").write_text(text)
    return text


def engine_line(report: dict[str, Any]) -> str:
    """'- network: openvino fp32 (why; times); CPU: features' for metrics.md, or ''."""
    e = report.get("engine")
    if not e:
        return ""
    times = ", ".join(f"{k} {v:.1f} ms" for k, v in sorted(e["times_ms"].items(),
                                                           key=lambda kv: kv[1]))
    cpu = e["cpu"]
    return (f"- network: {e['backend']} {e['precision']} ({e['reason']}"
            f"{'; ' + times if times else ''}); CPU: {cpu['model']}: "
            f"{' '.join(cpu['flags']) or 'no listed flags'}\n")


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
