"""
The network's inference engines (core/engines.py): choice, fallback, and accuracy.

Every backend and precision that builds on this machine is held to the accuracy of torch
fp32: within 1 % of its near-field L1 (paper protocol) on the same samples of the
held-out simulated bag, bags/sim_heldout.mcap, with the shipped models/cpu-1s.pt.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from helpers.checkpoints import make_checkpoint
from helpers.configs import tiny_config
from occ_forecast_ros.cli import main as cli_main
from occ_forecast_ros.core import engines, int8_cache
from occ_forecast_ros.core.samples import frames_from_bag, samples_from_frames
from occ_forecast_ros.evaluation.accumulator import MetricAccumulator
from occ_forecast_ros.evaluation.predictors import ModelPredictor, score_depths
from occ_forecast_ros.learning.checkpoint import load_checkpoint
from occ_forecast_ros.learning.model import OccupancyNet, prepare_for_inference

REPO = Path(__file__).resolve().parents[1]
HELDOUT = REPO / "bags" / "sim_heldout.mcap"
CALIBRATION = REPO / "bags" / "sim_train.mcap"
BOUND = 0.01
STRIDE = 40  # 3 samples of the 15 s drive, spread over it

CPUINFO = """processor\t: 0
model name\t: Test CPU 9000
flags\t\t: fpu sse2 avx2 fma avx512f avx512_vnni avx512_bf16 amx_tile amx_bf16
processor\t: 1
model name\t: Test CPU 9000
flags\t\t: fpu sse2
"""


def test_cpu_features_are_read_from_cpuinfo(tmp_path):
    path = tmp_path / "cpuinfo"
    path.write_text(CPUINFO)
    cpu = engines.cpu_features(path)
    assert cpu.model == "Test CPU 9000"
    assert cpu.avx512 and cpu.bf16 and cpu.amx and cpu.vnni
    assert cpu.summary() == ("Test CPU 9000: avx2 fma avx512f avx512_vnni avx512_bf16 "
                             "amx_tile amx_bf16")
    assert cpu.to_dict()["flags"][:2] == ["avx2", "fma"]
    path.write_text("processor\t: 0\nmodel name\t: Old CPU\nflags\t\t: fpu sse2 avx2\n")
    old = engines.cpu_features(path)
    assert not (old.avx512 or old.bf16 or old.amx or old.vnni) and "avx2" in old.flags
    none = engines.cpu_features(tmp_path / "missing")
    assert none.model == "unknown CPU" and none.summary().startswith("unknown CPU: none of")


@pytest.fixture(scope="module")
def tiny():
    config = tiny_config("tiny-engines", half_width=6.0, z_range=(-1.0, 1.0), voxel_size=0.5)
    torch.manual_seed(0)
    with torch.inference_mode():
        model = prepare_for_inference(OccupancyNet(config))
    return config, model


def test_auto_times_every_candidate_and_keeps_the_fastest(tiny):
    config, model = tiny
    x = engines.example_input(config)
    sel = engines.select_engine(model, x, budget_s=0.2)
    pairs = engines.candidates("auto", "auto", x.device)
    assert set(sel.times_ms) == {f"{b} {p}" for b, p in pairs} and not sel.failed
    assert sel.engine.name == min(sel.times_ms, key=sel.times_ms.get)
    assert sel.reason.startswith(f"{sel.engine.name}: fastest of {len(pairs)}")
    # int8: a candidate of auto only with calibration samples, and while within the bound
    assert ("openvino", "int8") not in pairs
    with_int8 = engines.candidates("auto", "auto", x.device, have_calibration=True)
    assert (("openvino", "int8") in with_int8) == (
        engines.INT8_WITHIN_BOUND and "INT8" in engines.openvino_capabilities())
    ref = engines.TorchEngine(model)(x)
    got = sel.engine(x)
    assert got.dtype == torch.float32 and got.shape == ref.shape
    torch.testing.assert_close(got, ref, atol=1e-4, rtol=1e-4)
    report = sel.to_dict()
    assert report["requested"] == {"backend": "auto", "precision": "auto"}
    assert report["cpu"]["model"] and json.dumps(report)


def test_openvino_leaves_its_threads_free_to_move_between_cores(tiny):
    # The LATENCY hint pins OpenVINO's threads by default; the node shares its cores with
    # the LiDAR driver and its own other threads (BENCHMARKS.md "Node on dense LiDARs").
    config, model = tiny
    x = engines.example_input(config)
    engine = engines.build_engine(model, x, "openvino", "fp32", threads=2)
    assert engine.compiled.get_property("ENABLE_CPU_PINNING") is False
    assert engine.compiled.get_property("INFERENCE_NUM_THREADS") == 2
    torch.testing.assert_close(engine(x), engines.TorchEngine(model)(x), atol=1e-4, rtol=1e-4)


def test_a_candidate_that_fails_is_skipped_and_named(tiny, monkeypatch):
    config, model = tiny
    x = engines.example_input(config)

    def broken(*args, **kwargs):
        raise engines.EngineError("backend openvino precision fp32: no CPU plugin")

    monkeypatch.setattr(engines, "OpenVinoEngine", broken)
    monkeypatch.setattr(engines, "candidates", lambda *a, **k: [("openvino", "fp32")])
    sel = engines.select_engine(model, x)
    assert sel.engine.name == "torch fp32" and sel.reason.startswith("fallback: no candidate")
    assert "no CPU plugin" in sel.failed["openvino fp32"]
    with pytest.raises(engines.EngineError, match="no CPU plugin"):
        engines.select_engine(model, x, "openvino", "fp32")


def test_bad_choices_name_what_is_wrong(tiny):
    config, model = tiny
    x = engines.example_input(config)
    with pytest.raises(engines.EngineError, match="backend = 'tensorrt' is not one of auto, "
                                                  "torch, openvino, onnxruntime"):
        engines.select_engine(model, x, "tensorrt", "fp32")
    with pytest.raises(engines.EngineError, match="backend torch runs precision fp32 or bf16, "
                                                  r"not 'int8' \(int8 needs backend openvino\)"):
        engines.select_engine(model, x, "torch", "int8")
    with pytest.raises(engines.EngineError, match="onnxruntime runs precision fp32 only"):
        engines.select_engine(model, x, "onnxruntime", "bf16")
    with pytest.raises(engines.EngineError, match="precision int8 needs samples to calibrate on"):
        engines.select_engine(model, x, "auto", "int8")


def test_evaluate_names_the_missing_calibration_bag(tmp_path, capsys):
    ckpt = make_checkpoint(tmp_path / "tiny.pt")
    args = ["evaluate", "--checkpoint", str(ckpt), "--precision", "int8", "--out",
            str(tmp_path / "eval"), "--no-progress", str(tmp_path / "any.mcap")]
    assert cli_main(args) == 2  # evaluate's default backend is torch
    assert ("backend torch runs precision fp32 or bf16, not 'int8' (int8 needs backend "
            "openvino)") in capsys.readouterr().err
    rc = cli_main(args + ["--backend", "openvino"])
    assert rc == 2
    err = capsys.readouterr().err
    assert "occ-forecast evaluate: error: precision int8 needs samples to calibrate on" in err
    assert "--calibration-bag" in err


# ---------------------------------------------------------------------- accuracy
@pytest.fixture(scope="module")
def heldout():
    """cpu-1s in its inference form, every STRIDE-th held-out sample, int8 calibration grids."""
    loaded = load_checkpoint(REPO / "models" / "cpu-1s.pt", map_location="cpu")
    config = loaded.config
    with torch.inference_mode():
        model = prepare_for_inference(loaded.model)
    samples = [s for s in samples_from_frames(frames_from_bag(HELDOUT, None, config.grid),
                                              config, STRIDE, HELDOUT)
               if len(s.output_points)]
    calibration = engines.calibration_inputs([CALIBRATION], config, count=4, stride=20)
    return config, model, samples, calibration


def _l1(engine, model, config, samples) -> float:
    acc = MetricAccumulator(config.horizon.output_times_s, "paper")
    predictor = ModelPredictor(model, config, engine=engine)
    for sample in samples:
        score_depths(acc, sample, predictor.predict(sample).depth, config.grid)
    return acc.summary()["mean"]["l1"]


def test_every_engine_keeps_to_torch_fp32_accuracy(heldout):
    config, model, samples, calibration = heldout
    assert len(samples) == 3
    x = engines.example_input(config)
    onnx_model = engines.export_onnx(model, x)
    caps = engines.openvino_capabilities()
    pairs = [("torch", "fp32"), ("openvino", "fp32"), ("onnxruntime", "fp32")]
    if engines.torch_bf16_native(x.device):
        pairs.append(("torch", "bf16"))
    if "BF16" in caps:
        pairs.append(("openvino", "bf16"))
    l1 = {}
    for backend, precision in pairs:
        engine = engines.build_engine(model, x, backend, precision, threads=2,
                                      calibration=calibration, onnx_model=onnx_model)
        l1[engine.name] = _l1(engine, model, config, samples)
    ref = l1["torch fp32"]
    assert np.isfinite(ref) and ref > 0
    rel = {name: abs(v - ref) / ref for name, v in l1.items()}
    assert all(r <= BOUND for r in rel.values()), rel
    # int8: auto may pick it only while INT8_WITHIN_BOUND says it keeps to the bound.
    if "INT8" in caps:
        int8 = engines.build_engine(model, x, "openvino", "int8", threads=2,
                                    calibration=calibration, onnx_model=onnx_model)
        rel_int8 = abs(_l1(int8, model, config, samples) - ref) / ref
        assert np.isfinite(rel_int8)
        assert rel_int8 <= BOUND or not engines.INT8_WITHIN_BOUND, rel_int8
        # The int8 network shipped beside the checkpoint (make int8), which the node runs.
        shipped, origin = int8_cache.load_beside(REPO / "models" / "cpu-1s.pt", threads=2)
        assert shipped is not None, origin
        rel_shipped = abs(_l1(shipped, model, config, samples) - ref) / ref
        assert rel_shipped <= BOUND or not engines.INT8_WITHIN_BOUND, rel_shipped
