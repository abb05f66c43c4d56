"""
Inference engines on this CPU (section "engines"): speed and accuracy of every backend.

    .venv/bin/python bench/bench_engines.py [--out FILE] [--stride N] [--budget S]

run() -> {"engines": {...}}: for the shipped models/cpu-1s.pt (its 200 x 200 x 12 grid,
batch 1, 2 threads) every backend x precision that builds here (core/engines.py: torch
fp32 and bf16 where native, OpenVINO fp32, bf16 where native and int8 calibrated with
NNCF on 8 samples of bags/sim_train.mcap, ONNX Runtime fp32), and the int8 network
shipped beside the checkpoint ("openvino int8 (shipped)", models/cpu-1s.int8: what the
node runs):

* cpu, openvino_capabilities: what the CPU offers (/proc/cpuinfo flags, OpenVINO's view);
* auto: what ``backend: auto`` / ``precision: auto`` picks here (the shipped int8 network
  among the candidates, as in the node) and the times it measured;
* forward_ms: the network alone, median ms per pass, all candidates interleaved pass by
  pass (the machine is shared: interleaving spreads its load over every candidate alike);
* l1_m, l1_rel: near-field L1 (paper protocol) of the model on every --stride-th sample of
  bags/sim_heldout.mcap with each engine, and its relative difference from torch fp32's
  on the same samples; within_bound: within 1 % (what test/test_engines.py holds them to).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from occ_forecast_ros import runtime  # noqa: E402

THREADS = 2
runtime.configure(THREADS)  # before torch loads: passive OpenMP waiting, as the node runs

import torch  # noqa: E402

from occ_forecast_ros.core import engines, int8_cache  # noqa: E402
from occ_forecast_ros.core.samples import frames_from_bag, samples_from_frames  # noqa: E402
from occ_forecast_ros.evaluation.accumulator import MetricAccumulator  # noqa: E402
from occ_forecast_ros.evaluation.predictors import ModelPredictor, score_depths  # noqa: E402
from occ_forecast_ros.learning.checkpoint import load_checkpoint  # noqa: E402
from occ_forecast_ros.learning.model import prepare_for_inference  # noqa: E402

CHECKPOINT = REPO / "models" / "cpu-1s.pt"
HELDOUT = REPO / "bags" / "sim_heldout.mcap"
CALIBRATION = REPO / "bags" / "sim_train.mcap"
CALIBRATION_SAMPLES = engines.CALIBRATION_SAMPLES
BOUND = 0.01  # relative near-field L1 difference from torch fp32
SHIPPED_INT8 = "openvino int8 (shipped)"  # models/cpu-1s.int8, calibrated on sim_train


def build_all(model, example, calibration, shipped) -> tuple[dict, dict]:
    """
    Every (backend, precision) that builds here -> engine; and why the others did not.

    shipped: int8_cache.load_beside's answer for the checkpoint (engine or None, note).
    """
    caps = engines.openvino_capabilities()
    pairs = [("torch", "fp32")]
    if engines.torch_bf16_native(example.device):
        pairs.append(("torch", "bf16"))
    pairs += [("openvino", "fp32")] + [("openvino", p) for p, cap in (("bf16", "BF16"),
                                                                      ("int8", "INT8"))
                                       if cap in caps]
    pairs.append(("onnxruntime", "fp32"))
    onnx_model = engines.export_onnx(model, example)
    built, failed = {}, {}
    for backend, precision in pairs:
        name = f"{backend} {precision}"
        try:
            built[name] = engines.build_engine(model, example, backend, precision,
                                               threads=THREADS, calibration=calibration,
                                               onnx_model=onnx_model)
        except engines.EngineError as exc:
            failed[name] = str(exc)
    if shipped[0] is not None:  # the int8 network shipped beside the checkpoint (make int8)
        built[SHIPPED_INT8] = shipped[0]
    elif "INT8" in caps:
        failed[SHIPPED_INT8] = shipped[1] or f"{int8_cache.beside(CHECKPOINT)} does not exist"
    return built, failed


def heldout_l1(built: dict, model, config, stride: int) -> tuple[dict, int]:
    """Near-field L1 (paper protocol) of each engine on the same held-out samples."""
    accs = {name: MetricAccumulator(config.horizon.output_times_s, "paper") for name in built}
    predictors = {name: ModelPredictor(model, config, engine=e) for name, e in built.items()}
    n = 0
    for sample in samples_from_frames(frames_from_bag(HELDOUT, None, config.grid), config,
                                      stride, HELDOUT):
        if not len(sample.output_points):
            continue
        for name, predictor in predictors.items():
            score_depths(accs[name], sample, predictor.predict(sample).depth, config.grid)
        n += 1
    return {name: acc.summary()["mean"]["l1"] for name, acc in accs.items()}, n


def run(stride: int = 6, budget_s: float = 20.0) -> dict:
    load_before = os.getloadavg()[0]
    t_start = time.perf_counter()
    loaded = load_checkpoint(CHECKPOINT, map_location="cpu")
    config = loaded.config
    with torch.inference_mode():
        model = prepare_for_inference(loaded.model)
    example = engines.example_input(config)
    # As the node picks: the shipped int8 network is a candidate where OpenVINO runs int8.
    shipped = (int8_cache.load_beside(CHECKPOINT, THREADS)
               if "INT8" in engines.openvino_capabilities() else (None, ""))
    auto = engines.select_engine(model, example, threads=THREADS,
                                 saved_int8=shipped if shipped[0] is not None else None)
    calibration = engines.calibration_inputs([CALIBRATION], config, CALIBRATION_SAMPLES)
    built, failed = build_all(model, example, calibration, shipped)
    forward = engines.time_engines(built, example, budget_s=budget_s, min_passes=10)
    l1, n_samples = heldout_l1(built, model, config, stride)
    ref = l1["torch fp32"]
    rel = {name: (v - ref) / ref for name, v in l1.items()}
    return {"engines": {
        "checkpoint": str(CHECKPOINT.relative_to(REPO)), "grid_zyx": list(config.grid.shape_zyx),
        "threads": THREADS, "cpu": engines.cpu_features().to_dict(),
        "openvino_capabilities": list(engines.openvino_capabilities()),
        "auto": auto.to_dict(),
        "forward_ms": {k: round(v, 2) for k, v in forward.items()},
        "failed": failed,
        "l1_m": {k: round(v, 5) for k, v in l1.items()},
        "l1_rel": {k: round(v, 5) for k, v in rel.items()},
        "within_bound": {k: abs(v) <= BOUND for k, v in rel.items()},
        "bound": BOUND, "heldout": str(HELDOUT.relative_to(REPO)), "stride": stride,
        "samples": n_samples, "protocol": "paper",
        "calibration": f"{CALIBRATION.relative_to(REPO)}, {CALIBRATION_SAMPLES} samples",
        "load_1min_before": load_before, "load_1min_after": os.getloadavg()[0],
        "wall_s": round(time.perf_counter() - t_start, 1)}}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="write the JSON here too")
    parser.add_argument("--stride", type=int, default=6, help="every N-th held-out sample")
    parser.add_argument("--budget", type=float, default=20.0, help="seconds of timed passes")
    args = parser.parse_args()
    result = run(args.stride, args.budget)
    text = json.dumps(result, indent=1)
    print(text)
    if args.out is not None:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
