"""`occ-forecast evaluate`: the paper's metrics for a checkpoint and the ray-tracing baseline.

    occ-forecast evaluate --checkpoint CK --out DIR BAG...
    occ-forecast evaluate --baseline-only --preset NAME --out DIR BAG...

For every sample of the bags the future query rays (origin = the sensor at the future
time, end = the real return) are rendered through the model's density and through the
aggregated past returns (baseline.ray_tracing_depths); P = O + depth * direction is
scored with metrics.MetricAccumulator: near-field L1, AbsRel, near-field and vanilla
Chamfer per horizon. Outputs:

* DIR/metrics.json: {"model": {"<horizon s>": {"l1", "absrel", "chamfer_near_field",
  "chamfer", counts}, ..., "mean": {...}}, "ray_tracing": {...}, plus "occupancy" (IoU/AP
  per horizon) when the bag carries ground truth, and the run's settings;
* DIR/metrics.md: the Markdown table (metrics.format_table), also printed;
* DIR/bev_<i>.png (forecast occupancy per horizon beside the real future scan) and
  DIR/cloud_<i>.png (rendered future cloud beside the real one) for a few samples.

Future sensor poses: ``--poses gt`` (default) uses the logged poses, as the paper does;
``--poses constant-velocity`` replaces them by a constant-velocity extrapolation of the
last two input poses, as the online node must: every query ray then starts at the
extrapolated sensor origin and points at the real return, so pose error shows up in the
metrics the way it would online.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any, Iterator, Sequence

import numpy as np
import torch

from .bagio import BagError
from .checkpoint import CheckpointError, check_compatible, load_checkpoint
from .config import Config, ConfigError, load_config
from .dataset import DatasetError, collate_samples, expand_bag_paths, samples_from_frames
from .frames import Frame, Sample
from .transforms import extrapolate_constant_velocity, invert

POSE_MODES = ("gt", "constant-velocity")


def _frames_recording_poses(frames: Iterator[Frame], poses: dict[int, np.ndarray]
                            ) -> Iterator[Frame]:
    """Pass frames through, remembering every frame's pose by stamp (small: 16 floats)."""
    for f in frames:
        poses[int(f.stamp_ns)] = np.asarray(f.T_world_sensor, dtype=np.float64)
        yield f


def with_constant_velocity_poses(sample: Sample, input_poses_world: np.ndarray) -> Sample:
    """The sample with its future sensor poses replaced by a constant-velocity extrapolation.

    The real returns stay (they are the ground truth); the ray origins move to the
    extrapolated sensor positions.
    """
    poses_world = extrapolate_constant_velocity(sample.input_stamps_ns, input_poses_world,
                                                sample.output_stamps_ns)
    T_ref_output = invert(sample.T_world_ref) @ poses_world
    return replace(sample, T_ref_output=T_ref_output,
                   output_origins=T_ref_output[:, :3, 3].astype(np.float32))


def predicted_points(origins: np.ndarray, ends: np.ndarray, depth: np.ndarray,
                     valid: np.ndarray) -> np.ndarray:
    """P = O + depth * (E - O) / |E - O|; NaN rows where there is no prediction."""
    d = ends - origins
    d = d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-9)
    pred = origins + depth[:, None] * d
    pred[~valid] = np.nan
    return pred


def _ground_truth(bag: Path):
    """GroundTruth of a simulated bag, or None when the bag has none (real logs)."""
    try:
        from .groundtruth import GroundTruth
    except ImportError:
        return None
    try:
        return GroundTruth.from_bag(bag)
    except Exception as exc:  # noqa: BLE001 - any bag without ground truth
        if "ground" in str(exc).lower() or isinstance(exc, (FileNotFoundError, LookupError)):
            return None
        raise


def evaluate(bags: Sequence[str | Path], config: Config, out_dir: str | Path,
             model: torch.nn.Module | None = None, poses: str = "gt", stride: int = 1,
             max_samples: int = 0, n_plots: int = 3, device: str | torch.device = "cpu",
             progress: bool = True) -> dict[str, Any]:
    """Score `model` (None: baseline only) and the ray-tracing baseline; writes DIR files."""
    from .baseline import aggregate_occupancy, ray_tracing_depths
    from .metrics import MetricAccumulator, format_table
    from .occupancy_metrics import OccupancyAccumulator, format_occupancy_table
    from .plots import plot_bev_forecast, plot_rendered_vs_real
    from .render import occupancy_probability, ray_visibility, render

    if poses not in POSE_MODES:
        raise ConfigError(f"--poses {poses!r} is not one of {', '.join(POSE_MODES)}")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    device = torch.device(device)
    grid = config.grid
    times = config.horizon.output_times_s
    acc_model = MetricAccumulator(times) if model is not None else None
    acc_base = MetricAccumulator(times)
    occ_model = OccupancyAccumulator(times) if model is not None else None
    occ_base = OccupancyAccumulator(times)
    n_gt = 0
    n_done = 0
    plotted = 0
    if model is not None:
        model = model.to(device).eval()

    bag_paths = expand_bag_paths(bags)
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(desc="evaluate", unit="sample", total=max_samples or None, file=sys.stderr)
    for bag in bag_paths:
        from .dataset import frames_from_bag

        pose_by_stamp: dict[int, np.ndarray] = {}
        truth = _ground_truth(bag)
        frames = _frames_recording_poses(frames_from_bag(bag), pose_by_stamp)
        for sample in samples_from_frames(frames, config, stride, bag):
            if max_samples and n_done >= max_samples:
                break
            if poses == "constant-velocity":
                sample = with_constant_velocity_poses(
                    sample, np.stack([pose_by_stamp[int(s)] for s in sample.input_stamps_ns]))
            origins, ends, t_index = sample.output_rays()
            if len(ends) == 0:
                continue
            # ray-tracing baseline
            b_depth, b_valid = ray_tracing_depths(sample, grid)
            b_pred = predicted_points(origins, ends, np.asarray(b_depth, np.float64),
                                      np.asarray(b_valid, bool))
            acc_base.add_sample(t_index, origins, ends, b_pred, grid)
            prob = None
            m_pred = None
            if model is not None:
                with torch.inference_mode():
                    batch = collate_samples([sample], config, device)
                    sigma = model(batch.occupancy)
                    result = render(sigma.float(), batch.origins, batch.ends, batch.t_index,
                                    batch.valid, grid)
                depth = result.depth[0].cpu().numpy().astype(np.float64)
                valid = result.valid[0].cpu().numpy()
                m_pred = predicted_points(origins, ends, depth, valid)
                acc_model.add_sample(t_index, origins, ends, m_pred, grid)
                prob = occupancy_probability(sigma)[0].cpu().numpy()
            if truth is not None:
                gt = np.stack([truth.occupancy(int(s), sample.T_world_ref, grid)
                               for s in sample.output_stamps_ns])
                free, hit = ray_visibility(sample.input_origins[sample.input_points[:, 3]
                                                                .astype(np.int64)],
                                           sample.input_points[:, :3], grid)
                visible = free | hit
                base_prob = aggregate_occupancy(sample, grid)[0, 0].cpu().numpy().astype(np.float32)
                occ_base.add(np.broadcast_to(base_prob, gt.shape), gt, visible)
                if prob is not None:
                    occ_model.add(prob, gt, visible)
                n_gt += 1
            if plotted < n_plots:
                _plot_sample(sample, prob, m_pred if m_pred is not None else b_pred,
                             "model" if m_pred is not None else "ray tracing", grid, times,
                             out_dir, plotted, plot_bev_forecast, plot_rendered_vs_real,
                             None if prob is not None else
                             aggregate_occupancy(sample, grid)[0, 0].cpu().numpy())
                plotted += 1
            n_done += 1
            if bar is not None:
                bar.update(1)
        if max_samples and n_done >= max_samples:
            break
    if bar is not None:
        bar.close()
    if n_done == 0:
        raise DatasetError(f"{', '.join(map(str, bag_paths))}: no sample with future returns "
                           "to evaluate")

    report: dict[str, Any] = {}
    if acc_model is not None:
        report["model"] = acc_model.summary()
    report["ray_tracing"] = acc_base.summary()
    if n_gt:
        report["occupancy"] = {"ray_tracing": occ_base.summary(), "samples": n_gt}
        if occ_model is not None:
            report["occupancy"]["model"] = occ_model.summary()
    report["samples"] = n_done
    report["poses"] = poses
    report["bags"] = [str(b) for b in bag_paths]
    report["config"] = config.to_dict()

    names = {"model": "model", "ray_tracing": "ray tracing"}
    table = format_table({names[k]: report[k] for k in ("model", "ray_tracing") if k in report})
    text = (f"{n_done} samples, poses: {poses}\n\n{table}\n")
    if n_gt:
        occ = {k: report["occupancy"][k] for k in ("model", "ray_tracing")
               if k in report["occupancy"]}
        text += f"\nOccupancy against ground truth ({n_gt} samples)\n\n" \
                f"{format_occupancy_table(occ)}\n"
    (out_dir / "metrics.json").write_text(json.dumps(_json_safe(report), indent=1))
    (out_dir / "metrics.md").write_text(text)
    report["table"] = text
    return report


def _plot_sample(sample, prob, pred, pred_label, grid, times, out_dir, i, plot_bev,
                 plot_clouds, baseline_grid) -> None:
    t_index = sample.output_points[:, 3].astype(np.int64)
    real = [sample.output_points[t_index == k, :3] for k in range(len(times))]
    if prob is None:  # baseline only: show the aggregated grid of past returns
        prob = np.broadcast_to(baseline_grid, (len(times),) + baseline_grid.shape)
        label = "ray-tracing grid"
    else:
        label = "model"
    # The road: the height below which 10% of the past returns lie; the BEV shows what
    # stands above it (one voxel of margin).
    ground = float(np.percentile(sample.input_points[:, 2], 10)) if len(sample.input_points) else None
    z_min = None if ground is None else ground + grid.voxel_size
    plot_bev(prob, real, sample.output_origins, grid, times, out_dir / f"bev_{i}.png",
             title=f"{label} forecast (max over z above {z_min:.1f} m) vs real scan, t0 = "
                   f"{sample.stamp_ns * 1e-9:.2f} s" if z_min is not None else
             f"{label} forecast vs real scan, t0 = {sample.stamp_ns * 1e-9:.2f} s",
             z_min_m=z_min)
    finite = np.isfinite(pred).all(axis=1)
    rendered = [pred[(t_index == k) & finite] for k in range(len(times))]
    plot_clouds(rendered, real, grid, times, out_dir / f"cloud_{i}.png",
                title=f"rendered ({pred_label}) vs real future cloud, t0 = "
                      f"{sample.stamp_ns * 1e-9:.2f} s")


def _json_safe(value: Any) -> Any:
    """NaN -> None so that metrics.json is strict JSON."""
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return None if math.isnan(value) else float(value)
    if isinstance(value, np.integer):
        return int(value)
    return value


# ---------------------------------------------------------------------------------------
# command line


def add_arguments(parser: argparse.ArgumentParser) -> None:
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--checkpoint", type=Path, help="model checkpoint (model.pt / checkpoint.pt)")
    what.add_argument("--baseline-only", action="store_true",
                      help="score only the ray-tracing baseline (needs --preset or --config)")
    cfg = parser.add_mutually_exclusive_group()
    cfg.add_argument("--preset", default=None,
                     help="preset the checkpoint must match (grid, horizon), or the baseline's")
    cfg.add_argument("--config", default=None, help="YAML config, as --preset")
    parser.add_argument("--out", required=True, type=Path, help="output folder")
    parser.add_argument("bags", nargs="+", help="bags or folders of bags")
    parser.add_argument("--poses", choices=POSE_MODES, default="gt",
                        help="future ego poses: from the log (gt) or extrapolated")
    parser.add_argument("--stride", type=int, default=1, help="use every N-th sample window")
    parser.add_argument("--max-samples", type=int, default=0, help="stop after N samples")
    parser.add_argument("--plots", type=int, default=3, help="samples to plot (PNG)")
    parser.add_argument("--device", default="auto", help="auto, cpu, cuda, ...")
    parser.add_argument("--no-progress", action="store_true")


def run(args: argparse.Namespace) -> int:
    try:
        wanted = None
        if args.preset or args.config:
            wanted = load_config(args.config or args.preset)
        model = None
        if args.checkpoint is not None:
            loaded = load_checkpoint(args.checkpoint)
            config, model = loaded.config, loaded.model
            if wanted is not None:
                check_compatible(config, wanted, source=args.checkpoint)
        else:
            if wanted is None:
                raise ConfigError("--baseline-only needs --preset NAME or --config YAML")
            config = wanted
        device = args.device
        if device == "auto":
            device = "cuda" if torch.cuda.is_available() else "cpu"
        report = evaluate(args.bags, config, args.out, model, poses=args.poses,
                          stride=args.stride, max_samples=args.max_samples,
                          n_plots=args.plots, device=device, progress=not args.no_progress)
    except (ConfigError, DatasetError, CheckpointError, BagError) as exc:
        print(f"occ-forecast evaluate: error: {exc}", file=sys.stderr)
        return 2
    print(report["table"])
    print(f"wrote {args.out / 'metrics.json'} and {args.out / 'metrics.md'}")
    return 0
