"""
Network and online-step benchmarks (section "network" + "online_step_ms" + "training").

    .venv/bin/python bench/bench_network.py [--out FILE] [--candidates] [--quick]

run() -> {"online_step_ms": {...}, "network": {..., "machine": {...}}, "training": {...}}:

* online_step_ms.cpu_preset_median / _p95: the whole online step of the cpu-1s preset on
  a simulated street (5 past sweeps -> voxelize -> network -> render one 30k-ray future
  scan per output time, 5 times), with the inference settings the preset ships with
  (torch.inference_mode, BatchNorm folded into the convolutions, channels_last weights,
  2 threads, OMP_WAIT_POLICY=PASSIVE).
* network.forward_ms.<preset>: one plain forward pass (inference_mode), batch 1, for every
  preset in PRESETS (paper presets at 700 x 700 x 45 take seconds: 2 repetitions).
* training.samples_per_s / rays_per_s: training steps of the cpu-1s preset.

--candidates additionally times the grid/width variants the preset was chosen from.
The machine is shared: the 1-minute load average before and after is reported.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from occ_forecast_ros import runtime  # noqa: E402

runtime.configure()  # passive OpenMP waiting, as the CLI and the node run: before torch loads

import numpy as np  # noqa: E402
import torch  # noqa: E402

from occ_forecast_ros.config import PRESETS, Config, GridConfig, ModelConfig  # noqa: E402
from occ_forecast_ros.online.forecaster import resolve_precision  # noqa: E402
from occ_forecast_ros.learning.model import OccupancyNet, fuse_for_inference  # noqa: E402

N_SCAN_RAYS = 30_000
THREADS = 2
IDLE_GATE = 0.15  # start a timed online step only when the cores were <= 15 % busy


def _load() -> float:
    return os.getloadavg()[0]


def _busy_fraction(interval_s: float = 0.25) -> float:
    """Share of all cores busy over `interval_s` (from /proc/stat), while we sleep."""
    def read() -> tuple[int, int]:
        with open("/proc/stat") as fh:
            vals = [int(v) for v in fh.readline().split()[1:]]
        idle = vals[3] + vals[4]  # idle + iowait
        return sum(vals), idle
    t0, i0 = read()
    time.sleep(interval_s)
    t1, i1 = read()
    return 1.0 - (i1 - i0) / max(1, t1 - t0)


def wait_until_idle(max_busy: float, max_wait_s: float) -> bool:
    """Block until the other users leave the cores mostly idle (True) or time runs out."""
    deadline = time.monotonic() + max_wait_s
    while time.monotonic() < deadline:
        if _busy_fraction() <= max_busy:
            return True
    return False


def _median_p95(values: list[float]) -> tuple[float, float]:
    arr = np.asarray(values)
    return float(np.median(arr)), float(np.percentile(arr, 95))


def scene_frames(seconds: float = 2.2, seed: int = 3):
    """Frames of a short simulated drive (the data owner's simulator, vlp32c at 10 Hz)."""
    from occ_forecast_ros.core.samples import frames_from_bag
    from occ_forecast_ros.sim.simulate import simulate

    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "bench.mcap"
        simulate(bag, seed=seed, duration_s=seconds, progress=False)
        return list(frames_from_bag(bag))


def first_sample(frames, config: Config):
    from occ_forecast_ros.core.samples import SampleBuilder

    return next(iter(SampleBuilder(config).build(frames)))


def scan_pattern(n_rays: int = N_SCAN_RAYS) -> np.ndarray:
    """Return unit ray directions of a vlp32c scan thinned evenly to n_rays (sensor frame)."""
    from occ_forecast_ros.sensors import get_sensor

    dirs = np.asarray(get_sensor("vlp32c").directions(), dtype=np.float64)
    keep = np.linspace(0, len(dirs) - 1, n_rays).round().astype(np.int64)
    return dirs[keep]


def inference_model(config: Config, fuse: bool = True, channels_last: bool = True,
                    checkpoint: Path | None = None) -> tuple[torch.nn.Module, str]:
    """Return the network as the online step runs it; trained weights when a checkpoint fits."""
    source = "random weights"
    model = OccupancyNet(config)
    if checkpoint is not None and checkpoint.is_file():
        from occ_forecast_ros.learning.checkpoint import load_checkpoint

        loaded = load_checkpoint(checkpoint)
        if not loaded.config.differences(config, ("grid", "horizon", "model")):
            model, source = loaded.model, f"trained weights ({checkpoint.name})"
    model.eval()
    if fuse:
        model = fuse_for_inference(model)
    if channels_last:
        model = model.to(memory_format=torch.channels_last)
    return model, source


def online_step_ms(config: Config, model: torch.nn.Module, sample, directions: np.ndarray,
                   reps: int = 15, warmup: int = 3, density: str = "model",
                   idle_gate: float | None = None, max_wait_s: float = 20.0,
                   precision: str = "fp32") -> dict:
    """
    Median / p95 of voxelize + network + render (5 x 30k rays), and the split.

    "voxelize" is the network's whole input (batch.network_input): with
    model.free_space_input it includes tracing the newest sweep's free space.

    precision "bf16" runs the network under torch.autocast as the Forecaster does when
    its precision resolves to bf16 (CPUs with native bf16); the density stays float32.

    density "model": render through the network's output (what the node does);
    "occupied": through the voxelized past returns at OCCUPIED_SIGMA, a stand-in for a
    trained network when only random weights exist (random weights leave half of all
    voxels opaque and make rays stop unrealistically early).
    """
    from occ_forecast_ros.core.batch import network_input
    from occ_forecast_ros.core.render import OCCUPIED_SIGMA, render

    h, grid = config.horizon, config.grid
    poses = np.asarray(sample.T_ref_output)
    dirs = np.einsum("tij,qj->tqi", poses[:, :3, :3], directions)
    origins = np.broadcast_to(poses[:, None, :3, 3], dirs.shape)
    ends = origins + dirs * 200.0
    o_t = torch.from_numpy(origins.reshape(1, -1, 3).astype(np.float32))
    e_t = torch.from_numpy(ends.reshape(1, -1, 3).astype(np.float32))
    t_idx = torch.arange(h.n_output).repeat_interleave(len(directions)).reshape(1, -1)
    valid = torch.ones_like(t_idx, dtype=torch.bool)
    parts: dict[str, list[float]] = {"voxelize": [], "network": [], "render": [], "total": []}
    gated = 0
    for i in range(warmup + reps):
        # The machine is shared: with idle_gate, a repetition starts only once the cores
        # were at most that busy for a quarter second (or after max_wait_s regardless).
        if idle_gate is not None and i >= warmup:
            gated += wait_until_idle(idle_gate, max_wait_s)
        t0 = time.perf_counter()
        occ = network_input([sample], config)
        t1 = time.perf_counter()
        with torch.inference_mode():
            with torch.autocast("cpu", dtype=torch.bfloat16, enabled=precision == "bf16"):
                sigma = model(occ).float()
            if density == "occupied":
                past = occ[:, :h.n_input].amax(dim=1, keepdim=True)
                sigma = (past * OCCUPIED_SIGMA).expand_as(sigma)
            t2 = time.perf_counter()
            render(sigma.contiguous(), o_t, e_t, t_idx, valid, grid, early_stop_eps=1e-4)
        t3 = time.perf_counter()
        if i >= warmup:
            for key, dt in (("voxelize", t1 - t0), ("network", t2 - t1), ("render", t3 - t2),
                            ("total", t3 - t0)):
                parts[key].append(1000 * dt)
    out: dict = {}
    for key, vals in parts.items():
        med, p95 = _median_p95(vals)
        out[f"{key}_median"] = round(med, 2)
        out[f"{key}_p95"] = round(p95, 2)
    out["reps"] = reps
    if idle_gate is not None:
        out["reps_started_idle"] = int(gated)
        out["idle_gate_busy_max"] = idle_gate
    return out


def forward_ms(config: Config, reps: int, fuse: bool = False) -> float:
    """Median eager forward pass, batch 1, random sparse occupancy (2% of voxels)."""
    model = OccupancyNet(config).eval()
    if fuse:
        model = fuse_for_inference(model)
    occ = (torch.rand(1, model.n_slices, *config.grid.shape_zyx) < 0.02).float()
    times = []
    with torch.inference_mode():
        model(occ)  # warm-up (allocator, kernels)
        for _ in range(reps):
            t = time.perf_counter()
            model(occ)
            times.append(1000 * (time.perf_counter() - t))
    return round(statistics.median(times), 1)


def inference_variants(config: Config, reps: int = 15) -> dict[str, float]:
    """Median forward pass of the cheap inference wins, interleaved and idle-gated."""
    base = OccupancyNet(config).eval()
    fused = fuse_for_inference(base)
    base_cl = OccupancyNet(config).eval()
    base_cl.load_state_dict(base.state_dict())
    base_cl = base_cl.to(memory_format=torch.channels_last)
    fused_cl = fuse_for_inference(base).to(memory_format=torch.channels_last)
    variants = {
        "autograd on": (base, torch.enable_grad),
        "no_grad": (base, torch.no_grad),
        "inference_mode": (base, torch.inference_mode),
        "inference_mode + BN folded": (fused, torch.inference_mode),
        "inference_mode + channels_last": (base_cl, torch.inference_mode),
        "inference_mode + BN folded + channels_last": (fused_cl, torch.inference_mode),
    }
    occ = (torch.rand(1, base.n_slices, *config.grid.shape_zyx) < 0.02).float()
    times: dict[str, list[float]] = {k: [] for k in variants}
    for model, ctx in variants.values():
        with ctx():
            model(occ)
    for _ in range(reps):
        for name, (model, ctx) in variants.items():
            wait_until_idle(IDLE_GATE, 10.0)
            with ctx():
                t = time.perf_counter()
                model(occ)
                times[name].append(1000 * (time.perf_counter() - t))
    out = {k: round(statistics.median(v), 1) for k, v in times.items()}
    torch.set_num_threads(1)
    single = []
    with torch.inference_mode():
        for _ in range(5):
            wait_until_idle(IDLE_GATE, 10.0)
            t = time.perf_counter()
            fused_cl(occ)
            single.append(1000 * (time.perf_counter() - t))
    torch.set_num_threads(THREADS)
    out["inference_mode + BN folded + channels_last, 1 thread"] = round(
        statistics.median(single), 1)
    return out


def training_throughput(config: Config, samples, steps: int = 6) -> dict:
    """Samples/s and rays/s of full training steps (collate, forward, render, backward)."""
    from occ_forecast_ros.core.batch import collate_samples
    from occ_forecast_ros.learning.train import forward_loss

    model = OccupancyNet(config)
    opt = torch.optim.Adam(model.parameters(), lr=config.train.learning_rate)
    bs = config.train.batch_size
    rng = np.random.default_rng(0)
    n_samples = n_rays = 0
    elapsed = 0.0
    for i in range(steps + 1):
        batch_samples = [samples[(i * bs + j) % len(samples)] for j in range(bs)]
        t = time.perf_counter()
        batch = collate_samples(batch_samples, config, "cpu", config.train.rays_per_sample, rng)
        opt.zero_grad()
        loss, result = forward_loss(model, batch, config, config.train.loss, torch.device("cpu"))
        loss.backward()
        opt.step()
        if i > 0:  # the first step compiles kernels
            elapsed += time.perf_counter() - t
            n_samples += bs
            n_rays += int(result.valid.sum())
    return {"samples_per_s": round(n_samples / elapsed, 2), "rays_per_s": round(n_rays / elapsed),
            "step_s": round(elapsed / steps, 3), "batch_size": bs,
            "rays_per_sample": config.train.rays_per_sample, "steps": steps}


def candidates() -> dict[str, Config]:
    """Grid / width variants the cpu-1s preset was chosen from (all +/-40 m, 0.4 m voxels)."""
    base = PRESETS["cpu-1s"]
    half = ModelConfig(encoder_widths=(16, 32, 64, 128, 128), decoder_widths=(64, 32))
    full = ModelConfig()
    g16 = GridConfig((-40.0, 40.0), (-40.0, 40.0), (-3.2, 3.2), 0.4)
    g12 = GridConfig((-40.0, 40.0), (-40.0, 40.0), (-2.4, 2.4), 0.4)
    g12w = GridConfig((-48.0, 48.0), (-48.0, 48.0), (-2.4, 2.4), 0.4)
    out = {
        "200x200x16 full widths": base.replace(grid=g16, model=full),
        "200x200x16 half widths": base.replace(grid=g16, model=half),
        "200x200x12 half widths": base.replace(grid=g12, model=half),
        "240x240x12 half widths": base.replace(grid=g12w, model=half),
        "200x200x12 widths 16-96": base.replace(grid=g12, model=ModelConfig(
            encoder_widths=(16, 32, 64, 96, 96), decoder_widths=(64, 32))),
    }
    return out


def run(quick: bool = False, with_candidates: bool = False,
        checkpoint: Path | None = REPO / "models" / "cpu-1s.pt") -> dict:
    runtime.configure(THREADS)
    load_before = _load()
    cpu = PRESETS["cpu-1s"]
    frames = scene_frames()
    sample = first_sample(frames, cpu)
    directions = scan_pattern()
    model, source = inference_model(cpu, checkpoint=checkpoint)
    density = "model" if source.startswith("trained") else "occupied"
    reps = 5 if quick else 21
    # The node's arithmetic: bf16 where this CPU has it natively (forecaster.resolve_precision).
    precision = resolve_precision("auto", torch.device("cpu"))
    step = online_step_ms(cpu, model, sample, directions, reps=reps, density=density,
                          idle_gate=IDLE_GATE, precision=precision)
    fp32 = (step if precision == "fp32" else
            online_step_ms(cpu, model, sample, directions, reps=max(5, reps // 2),
                           density=density, idle_gate=IDLE_GATE))
    # The same step without BN folding and channels_last, for the record.
    eager_model, _ = inference_model(cpu, fuse=False, channels_last=False, checkpoint=checkpoint)
    eager = online_step_ms(cpu, eager_model, sample, directions, reps=max(5, reps // 2),
                           density=density, idle_gate=IDLE_GATE)
    result: dict = {
        "online_step_ms": {
            "cpu_preset_median": step["total_median"], "cpu_preset_p95": step["total_p95"],
            "breakdown": step, "precision": precision,
            "fp32_network_median": fp32["network_median"],
            "fp32_total_median": fp32["total_median"],
            "plain_network_median": eager["network_median"],
            "plain_total_median": eager["total_median"],
            "weights": source, "density": density, "rays_per_time": len(directions),
            "output_times": cpu.horizon.n_output, "grid_zyx": list(cpu.grid.shape_zyx),
        },
        "network": {"forward_ms": {}},
    }
    for name, cfg in PRESETS.items():
        paper = cfg.grid.shape_zyx[1] >= 500
        result["network"]["forward_ms"][name] = forward_ms(cfg, reps=(1 if quick else 2) if paper
                                                           else (3 if quick else 9))
    result["network"]["cpu_preset_inference_variants_ms"] = inference_variants(
        cpu, reps=5 if quick else 15)
    if with_candidates:
        cands = {}
        for label, cfg in candidates().items():
            s = first_sample(frames, cfg)
            m, _ = inference_model(cfg, checkpoint=None)
            st = online_step_ms(cfg, m, s, directions, reps=max(5, reps // 2), density="occupied",
                                idle_gate=IDLE_GATE)
            cands[label] = {"grid_zyx": list(cfg.grid.shape_zyx),
                            "online_step_median": st["total_median"],
                            "network_median": st["network_median"],
                            "render_median": st["render_median"],
                            "forward_eager_ms": forward_ms(cfg, 5)}
        result["network"]["candidates"] = cands
    from occ_forecast_ros.core.samples import SampleBuilder

    train_samples = list(SampleBuilder(cpu).build(frames))
    result["training"] = {"cpu_preset": training_throughput(cpu, train_samples,
                                                            steps=3 if quick else 6)}
    result["network"]["machine"] = {"cpu": platform.processor() or platform.machine(),
                                    "cores": os.cpu_count(), "torch_threads": THREADS,
                                    "torch": torch.__version__,
                                    "omp_wait_policy": os.environ.get("OMP_WAIT_POLICY"),
                                    "load_1min_before": round(load_before, 2),
                                    "load_1min_after": round(_load(), 2)}
    return result


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="write the JSON here too")
    parser.add_argument("--candidates", action="store_true", help="also time preset variants")
    parser.add_argument("--quick", action="store_true", help="fewer repetitions")
    args = parser.parse_args()
    result = run(quick=args.quick, with_candidates=args.candidates)
    text = json.dumps(result, indent=1)
    print(text)
    if args.out:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
