"""
The paper's metrics for a checkpoint and both ray-tracing baselines.

The command is ``occ-forecast evaluate`` (commands/evaluate.py):

    occ-forecast evaluate --checkpoint CK --out DIR BAG...
    occ-forecast evaluate --baseline-only --preset NAME --out DIR BAG...

For every sample of the bags, each method (predictors.py: the model, the model kept
sharp by the past returns, the paper's nearest-angle ray tracing, the voxel ray
tracing) gives a depth along every future
query ray (origin = the sensor at the future time, end = the real return), and one
``accumulator.MetricAccumulator`` per method scores P = O + depth * direction: near-field
L1, AbsRel, near-field and vanilla Chamfer, escaped rays, per horizon, under
``--protocol paper`` (default: the authors' averaging) or ``pooled``. Outputs:

* DIR/metrics.json: {"model": {"<horizon s>": {"l1", "absrel", "chamfer_near_field",
  "chamfer", "escaped", counts}, ..., "mean": {...}}, "model_past": {...}, "ray_tracing": {...},
  "voxel_ray_tracing": {...}, plus "occupancy" (IoU/AP per horizon) when the bag carries
  ground truth, and the run's settings ("protocol", "poses", ...) with, under "logs",
  each bag's pose source and LiDAR height above the road (core/samples.LogFrames);
* DIR/metrics.md: the Markdown table (accumulator.format_table), also printed;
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

import itertools
import json
import math
import sys
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any, Iterator, Sequence

import numpy as np
import torch
from tqdm import tqdm

from ..io.bags import BagReader, resolve_bags
from ..config import Config, ConfigError
from ..core.samples import (DatasetError, LogFrames, LogOptions,
                            samples_from_frames)
from ..io.frames import Frame, Sample
from .groundtruth import ground_truth_of
from .accumulator import format_table, json_safe
from .metrics import METRIC_NAMES, PROTOCOLS
from .occupancy_metrics import format_occupancy_table
from .classes import format_class_tables
from .scoring import Scores, score_sample
from .workers import (WorkerSetup, auto_workers, expected_samples, plan_workers,
                      score_in_workers)
from .predictors import (METHOD_LABELS, PastReturnsPredictor, Predictor, labelled,
                         predictors_for)
from ..core.engines import Selection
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


def evaluate(bags: Sequence[str | Path], config: Config, out_dir: str | Path,
             model: torch.nn.Module | None = None, protocol: str = "paper", poses: str = "gt",
             stride: int = 1, max_samples: int = 0, n_plots: int = 3,
             device: str | torch.device = "cpu", progress: bool = True,
             methods: Sequence[Predictor] | None = None,
             depth_estimate: str = "median", free_space: str = "carve",
             log: LogOptions | None = None, breakdown: bool = False,
             past_returns: bool = True, engine: Selection | None = None,
             by_class: bool = False, workers: int = 1) -> dict[str, Any]:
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
    each bag needs labels). ``workers``: score the samples in this many processes of one
    thread each (workers.py), 1: in this process, 0: in one per core when the samples are
    large enough (workers.plan_workers); the report's "workers" key says how they ran.
    """
    if poses not in POSE_MODES:
        raise ConfigError(f"--poses {poses!r} is not one of {', '.join(POSE_MODES)}")
    if protocol not in PROTOCOLS:
        raise ConfigError(f"--protocol {protocol!r} is not one of {', '.join(PROTOCOLS)}")
    auto_workers(workers)  # a bad count is refused before any bag is read
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    given_methods = methods
    if methods is None:
        methods = predictors_for(config, model, device, depth_estimate, free_space, past_returns,
                                 engine.engine if engine is not None else None)
    names = [m.name for m in methods]
    scores = Scores.new(config, names, protocol, breakdown, by_class)
    bag_paths = resolve_bags(bags)
    options = log or LogOptions()
    # One reader per bag, opened once here: its ground truth, labels, frames and the
    # worker plan's counts all read through it.
    readers = [BagReader(bag, odom_frame=options.odom_frame, base_frame=options.base_frame)
               for bag in bag_paths]
    bar = _progress_bar(progress, max_samples)
    logs: list[dict[str, Any]] = []

    def log_samples() -> Iterator[tuple[Path, Any, Sample]]:
        """Every bag's samples in order, with the bag and its ground truth (None: real)."""
        n = 0
        for bag, reader in zip(bag_paths, readers):
            truth = ground_truth_of(bag, reader)
            frames = (LogFrames(bag, log, config.grid, reader) if scores.classes is None
                      else scores.classes.frames_of(bag, truth, log, config.grid, reader))
            if progress:
                print(frames.describe(), file=sys.stderr, flush=True)
            for sample in bag_samples(frames, config, poses, stride):
                if max_samples and n >= max_samples:
                    break
                yield bag, truth, sample
                n += 1
            logs.append(frames.record())

    samples = log_samples()
    first = next(samples, None)
    plan = plan_workers(workers, first[2] if first else None, given_methods, device, engine,
                        by_class, max_samples,
                        expected_samples(first[2], readers, stride, max_samples)
                        if first and workers == 0 else math.inf)
    if progress and plan.processes > 1:
        print(f"scoring in {plan.processes} worker processes", file=sys.stderr, flush=True)
    samples = itertools.chain([first] if first else [], samples)
    n_done = 0
    if plan.processes == 1:
        for bag, truth, sample in samples:
            score_sample(sample, n_done, methods, scores, truth, config, out_dir, n_plots)
            n_done += 1
            bar.update(1)
    else:
        setup = WorkerSetup(config, WorkerSetup.pack_model(model),
                            engine.precision if engine is not None else "fp32", depth_estimate,
                            free_space, past_returns, protocol, breakdown, out_dir, n_plots)
        for sample_scores in score_in_workers(((sample, truth) for _, truth, sample in samples),
                                              setup, plan.processes):
            scores.merge(sample_scores)
            n_done += 1
            bar.update(1)
    bar.close()
    if n_done == 0:
        raise DatasetError(f"{', '.join(map(str, bag_paths))}: no sample with future returns "
                           "to evaluate")
    report: dict[str, Any] = {name: acc.summary() for name, acc in scores.by_method.items()}
    # What predictors that read other methods' forecasts read and dropped (forecasts.py).
    inputs = {m.name: m.record() for m in methods if callable(getattr(m, "record", None))}
    if inputs:
        report["forecasts"] = inputs
    if scores.occupancy.samples:
        report["occupancy"] = scores.occupancy.report()
    report.update(samples=n_done, protocol=protocol, poses=poses,
                  depth_estimate=depth_estimate if model is not None else None,
                  free_space=free_space if model is not None else None,
                  past_returns=next((asdict(m.rule) for m in methods
                                     if isinstance(m, PastReturnsPredictor)), None),
                  bags=[str(b) for b in bag_paths], logs=logs, config=config.to_dict(),
                  workers=plan.to_dict())
    if engine is not None and model is not None:
        report["engine"] = engine.to_dict()
    if scores.classes is not None:
        report["by_class"] = scores.classes.report()
    report["table"] = _write_report(out_dir, report, names)
    if scores.rays is not None:
        report["breakdown"] = scores.rays.write(out_dir, METHOD_LABELS)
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
    logs = "".join(f"- {r['bag']}: poses from {r['poses']}; {r['mount']['note']}; "
                   f"{r['orientation']['note']}\n" for r in report.get("logs", []))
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
