"""
`make demo`: the bundled held-out bag through the forecaster node over real DDS, scored.

    occ-forecast demo --out demo_out [--bag bags/sim_heldout.mcap]
        [--checkpoint models/cpu-1s.pt] [--rate 1.0]

1. Starts the `forecaster` node (its own process, the shipped checkpoint) in an isolated
   DDS domain, replays the bag into it at real rate (headers restamped to the wall clock
   so that latency is measured against it) and records every output (ros/session.py).
2. Scores the published rendered future scans (~/output/future_points) against the bag's
   real future scans, per horizon, under the paper protocol, next to the paper's
   nearest-angle ray-tracing baseline and the voxel one (predictors.py): for each real
   future ray, the depth of the surface through the published points seen from the
   real future sensor origin (surface_fit.depths_from_points, the paper's way of
   scoring point-cloud forecasts), then near-field L1 / AbsRel and Chamfer
   (accumulator.MetricAccumulator). The node renders from its own constant-velocity pose
   extrapolation; the real rays start at the true future poses.
3. Writes <out>/report.md (metrics, latency p50/p95 input stamp -> delivery, forecasts/s,
   dropped frames, memory), metrics.json, and PNGs: per horizon the published BEV grid
   beside the real future scan, and rendered vs real future clouds.
"""
from __future__ import annotations

import datetime as dt
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from ..errors import OccForecastError
from ..config import Config
from ..evaluation.accumulator import MetricAccumulator, format_table
from ..evaluation.plots import plot_rendered_vs_real
from .params import default_checkpoint, source_root
from .session import run_session
from ..core.samples import SampleBuilder, frames_from_bag
from ..io.transforms import invert, transform_points
from .outputs import bev_frame

DEFAULT_BAG = "bags/sim_heldout.mcap"


def _resolve_bag(path: str | None) -> Path:
    if path:
        return Path(path)
    for root in (Path.cwd(), source_root()):
        if (root / DEFAULT_BAG).exists():
            return root / DEFAULT_BAG
    return source_root() / DEFAULT_BAG


def score(result, bag: Path, config, log=print):
    """
    Score the recorded forecasts that have a full real future in the bag.

    Returns paper-protocol MetricAccumulator summaries over them: {"node": ...,
    "ray_tracing": ..., "ray_tracing_node_rays": ..., "voxel_ray_tracing": ...}, plus a few
    scored samples (for the figures).
    """
    # lazy: torch and numba load only once the scoring starts
    from ..evaluation.predictors import (PublishedPointsPredictor, RayTracingPredictor,
                                         VoxelRayTracingPredictor, score_depths)

    rec = result.recording
    times = config.horizon.output_times_s
    grid = config.grid
    by_stamp = {r.stamp_ns - result.stamp_offset_ns: r for r in rec.future_points}

    def published(sample):
        """Return the node's forecast made at the sample's t0, per step, in its reference frame."""
        r = by_stamp.get(sample.stamp_ns)
        if r is None:
            return None
        pts = transform_points(invert(sample.T_world_ref), r.columns["xyz"].astype(np.float64))
        t_col = np.asarray(r.columns["t"], dtype=np.float64)
        return [pts[np.abs(t_col - t_k) < 1e-3] for t_k in times]

    methods = [PublishedPointsPredictor(published), RayTracingPredictor(),
               VoxelRayTracingPredictor(config)]
    scores = {name: MetricAccumulator(times, "paper")
              for name in ("node", "ray_tracing", "ray_tracing_node_rays", "voxel_ray_tracing")}
    # Figures need a forecast whose every BEV grid was recorded (depth-1 outputs may
    # replace one another before a busy subscriber takes them).
    bev_stamps = [{g.stamp_ns for g in rec.bev.get(k + 1, [])} for k in range(len(times))]
    complete = set.intersection(*bev_stamps) if bev_stamps else set()
    kept = []
    n_scored = 0
    t_start = time.monotonic()
    for sample in SampleBuilder(config).build(frames_from_bag(bag, grid=config.grid)):
        if sample.stamp_ns not in by_stamp:
            continue
        depths = {m.name: m.predict(sample).depth for m in methods}
        # The paper baseline on the rays the node predicts: the like-for-like comparison.
        depths["ray_tracing_node_rays"] = np.where(np.isfinite(depths["node"]),
                                                   depths["ray_tracing"], np.nan)
        for name, depth in depths.items():
            score_depths(scores[name], sample, depth, grid)
        n_scored += 1
        if by_stamp[sample.stamp_ns].stamp_ns not in complete:
            continue
        t_index = sample.output_points[:, 3].astype(np.int64)
        rendered = published(sample)
        kept.append((sample.stamp_ns, rendered,
                     [sample.output_points[t_index == k, :3] for k in range(len(times))], sample))
        if len(kept) > 3:  # keep only a few samples around for the figures
            kept.pop(len(kept) // 2)
    log(f"scored {n_scored} of {len(by_stamp)} forecasts (the others lack a full real future "
        f"in the bag) in {time.monotonic() - t_start:.1f} s")
    return {name: acc.summary() for name, acc in scores.items()}, kept


def latency_summary(result) -> dict:
    # lazy: rclpy loads only where the node ran
    from .recorder import latency_figures

    rec = result.recording
    fig = latency_figures(rec)
    diag_in = result.diagnostics.get("forecaster: input", {})
    diag_lat = result.diagnostics.get("forecaster: latency", {})

    def pct(values, q):
        return float(np.percentile(values, q)) if len(values) else float("nan")

    return {
        "latency_ms_p50": fig["latency_ms_p50"], "latency_ms_p95": fig["latency_ms_p95"],
        "forecasts": fig["forecasts"], "forecasts_per_s": fig["forecasts_per_s"],
        "node_pipeline_latency_ms_p50": pct(rec.latency_ms, 50),
        "node_pipeline_latency_ms_p95": pct(rec.latency_ms, 95),
        "node_processing_ms_p50": pct(rec.processing_ms, 50),
        "node_processing_ms_p95": pct(rec.processing_ms, 95),
        "clouds_published": int(sum(v for k, v in result.published.items() if "odom" not in k)),
        "clouds_received": int(diag_in.get("clouds", 0) or 0),
        "dropped_frames": int(diag_in.get("dropped_frames", 0) or 0),
        "stage_ms": {k[len("stage_"):-len("_ms")]: float(v) for k, v in diag_lat.items()
                     if k.startswith("stage_") and v},
        "rss_mb_max": max(result.rss_mb) if result.rss_mb else float("nan"),
        "replay_s": result.replay_wall_s,
    }


def _grid_frame_points(sample, points_ref: np.ndarray, grid) -> np.ndarray:
    """Reference-frame points in the BEV grid's frame (outputs.bev_frame)."""
    T = invert(bev_frame(sample.T_world_ref, grid)) @ sample.T_world_ref
    return transform_points(T, points_ref)


def plot_bev_per_horizon(out: Path, result, kept, config) -> list[Path]:
    """bev_t<k>.png: the published OccupancyGrid of step k beside the real future scan."""
    # lazy: the Agg backend must be chosen before pyplot loads
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    if not kept:
        return []
    stamp, rendered, real, sample = kept[len(kept) // 2]
    grid, times = config.grid, config.horizon.output_times_s
    live = stamp + result.stamp_offset_ns
    cmap = ListedColormap(plt.get_cmap("magma")(np.linspace(0, 1, 101)))
    cmap.set_bad("0.75")
    paths = []
    for k, t_k in enumerate(times):
        grids = [g for g in result.recording.bev.get(k + 1, []) if g.stamp_ns == live]
        if not grids:
            continue
        data = np.ma.masked_less(grids[0].data.astype(np.float64), 0)
        pts = _grid_frame_points(sample, real[k], grid)
        fig, axes = plt.subplots(1, 2, figsize=(10, 5))
        im = axes[0].imshow(data / 100.0, origin="lower", extent=grid.bev_extent, cmap=cmap,
                            vmin=0, vmax=1, interpolation="nearest")
        axes[0].scatter(pts[:, 0], pts[:, 1], s=0.3, c="c", linewidths=0)
        axes[0].set_title(f"~/output/bev/t_{k + 1}: +{t_k:g} s (grey: unobserved; cyan: real scan)")
        fig.colorbar(im, ax=axes[0], fraction=0.046, label="occupancy probability")
        axes[1].scatter(pts[:, 0], pts[:, 1], s=0.5, c=real[k][:, 2], cmap="viridis", linewidths=0)
        axes[1].set_title(f"real scan at +{t_k:g} s ({len(pts)} returns)")
        for ax in axes:
            ax.set_xlim(*grid.x_range)
            ax.set_ylim(*grid.y_range)
            ax.set_aspect("equal")
            ax.set_xlabel("x (m)")
            ax.set_ylabel("y (m)")
        fig.tight_layout()
        path = out / f"bev_t{k + 1}.png"
        fig.savefig(path, dpi=80)
        plt.close(fig)
        paths.append(path)
    return paths


def plot_rendered(out: Path, kept, config) -> Path | None:
    if not kept:
        return None
    stamp, rendered, real, _ = kept[len(kept) // 2]
    return plot_rendered_vs_real(rendered, real, config.grid, config.horizon.output_times_s,
                                 out / "rendered_vs_real.png",
                                 title=f"forecast at t0 = {stamp * 1e-9:.1f} s (reference frame)")


def plot_latency(out: Path, result) -> Path | None:
    # lazy: the Agg backend must be chosen before pyplot loads
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .recorder import delivery_ns

    delivered = delivery_ns(result.recording)  # the forecast's last output, as the figures
    if not delivered:
        return None
    stamps = sorted(delivered)
    x = [(s - stamps[0]) * 1e-9 for s in stamps]
    y = [(delivered[s] - s) * 1e-6 for s in stamps]
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.plot(x, y, ".-", lw=0.8)
    ax.set_xlabel("input stamp (s since the first forecast)")
    ax.set_ylabel("stamp -> delivery (ms)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path = out / "latency.png"
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the end"


def write_report(out: Path, *, bag: Path, ckpt: Path, config, scores, lat, figures,
                 command: str) -> Path:
    # lazy: torch and numba load only once the scoring starts
    from ..evaluation.predictors import labelled

    keys = [*(k for k in scores["ray_tracing"] if k != "mean"), "mean"]

    def fmt(v, d=0):
        if v is None or (isinstance(v, float) and np.isnan(v)):
            return "n/a"
        return f"{v:.{d}f}"

    node_summary = scores["node"]["mean"]
    node_rays = {"node": scores["node"], "ray_tracing": scores["ray_tracing_node_rays"],
                 "voxel_ray_tracing": scores["voxel_ray_tracing"]}
    stages = ", ".join(f"{k} {v:.0f}" for k, v in lat["stage_ms"].items())
    lines = [
        "# occ_forecast_ros demo",
        "",
        f"- bag: `{bag}` (held out); checkpoint: `{ckpt}` (preset `{config.name}`: grid "
        f"{config.grid.shape_zyx[2]} x {config.grid.shape_zyx[1]} x {config.grid.shape_zyx[0]} at "
        f"{config.grid.voxel_size} m, {config.horizon.n_input} in / {config.horizon.n_output} out "
        f"every {config.horizon.output_period_s} s)",
        f"- machine: {machine()}",
        f"- command: `{command}`; {dt.datetime.now(dt.timezone.utc):%Y-%m-%d %H:%M} UTC",
        "",
        "## Latency and throughput (node over Fast DDS, bag replayed at real rate)",
        "",
        "| figure | value |",
        "|---|---:|",
        f"| input stamp -> forecast delivered, p50 (ms) | {fmt(lat['latency_ms_p50'])} |",
        f"| input stamp -> forecast delivered, p95 (ms) | {fmt(lat['latency_ms_p95'])} |",
        f"| node pipeline latency (~/debug/pipeline_latency_ms) p50 / p95 (ms) | "
        f"{fmt(lat['node_pipeline_latency_ms_p50'])} / "
        f"{fmt(lat['node_pipeline_latency_ms_p95'])} |",
        f"| node processing time (receipt -> published) p50 / p95 (ms) | "
        f"{fmt(lat['node_processing_ms_p50'])} / {fmt(lat['node_processing_ms_p95'])} |",
        f"| forecasts / s | {fmt(lat['forecasts_per_s'], 2)} |",
        f"| forecasts / clouds received / clouds replayed | {lat['forecasts']} / "
        f"{lat['clouds_received']} / {lat['clouds_published']} |",
        f"| dropped frames (inference busy, newest cloud won) | {lat['dropped_frames']} |",
        f"| node RSS, max (MB) | {fmt(lat['rss_mb_max'])} |",
        "",
        f"Last forecast's stages (ms): {stages or 'n/a'}.",
        "",
        "## Forecast quality: rendered future scans vs the real future scans",
        "",
        "Each real future return defines a query ray from the true future sensor origin. The",
        "node's published rendered scan (`~/output/future_points`, rendered from its own",
        "constant-velocity pose forecast) is turned into a depth along every query ray by a",
        "surface fitted through it (range-image mesh, `surface_fit.depths_from_points`; the",
        "paper's protocol for point-cloud forecasts); rays without support count as \"no",
        "prediction\" and are left out. Beside it: the paper's ray-tracing baseline (the past",
        "return nearest in angle, `baseline.nearest_angle_depths`) on the rays the node",
        "predicts (the like-for-like comparison of L1 and AbsRel), and the voxel ray tracing",
        "(an opaque grid of past returns) on all rays. Protocol: the paper's (per-frame means,",
        "then the mean over frames; `mean` is the paper's figure for the horizon), rays",
        "clamped to the model's grid. The Chamfer table and the escaped share use all rays",
        "of the baselines.",
        "",
        format_table(labelled(node_rays), keys=keys, metrics=("l1", "absrel")),
        "",
        format_table(labelled({k: scores[k] for k in ("node", "ray_tracing", "voxel_ray_tracing")}),
                     keys=keys, metrics=("chamfer_near_field", "chamfer", "escaped")),
        "",
        f"Rays scored (node): {node_summary['rays']} of {node_summary['rays_total']} "
        f"({node_summary['rays_no_prediction']} without a prediction, "
        f"{node_summary['rays_outside']} outside the volume); "
        f"ray tracing: {scores['ray_tracing']['mean']['rays']}.",
        "",
        "## Figures",
        "",
        *[f"![{p.stem}]({p.name})" for p in figures],
        "",
        "Files: `metrics.json` (all figures), `node.log` (the node's output).",
        "",
    ]
    path = out / "report.md"
    path.write_text("\n".join(lines))
    return path


class DemoError(OccForecastError):
    """The demo cannot run (a missing input) or its node run gave nothing to score."""


def run_demo(out: str | Path, *, bag: str | Path | None = None,
             checkpoint: str | Path | None = None, rate: float = 1.0, command: str = "",
             log=print) -> Path:
    """
    Run the demo (steps 1-3 above) into ``out``; returns the path of report.md.

    bag / checkpoint: default the bundled held-out bag and the shipped checkpoint.
    command: the command line to note in the report.
    """
    from ..learning.checkpoint import read_checkpoint

    bag = _resolve_bag(str(bag) if bag else None)
    ckpt = Path(checkpoint) if checkpoint else default_checkpoint()
    for what, path in (("bag", bag), ("checkpoint", ckpt)):
        if not path.exists():
            raise DemoError(f"the {what} {path} does not exist")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    config = Config.from_dict(read_checkpoint(ckpt)["config"])
    result = run_session(bag, ckpt, out, rate=rate, log=log)
    if not result.recording.occupancy:
        raise DemoError(f"the node published no forecast; see {result.node_log}")
    log(f"{len(result.recording.occupancy)} forecasts recorded; scoring against the real "
        "future scans")
    scores, kept = score(result, bag, config, log=log)
    lat = latency_summary(result)
    figures = [*plot_bev_per_horizon(out, result, kept, config)]
    for extra in (plot_rendered(out, kept, config), plot_latency(out, result)):
        if extra is not None:
            figures.append(extra)
    (out / "metrics.json").write_text(json.dumps({"latency": lat, "metrics": scores}, indent=2))
    return write_report(out, bag=bag, ckpt=ckpt, config=config, scores=scores, lat=lat,
                        figures=figures, command=command)
