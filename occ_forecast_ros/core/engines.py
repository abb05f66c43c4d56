"""
The network's inference engines: torch, OpenVINO and ONNX Runtime behind one call.

An `Engine` takes the network's input occupancy [1, T_in, Z, Y, X] (a torch tensor) and
returns the density [1, T_out, Z, Y, X] as float32 on the input's device, whatever runs
it. Torch stays the training path and the fallback; on the CPU the same network can
also run in

    backend       precisions   how
    torch         fp32, bf16   the module itself (bf16: torch.autocast through oneDNN)
    openvino      fp32, bf16,  the network exported to ONNX (torch.onnx.export), read and
                  int8         compiled by OpenVINO for the CPU; bf16 where the CPU computes
                               it natively (OPTIMIZATION_CAPABILITIES has BF16); int8:
                               NNCF post-training quantization calibrated on input grids
                               of real samples (calibration_inputs)
    onnxruntime   fp32         the same ONNX graph in ONNX Runtime's CPU provider

`select_engine` with backend and precision "auto" times a few passes of every candidate
the machine runs (interleaved, after a warm-up, within a time budget) and keeps the
fastest; a candidate that fails to build is skipped and named, and torch fp32 is always
there. The choice is made again at every start-up, since the machine (and its load) is
part of the answer; only int8 networks are kept on disk, quantized beside the checkpoint
or calibrated in the node, and timed there with the others (core/int8_cache.py).
`cpu_features` reads the CPU's instruction sets from /proc/cpuinfo (AVX2, AVX-512,
AVX512-BF16, AMX, VNNI), which decide which precisions are candidates; the report of a
selection carries them.

The exported engines have a fixed input shape (the example's); the Forecaster and the
evaluation always pass one sample of the checkpoint's grid.
"""
from __future__ import annotations

import io
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import torch

from ..choices import BACKENDS, PRECISIONS
from ..errors import OccForecastError
from ..io.bags import resolve_bags
from .batch import network_input
from .samples import frames_from_bag, samples_from_frames

#: Whether int8 (OpenVINO + NNCF) keeps within 1 % of torch fp32's near-field L1 (paper
#: protocol) on bags/sim_heldout.mcap: measured 0.13 % off (BENCHMARKS.md "Inference
#: engines"), and test/test_engines.py holds it to the bound while this says True. Only then
#: is int8 a candidate of `auto`, and only where calibration samples are at hand.
INT8_WITHIN_BOUND = True
#: Timed passes per candidate at least, and the seconds the timing may take in all.
MIN_TIMED_PASSES = 3
SELECTION_BUDGET_S = 4.0
#: Input grids int8 is calibrated on (calibration_inputs, live int8, occ-forecast quantize).
CALIBRATION_SAMPLES = 8
#: The CPU flags (as /proc/cpuinfo names them) that matter to the engines, in report order.
CPU_FLAGS = ("avx2", "fma", "avx512f", "avx512_vnni", "avx_vnni", "avx512_bf16",
             "amx_tile", "amx_bf16", "amx_int8")


class EngineError(OccForecastError, ValueError):
    """An engine cannot be built or cannot run here; the message names backend and why."""


@dataclass(frozen=True)
class CpuFeatures:
    """The CPU's model name and the instruction sets the engines care about."""

    model: str
    flags: frozenset[str]

    @property
    def avx512(self) -> bool:
        return "avx512f" in self.flags

    @property
    def bf16(self) -> bool:
        """Native bf16 arithmetic: AVX512-BF16 or AMX."""
        return bool({"avx512_bf16", "amx_bf16"} & self.flags)

    @property
    def amx(self) -> bool:
        return {"amx_tile", "amx_bf16"} <= self.flags

    @property
    def vnni(self) -> bool:
        """int8 dot products: AVX512-VNNI or AVX-VNNI."""
        return bool({"avx512_vnni", "avx_vnni"} & self.flags)

    def summary(self) -> str:
        """'MODEL: flag flag ...' with the engine-relevant flags the CPU has."""
        have = [f for f in CPU_FLAGS if f in self.flags]
        return f"{self.model}: {' '.join(have) if have else 'none of ' + ' '.join(CPU_FLAGS)}"

    def to_dict(self) -> dict[str, Any]:
        return {"model": self.model, "flags": [f for f in CPU_FLAGS if f in self.flags],
                "avx2": "avx2" in self.flags, "avx512": self.avx512, "bf16": self.bf16,
                "amx": self.amx, "vnni": self.vnni}


def cpu_features(cpuinfo: str | Path = "/proc/cpuinfo") -> CpuFeatures:
    """Read the first processor's model name and flags from /proc/cpuinfo (empty elsewhere)."""
    try:
        text = Path(cpuinfo).read_text()
    except OSError:
        return CpuFeatures("unknown CPU", frozenset())
    model, flags = "unknown CPU", frozenset()
    for line in text.splitlines():
        key, _, value = line.partition(":")
        key = key.strip()
        if key == "model name" and model == "unknown CPU":
            model = value.strip()
        elif key == "flags" and not flags:
            flags = frozenset(value.split())
    return CpuFeatures(model, flags)


def openvino_capabilities() -> tuple[str, ...]:
    """Return OpenVINO's CPU OPTIMIZATION_CAPABILITIES (FP32, BF16, INT8, ...); () if absent."""
    try:
        import openvino as ov  # optional: only where the engines are used
        return tuple(ov.Core().get_property("CPU", "OPTIMIZATION_CAPABILITIES"))
    except Exception:  # not installed, or no CPU plugin
        return ()


# ---------------------------------------------------------------------- engines
class Engine:
    """
    One way to run the network: ``engine(occupancy) -> density`` (float32).

    The density is a tensor of the pass's own: the caller may change it in place.
    """

    backend = ""
    precision = ""

    @property
    def name(self) -> str:
        return f"{self.backend} {self.precision}"

    def __call__(self, occupancy: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError


class TorchEngine(Engine):
    """The torch module itself; bf16 through torch.autocast (density handed on in float32)."""

    backend = "torch"

    def __init__(self, model: torch.nn.Module, precision: str = "fp32"):
        if precision not in ("fp32", "bf16"):
            raise EngineError(f"backend torch runs precision fp32 or bf16, not {precision!r} "
                              "(int8 needs backend openvino)")
        self.model = model.eval()
        self.precision = precision
        # A module may hand back a tensor of its own (a buffer, as test stand-ins do):
        # copied then, so that a caller's in-place change cannot reach the module.
        self._module_storage = {t.untyped_storage().data_ptr()
                                for t in (*model.parameters(), *model.buffers())}

    def __call__(self, occupancy: torch.Tensor) -> torch.Tensor:
        with torch.inference_mode(), torch.autocast(occupancy.device.type, dtype=torch.bfloat16,
                                                    enabled=self.precision == "bf16"):
            out = self.model(occupancy).float()
            if out.untyped_storage().data_ptr() in self._module_storage:
                out = out.clone()
            return out


def export_onnx(model: torch.nn.Module, example: torch.Tensor) -> bytes:
    """Export the network as an ONNX graph (bytes) with the example's fixed input shape."""
    buf = io.BytesIO()
    with warnings.catch_warnings():  # tracer warnings about the shape checks: shapes are fixed
        warnings.simplefilter("ignore")
        # The TorchScript exporter: it needs only the onnx package (the dynamo one also
        # onnxscript) and exports this all-convolution network as it is.
        torch.onnx.export(model.eval(), (example.cpu(),), buf, dynamo=False,
                          input_names=["occupancy"], output_names=["sigma"], opset_version=17)
    return buf.getvalue()


class OpenVinoEngine(Engine):
    """
    The ONNX graph compiled by OpenVINO for the CPU (fp32, bf16, or NNCF int8).

    ``source``: the ONNX export (bytes; int8 is quantized here on ``calibration``), or the
    path of an OpenVINO IR ``.xml`` that :meth:`save` wrote (int8 already quantized).
    """

    backend = "openvino"

    def __init__(self, source: bytes | Path, precision: str = "fp32", threads: int = 0,
                 calibration: Sequence[np.ndarray] | None = None):
        import openvino as ov  # optional: only where this engine is built

        if precision not in ("fp32", "bf16", "int8"):
            raise EngineError(f"backend openvino runs precision fp32, bf16 or int8, not "
                              f"{precision!r}")
        core = ov.Core()
        caps = tuple(core.get_property("CPU", "OPTIMIZATION_CAPABILITIES"))
        if precision == "bf16" and "BF16" not in caps:
            raise EngineError(f"backend openvino precision bf16: this CPU computes no bf16 "
                              f"natively (OpenVINO's capabilities: {', '.join(caps)})")
        if isinstance(source, bytes):
            model = core.read_model(source)
            if precision == "int8":
                model = quantize_int8(model, calibration)
        else:
            model = core.read_model(str(source))
        self.model = model  # what is compiled, and what save() writes
        # ENABLE_CPU_PINNING off: the LATENCY hint binds the inference threads to cores,
        # which the LiDAR driver, the node's other threads and its subscribers share; bound,
        # a thread waits for its core instead of moving (on the whole real HDL-64E drive,
        # 2 cores: p95 lower in 8 of 8 alternated replays, BENCHMARKS.md "Node on dense
        # LiDARs").
        config: dict[str, Any] = {"PERFORMANCE_HINT": "LATENCY", "NUM_STREAMS": 1,
                                  "ENABLE_CPU_PINNING": False,
                                  "INFERENCE_PRECISION_HINT": "bf16" if precision == "bf16"
                                  else "f32"}
        if threads > 0:
            config["INFERENCE_NUM_THREADS"] = int(threads)
        self.compiled = core.compile_model(model, "CPU", config)
        self.request = self.compiled.create_infer_request()
        self.precision = precision

    def save(self, xml: Path) -> None:
        """Write the compiled graph as an OpenVINO IR (``xml`` and the ``.bin`` beside it)."""
        import openvino as ov

        ov.save_model(self.model, str(xml), compress_to_fp16=False)

    def __call__(self, occupancy: torch.Tensor) -> torch.Tensor:
        x = occupancy.detach().to("cpu", torch.float32).contiguous().numpy()
        # share_outputs=False: a copy, as the request's buffer is reused by the next pass
        out = self.request.infer([x], share_outputs=False)[0]
        return torch.from_numpy(np.asarray(out, dtype=np.float32)).to(occupancy.device)


def quantize_int8(model, calibration: Sequence[np.ndarray] | None):
    """NNCF post-training int8 quantization of an OpenVINO model on calibration input grids."""
    if not calibration:
        raise EngineError("precision int8 needs samples to calibrate on: name a bag of the "
                          "sensor's drives (node parameter calibration_bag, occ-forecast "
                          "evaluate --calibration-bag), or quantize the checkpoint ahead "
                          "of time (occ-forecast quantize)")
    import nncf  # optional: only for int8

    grids = [np.ascontiguousarray(g, dtype=np.float32) for g in calibration]
    return nncf.quantize(model, nncf.Dataset(grids), subset_size=len(grids))


class OnnxRuntimeEngine(Engine):
    """The ONNX graph in ONNX Runtime's CPU execution provider (fp32)."""

    backend = "onnxruntime"

    def __init__(self, onnx_model: bytes, precision: str = "fp32", threads: int = 0):
        import onnxruntime as ort  # optional: only where this engine is built

        if precision != "fp32":
            raise EngineError(f"backend onnxruntime runs precision fp32 only, not {precision!r}")
        options = ort.SessionOptions()
        options.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
        if threads > 0:
            options.intra_op_num_threads = int(threads)
        options.inter_op_num_threads = 1
        # Idle threads must not spin: the renderer's numba threads run next on the same cores.
        options.add_session_config_entry("session.intra_op.allow_spinning", "0")
        self.session = ort.InferenceSession(onnx_model, options,
                                            providers=["CPUExecutionProvider"])
        self.precision = precision

    def __call__(self, occupancy: torch.Tensor) -> torch.Tensor:
        x = occupancy.detach().to("cpu", torch.float32).contiguous().numpy()
        out = self.session.run(None, {"occupancy": x})[0]
        return torch.from_numpy(out).to(occupancy.device)


def build_engine(model: torch.nn.Module, example: torch.Tensor, backend: str, precision: str,
                 *, threads: int = 0, calibration: Sequence[np.ndarray] | None = None,
                 onnx_model: bytes | None = None) -> Engine:
    """
    Build one engine (backend and precision named, not auto) for the example's input shape.

    ``onnx_model``: the ONNX export when the caller has it already. Raises EngineError
    naming the backend when it cannot be built here.
    """
    if backend == "torch":
        return TorchEngine(model, precision)
    if example.device.type != "cpu":
        raise EngineError(f"backend {backend} runs on the CPU only, not on {example.device}")
    try:
        if onnx_model is None:
            onnx_model = export_onnx(model, example)
        if backend == "openvino":
            return OpenVinoEngine(onnx_model, precision, threads, calibration)
        if backend == "onnxruntime":
            return OnnxRuntimeEngine(onnx_model, precision, threads)
    except EngineError:
        raise
    except Exception as exc:  # missing package, exporter or plugin failure
        raise EngineError(f"backend {backend} precision {precision}: {type(exc).__name__}: "
                          f"{exc}") from None
    raise EngineError(f"backend = {backend!r} is not one of {', '.join(BACKENDS)}")


# ---------------------------------------------------------------------- selection
@dataclass
class Selection:
    """
    The engine chosen and why.

    reason: one line (what was asked, what won). times_ms: median ms per pass of each
    candidate timed ("backend precision" -> ms). failed: candidate -> why it did not build.
    onnx_model: the network's ONNX export when one was made, so that an engine built
    later (int8 calibrated live) need not export it again.
    """

    engine: Engine
    requested: tuple[str, str]
    reason: str
    cpu: CpuFeatures
    times_ms: dict[str, float] = field(default_factory=dict)
    failed: dict[str, str] = field(default_factory=dict)
    onnx_model: bytes | None = field(default=None, repr=False)

    @property
    def backend(self) -> str:
        return self.engine.backend

    @property
    def precision(self) -> str:
        return self.engine.precision

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: what evaluate, the benches and /diagnostics report."""
        return {"backend": self.backend, "precision": self.precision,
                "requested": {"backend": self.requested[0], "precision": self.requested[1]},
                "reason": self.reason, "times_ms": {k: round(v, 2) for k, v in
                                                    self.times_ms.items()},
                "failed": dict(self.failed), "cpu": self.cpu.to_dict()}

    def times_text(self) -> str:
        """'torch fp32 92.1 ms, openvino fp32 80.3 ms' (fastest first)."""
        ranked = sorted(self.times_ms.items(), key=lambda kv: kv[1])
        return ", ".join(f"{k} {v:.1f} ms" for k, v in ranked)


def check_choice(backend: str, precision: str) -> None:
    """Raise EngineError naming the value when backend or precision is not a known name."""
    if backend not in BACKENDS:
        raise EngineError(f"backend = {backend!r} is not one of {', '.join(BACKENDS)}")
    if precision not in PRECISIONS:
        raise EngineError(f"precision = {precision!r} is not one of {', '.join(PRECISIONS)}")


def torch_bf16_native(device: torch.device) -> bool:
    """Whether torch computes bf16 natively on the device (oneDNN AVX512-BF16/AMX, CUDA)."""
    if device.type == "cuda":
        return bool(torch.cuda.is_bf16_supported())
    if device.type == "cpu" and torch.backends.mkldnn.is_available():
        return bool(torch.ops.mkldnn._is_mkldnn_bf16_supported())
    return False


def candidates(backend: str, precision: str, device: torch.device,
               have_calibration: bool = False) -> list[tuple[str, str]]:
    """
    Return the (backend, precision) pairs that ``auto`` tries on this device.

    bf16 only where the machine computes it natively; int8 only where it is within the
    accuracy bound (INT8_WITHIN_BOUND) and calibration grids are at hand, or when asked
    for by name. Off the CPU only torch runs.
    """
    check_choice(backend, precision)
    if device.type != "cpu":
        if backend not in ("auto", "torch"):
            raise EngineError(f"backend = {backend!r} runs on the CPU only, not on {device}")
        if precision == "int8":
            raise EngineError(f"precision int8 runs on the CPU only (backend openvino), "
                              f"not on {device}")
        if precision == "auto":
            precision = "bf16" if torch_bf16_native(device) else "fp32"
        return [("torch", precision)]
    caps = openvino_capabilities()
    pairs = [("torch", "fp32")]
    if torch_bf16_native(device):
        pairs.append(("torch", "bf16"))
    if caps:
        pairs.append(("openvino", "fp32"))
        if "BF16" in caps:
            pairs.append(("openvino", "bf16"))
        if INT8_WITHIN_BOUND and have_calibration and "INT8" in caps:
            pairs.append(("openvino", "int8"))
    pairs.append(("onnxruntime", "fp32"))
    picked = [(b, p) for b, p in pairs
              if backend in ("auto", b) and precision in ("auto", p)]
    if not picked:  # named, but no candidate here: try it as asked (the build says why not)
        b = backend if backend != "auto" else ("openvino" if precision == "int8" else "torch")
        picked = [(b, precision if precision != "auto" else "fp32")]
    return picked


def time_engines(engines: dict[str, Engine], example: torch.Tensor, *,
                 budget_s: float = SELECTION_BUDGET_S,
                 min_passes: int = MIN_TIMED_PASSES) -> dict[str, float]:
    """
    Median ms per pass of each engine: one warm-up each, then rounds over all, interleaved.

    Rounds go on until ``budget_s`` of timing is spent, with at least ``min_passes`` each;
    interleaving spreads the load of a shared machine over every candidate alike.
    """
    for engine in engines.values():
        engine(example)
    times: dict[str, list[float]] = {name: [] for name in engines}
    start = time.perf_counter()
    while True:
        for name, engine in engines.items():
            t = time.perf_counter()
            engine(example)
            times[name].append((time.perf_counter() - t) * 1e3)
        done = min(len(v) for v in times.values())
        if done >= min_passes and time.perf_counter() - start >= budget_s:
            break
        if done >= 50:
            break
    return {name: float(np.median(v)) for name, v in times.items()}


def select_engine(model: torch.nn.Module, example: torch.Tensor, backend: str = "auto",
                  precision: str = "auto", *, threads: int = 0,
                  calibration: Sequence[np.ndarray] | None = None,
                  saved_int8: tuple[Engine, str] | None = None,
                  onnx_model: bytes | None = None,
                  budget_s: float = SELECTION_BUDGET_S) -> Selection:
    """
    Choose the engine for backend / precision, each a name or "auto" (module docstring).

    ``example``: an input of the shape every later call has, on the model's device.
    ``saved_int8``: an int8 network quantized already and where it came from
    (core/int8_cache.find_saved_int8): the int8 candidate, instead of calibrating one.
    ``onnx_model``: the network's ONNX export when the caller has it already.
    With a single candidate nothing is timed. A candidate that fails to build is skipped
    (``Selection.failed``) while others remain; when none builds, a request that names
    the backend or the precision raises EngineError, and auto / auto falls back to torch
    fp32.
    """
    device = example.device
    pairs = candidates(backend, precision, device,
                       have_calibration=bool(calibration) or saved_int8 is not None)
    cpu = cpu_features()
    engines: dict[str, Engine] = {}
    failed: dict[str, str] = {}
    for b, p in pairs:
        name = f"{b} {p}"
        if (b, p) == ("openvino", "int8") and saved_int8 is not None:
            engines[name] = saved_int8[0]
            continue
        try:
            if b != "torch" and onnx_model is None:
                onnx_model = export_onnx(model, example)
            engines[name] = build_engine(model, example, b, p, threads=threads,
                                         calibration=calibration, onnx_model=onnx_model)
        except Exception as exc:
            failed[name] = str(exc) if isinstance(exc, EngineError) else (
                f"{type(exc).__name__}: {exc}")
    asked = (backend, precision)
    if not engines:
        if backend != "auto" or precision != "auto":  # asked for by name: say why not
            raise EngineError("; ".join(failed.values()))
        engine = TorchEngine(model, "fp32")
        return Selection(engine, asked, "fallback: no candidate built ("
                         + "; ".join(f"{k}: {v}" for k, v in failed.items()) + ")", cpu,
                         failed=failed)
    # Where the int8 candidate came from, when it was not calibrated here.
    origin = f"; {saved_int8[1]}" if saved_int8 is not None and "openvino int8" in engines \
        else ""
    if len(engines) == 1:
        (name, engine), = engines.items()
        why = "asked for" if "auto" not in asked else "the only candidate here"
        return Selection(engine, asked, f"{name}: {why}{origin}", cpu, failed=failed,
                         onnx_model=onnx_model)
    times = time_engines(engines, example, budget_s=budget_s)
    best = min(times, key=times.get)
    reason = f"{best}: fastest of {len(times)} measured here{origin}"
    return Selection(engines[best], asked, reason, cpu, times, failed, onnx_model)


# ---------------------------------------------------------------------- inputs
def example_input(config, device: torch.device | str = "cpu", seed: int = 0) -> torch.Tensor:
    """
    Return a made-up network input of the config's shape, [1, T_in (+1), Z, Y, X], 2 % full.

    What the engines are exported with and timed on: every real input has this shape.
    """
    n_slices = config.horizon.n_input + int(config.model.free_space_input)
    gen = torch.Generator().manual_seed(seed)
    grid = torch.rand((1, n_slices, *config.grid.shape_zyx), generator=gen) < 0.02
    return grid.float().to(device)


def calibration_inputs(bags: Sequence[str | Path], config, count: int = CALIBRATION_SAMPLES,
                       stride: int = 4) -> list[np.ndarray]:
    """
    Return the input grids of ``count`` samples of the bags, every ``stride``-th window.

    The network's input as the Forecaster builds it (core/batch.network_input), as
    (1, T_in, Z, Y, X) float32 arrays.
    """
    grids: list[np.ndarray] = []
    for bag in resolve_bags(bags):
        frames = frames_from_bag(bag, None, config.grid)
        for sample in samples_from_frames(frames, config, stride, bag):
            grids.append(network_input([sample], config).numpy())
            if len(grids) >= count:
                return grids
    if not grids:
        raise EngineError(f"{', '.join(map(str, bags))}: no sample to calibrate int8 on")
    return grids
