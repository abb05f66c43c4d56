"""
Where the cpu-1s network spends its time (section "layers"): multiply-adds and time per layer.

    .venv/bin/python bench/bench_layers.py [--out FILE] [--passes N]

run() -> {"layers": {...}} for the shipped models/cpu-1s.pt in the form the node runs it
(BN folded, channels_last, torch fp32, 2 threads, batch 1, its 200 x 200 x 12 grid):

* rows: every convolution and deconvolution in execution order, with its input and output
  shape, multiply-adds (MACs: output elements x input channels x kernel area; for a
  transposed convolution input elements x output channels x kernel area), the median time of
  the layer alone over --passes passes (forward hooks, perf_counter; the ReLUs and pools
  between the layers are not in any row) and both as shares of the whole;
* total_gmac, forward_ms (the whole network, median), layers_ms (the sum of the rows);
* candidates: the whole pass of other forms of the network, untrained (speed only),
  timed interleaved with the shipped one: the cpu-1s networks before the CPU redesign
  (3x3 skip and head, deeper blocks 4 and 5) and before its widths went to 3/4, and
  one with half those widths;
* int8: the same candidates in OpenVINO int8 (NNCF, calibrated on 8 samples of
  bags/sim_train.mcap; the weights are untrained but the arithmetic is the same), timed
  interleaved, and the shipped network's time per OpenVINO operation (PERF_COUNT) with
  the kernel that ran it: whether an operation ran in int8 (``_I8``) or fell back to
  fp32 on this CPU is what bounds the int8 pass.

The shares say which layers a CPU network redesign must cut first; the MACs are exact,
the times noisy on a shared machine (the 1-minute load average is reported).
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Callable

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from occ_forecast_ros import runtime  # noqa: E402

THREADS = 2
runtime.configure(THREADS)  # before torch loads: passive OpenMP waiting, as the node runs

import torch  # noqa: E402
from torch import nn  # noqa: E402

from occ_forecast_ros.core import engines  # noqa: E402
from occ_forecast_ros.learning.checkpoint import load_checkpoint  # noqa: E402
from occ_forecast_ros.learning.model import OccupancyNet, prepare_for_inference  # noqa: E402

CHECKPOINT = REPO / "models" / "cpu-1s.pt"


def layer_macs(module: nn.Module, inp: torch.Tensor, out: torch.Tensor) -> int:
    """
    Multiply-adds of one conv / deconv from ``inp`` to ``out`` [B, C, H, W].

    A convolution multiplies every output element by C_in x k taps; a transposed
    convolution scatters every input element into C_out x k taps.
    """
    k = module.kernel_size[0] * module.kernel_size[1]
    if isinstance(module, nn.ConvTranspose2d):
        return int(inp.numel() * (module.out_channels // module.groups) * k)
    return int(out.numel() * (module.in_channels // module.groups) * k)


def layer_macs_of(model: nn.Module, x: torch.Tensor) -> dict[str, int]:
    """Return the multiply-adds of every conv / deconv of ``model`` on input ``x``."""
    macs: dict[str, int] = {}
    handles = [m.register_forward_hook(
        lambda mod, inp, out, name=name: macs.__setitem__(name, layer_macs(mod, inp[0], out)))
        for name, m in named_layers(model)]
    with torch.inference_mode():
        model(x)
    for h in handles:
        h.remove()
    return macs


def named_layers(model: nn.Module) -> list[tuple[str, nn.Module]]:
    return [(name, m) for name, m in model.named_modules()
            if isinstance(m, (nn.Conv2d, nn.ConvTranspose2d))]


def profile(model: nn.Module, x: torch.Tensor, passes: int) -> tuple[list[dict], list[float]]:
    """Per-layer rows (shapes, MACs, times per pass) and the whole network's times."""
    layers = named_layers(model)
    times: dict[str, list[float]] = {name: [] for name, _ in layers}
    shapes: dict[str, dict] = {}
    started: dict[str, float] = {}

    def before(name):
        def hook(module, inputs):
            started[name] = time.perf_counter()
        return hook

    def after(name):
        def hook(module, inputs, out):
            times[name].append((time.perf_counter() - started[name]) * 1e3)
            shapes[name] = {"in": list(inputs[0].shape[1:]), "out": list(out.shape[1:]),
                            "macs": layer_macs(module, inputs[0], out)}
        return hook

    handles = []
    for name, m in layers:
        handles.append(m.register_forward_pre_hook(before(name)))
        handles.append(m.register_forward_hook(after(name)))
    with torch.inference_mode():
        model(x)  # warm-up, not timed
        for v in times.values():
            v.clear()
        for _ in range(passes):
            model(x)
    for h in handles:
        h.remove()
    whole = []
    with torch.inference_mode():
        for _ in range(passes):
            t = time.perf_counter()
            model(x)
            whole.append((time.perf_counter() - t) * 1e3)
    rows = [{"layer": name, "kind": type(m).__name__, **shapes[name],
             "ms": statistics.median(times[name])} for name, m in layers]
    return rows, whole


#: Untrained forms of the cpu-1s network timed beside the shipped one (ModelConfig fields).
VARIANTS = {
    "3x3 skip and head, blocks 2-2-3-6-5, widths 16-32-64-128-128 (cpu-1s until "
    "2026-12-20 04:00)": {"skip_kernel": 3, "head_kernel": 3, "encoder_layers": (2, 2, 3, 6, 5),
                          "encoder_widths": (16, 32, 64, 128, 128), "decoder_widths": (64, 32)},
    "widths 16-32-64-128-128, decoder 64-32 (cpu-1s until 2026-12-20 09:30)":
        {"encoder_widths": (16, 32, 64, 128, 128), "decoder_widths": (64, 32)},
    "widths 8-16-32-64-64, decoder 32-16 (trained and scored: BENCHMARKS.md "
    "\"Network layers\")": {"encoder_widths": (8, 16, 32, 64, 64), "decoder_widths": (32, 16)},
}
CALIBRATION_BAG = REPO / "bags" / "sim_train.mcap"
INT8_OPS_SHOWN = 20  # the operations that take the most time


def candidates(model: nn.Module, config) -> dict[str, nn.Module]:
    """Return the shipped network and untrained VARIANTS of it (those that differ), for speed."""
    out = {"shipped": model}
    mc = config.model
    for name, change in VARIANTS.items():
        variant = replace(mc, **change)
        if variant == mc:
            continue
        net = OccupancyNet(replace(config, model=variant)).eval()
        with torch.inference_mode():
            out[name] = prepare_for_inference(net)
    return out


def time_interleaved(models: dict[str, Callable], x: torch.Tensor, passes: int
                     ) -> dict[str, float]:
    """Median ms of a whole pass of each model, the models taking turns pass by pass."""
    times: dict[str, list[float]] = {name: [] for name in models}
    with torch.inference_mode():
        for m in models.values():
            m(x)
        for _ in range(passes):
            for name, m in models.items():
                t = time.perf_counter()
                m(x)
                times[name].append((time.perf_counter() - t) * 1e3)
    return {name: statistics.median(v) for name, v in times.items()}


def int8_section(models: dict[str, nn.Module], config, x: torch.Tensor, passes: int) -> dict:
    """Time each model in OpenVINO int8, the whole pass, and the shipped one per operation."""
    if "INT8" not in engines.openvino_capabilities():
        return {"skipped": "OpenVINO runs no int8 on this CPU"}
    import openvino as ov

    calibration = engines.calibration_inputs([CALIBRATION_BAG], config)
    built = {name: engines.build_engine(m, x, "openvino", "int8", threads=THREADS,
                                        calibration=calibration) for name, m in models.items()}
    whole_ms = time_interleaved(built, x, passes)
    # The shipped int8 graph compiled again with per-operation counters.
    compiled = ov.Core().compile_model(built["shipped"].model, "CPU", {
        "PERFORMANCE_HINT": "LATENCY", "NUM_STREAMS": 1, "INFERENCE_NUM_THREADS": THREADS,
        "PERF_COUNT": True})
    request = compiled.create_infer_request()
    grid = x.numpy()
    request.infer([grid])
    per_op: dict[tuple[str, str, str], list[float]] = {}
    for _ in range(passes):
        request.infer([grid])
        for info in request.profiling_info:
            key = (info.node_name, info.node_type, info.exec_type)
            per_op.setdefault(key, []).append(info.real_time.total_seconds() * 1e3)
    medians = {key: statistics.median(v) for key, v in per_op.items()}
    ranked = sorted(medians.items(), key=lambda kv: -kv[1])
    return {"calibration": f"{CALIBRATION_BAG.relative_to(REPO)}, {len(calibration)} samples",
            "forward_ms": whole_ms, "ops_ms_sum": sum(medians.values()),
            "ops": [{"op": name, "type": kind, "kernel": kernel, "ms": ms}
                    for (name, kind, kernel), ms in ranked[:INT8_OPS_SHOWN]]}


def run(passes: int = 10) -> dict:
    torch.set_num_threads(THREADS)
    load_before = os.getloadavg()[0]
    loaded = load_checkpoint(CHECKPOINT, map_location="cpu")
    with torch.inference_mode():
        model = prepare_for_inference(loaded.model)
    x = engines.example_input(loaded.config)
    rows, whole = profile(model, x, passes)
    total_macs = sum(r["macs"] for r in rows)
    layers_ms = sum(r["ms"] for r in rows)
    for r in rows:
        r["mac_share"] = r["macs"] / total_macs
        r["time_share"] = r["ms"] / layers_ms
    variants = candidates(model, loaded.config)
    variant_ms = time_interleaved(variants, x, passes)
    variant_gmac = {name: sum(layer_macs_of(m, x).values()) / 1e9 for name, m in variants.items()}
    return {"layers": {
        "checkpoint": str(CHECKPOINT.relative_to(REPO)), "threads": THREADS, "passes": passes,
        "form": "BN folded, channels_last, torch fp32, batch 1",
        "total_gmac": total_macs / 1e9, "forward_ms": statistics.median(whole),
        "layers_ms": layers_ms, "rows": rows,
        "candidates": {name: {"forward_ms": variant_ms[name], "gmac": variant_gmac[name]}
                       for name in variants},
        "int8": int8_section(variants, loaded.config, x, passes),
        "load_1min": [load_before, os.getloadavg()[0]]}}


def format_rows(section: dict) -> str:
    """Return the rows as a Markdown table, most time first."""
    lines = ["| layer | in -> out (C, H, W) | GMAC | share of MACs | ms | share of time |",
             "|---|---|---:|---:|---:|---:|"]
    for r in sorted(section["rows"], key=lambda r: -r["ms"]):
        lines.append(f"| `{r['layer']}` ({r['kind']}) | {r['in']} -> {r['out']} | "
                     f"{r['macs'] / 1e9:.3f} | {100 * r['mac_share']:.1f} % | {r['ms']:.1f} | "
                     f"{100 * r['time_share']:.1f} % |")
    lines.append(f"| all ({len(section['rows'])} layers) | | {section['total_gmac']:.3f} | | "
                 f"{section['layers_ms']:.1f} (whole pass {section['forward_ms']:.1f}) | |")
    int8 = section["int8"].get("forward_ms", {})
    lines += ["", "| variant (untrained) | GMAC | whole pass (ms) | int8 (ms) |",
              "|---|---:|---:|---:|"]
    lines += [f"| {name} | {c['gmac']:.2f} | {c['forward_ms']:.1f} | "
              f"{int8.get(name, float('nan')):.1f} |"
              for name, c in section["candidates"].items()]
    if "ops" in section["int8"]:
        lines += ["", "| int8 operation (shipped) | type | kernel | ms |", "|---|---|---|---:|"]
        lines += [f"| `{o['op']}` | {o['type']} | {o['kernel']} | {o['ms']:.2f} |"
                  for o in section["int8"]["ops"]]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=None, help="write the section as JSON")
    parser.add_argument("--passes", type=int, default=10)
    args = parser.parse_args(argv)
    result = run(args.passes)
    print(format_rows(result["layers"]))
    if args.out:
        args.out.write_text(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
