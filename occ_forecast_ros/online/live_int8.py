"""
int8 for a node started without a calibration bag: calibrated on its own first sweeps.

int8 (OpenVINO + NNCF) needs real input grids to calibrate on, and ``precision: auto``
only considers it at start-up when the node is given a bag of the sensor's drives
(``calibration_bag``) or finds an int8 network saved already (core/int8_cache.py: beside
the checkpoint, or in the cache). Without any, the Forecaster starts on the fastest
engine it could build, and this keeps the network inputs of its first ``count``
forecasts, which are the sensor's own grids. Once it has them:

1. a background thread quantizes the network on them (NNCF, on the ONNX export the
   start-up selection made: seconds on 2 cores, while the node goes on forecasting with
   the engine it has);
2. the next forecasts alternate the running engine and the int8 one, ``trial_passes``
   each, so that both are timed under the node's real load;
3. the faster one stays (``Selection.reason`` says which, with both medians).

With an ``Int8Cache`` the quantized network is saved once calibrated; a later start on
the same network finds it there and times it with the other candidates at start-up, so
that nothing of this runs again (core/int8_cache.py).

Every forecast is made either way: int8 is within 1 % of fp32 (engines.INT8_WITHIN_BOUND),
and a failed quantization leaves the running engine, its reason recorded in
``Selection.failed``.
"""
from __future__ import annotations

import dataclasses
import statistics
import threading
import time
from pathlib import Path
from typing import Sequence

import numpy as np
import torch

from ..core import engines as engines_mod
from ..core.int8_cache import Int8Cache

#: Input grids to calibrate on (engines.calibration_inputs uses as many from a bag).
CALIBRATION_COUNT = engines_mod.CALIBRATION_SAMPLES
#: Passes of each engine, alternated, before the faster one is kept.
TRIAL_PASSES = 5
INT8 = "openvino int8"


def wanted(selection: engines_mod.Selection, device: torch.device) -> bool:
    """Whether int8 is worth calibrating live: auto precision, CPU, int8 not tried yet."""
    backend, precision = selection.requested
    return (precision == "auto" and backend in ("auto", "openvino") and device.type == "cpu"
            and engines_mod.INT8_WITHIN_BOUND and INT8 not in selection.times_ms
            and selection.engine.name != INT8
            and "INT8" in engines_mod.openvino_capabilities())


class LiveInt8:
    """Collect grids, quantize in the background, then time both engines in place."""

    def __init__(self, model: torch.nn.Module, selection: engines_mod.Selection, *,
                 threads: int = 0, count: int = CALIBRATION_COUNT,
                 trial_passes: int = TRIAL_PASSES, cache_dir: str | Path | None = None):
        self.model = model
        self.selection = selection
        self.threads = threads
        self.count = count
        self.trial_passes = trial_passes
        self.grids: list[np.ndarray] = []
        self.int8: engines_mod.Engine | None = None
        self.error: str | None = None
        self._thread: threading.Thread | None = None
        self._trial: dict[str, list[float]] = {}
        self.calibration_s: float | None = None  # the quantization thread's wall time
        # Where the int8 network came from or went, for the reason ("" = not cached).
        self.cache_note = ""
        self.cache = (Int8Cache(cache_dir, selection.onnx_model)
                      if cache_dir is not None and selection.onnx_model else None)

    @property
    def state(self) -> str:
        """Return the stage: collecting, calibrating, trial or done."""
        if self._thread is None:
            return "collecting"
        if self._thread.is_alive():
            return "calibrating"
        return "done" if self.error is not None else "trial"

    def engine_to_run(self) -> engines_mod.Engine:
        """Return the engine for the next pass: in the trial, the one timed fewer times."""
        if self.state != "trial":
            return self.selection.engine
        running = self.selection.engine.name
        if len(self._trial.get(INT8, ())) < len(self._trial.get(running, ())):
            return self.int8
        return self.selection.engine

    def after_pass(self, occupancy: torch.Tensor, engine: engines_mod.Engine,
                   ms: float) -> engines_mod.Selection | None:
        """
        Record one pass; return the final Selection once decided, else None.

        ``occupancy`` is the pass's input (kept while collecting), ``ms`` its time.
        """
        state = self.state
        if state == "collecting":
            # 0/1 grids: uint8 keeps 8 of them in a quarter of the memory.
            self.grids.append(occupancy.detach().to("cpu", torch.uint8).numpy().copy())
            if len(self.grids) >= self.count:
                self._start(occupancy.detach().to("cpu").clone())
            return None
        if state == "done":  # quantization failed: keep the running engine, say why
            return dataclasses.replace(self.selection,
                                       failed={**self.selection.failed, INT8: self.error})
        if state != "trial":
            return None
        self._trial.setdefault(engine.name, []).append(ms)
        if min(len(self._trial.get(n, ())) for n in (INT8, self.selection.engine.name)) \
                < self.trial_passes:
            return None
        return self._decide()

    def _start(self, example: torch.Tensor) -> None:
        grids: Sequence[np.ndarray] = [g.astype(np.float32) for g in self.grids]
        self.grids = []

        def quantize() -> None:
            start = time.perf_counter()
            try:
                self.int8 = engines_mod.build_engine(
                    self.model, example, "openvino", "int8", threads=self.threads,
                    calibration=grids, onnx_model=self.selection.onnx_model)
                # A compiled network's first pass takes about twice its next ones (46-57
                # against 23 ms for int8 cpu-1s on 2 cores): here, not in the trial.
                self.int8(example)
            except Exception as exc:  # EngineError, or NNCF / OpenVINO failures
                self.error = str(exc) if isinstance(exc, engines_mod.EngineError) else (
                    f"{type(exc).__name__}: {exc}")
            self.calibration_s = time.perf_counter() - start
            if self.int8 is not None and self.cache is not None:
                try:
                    self.cache.save(self.int8)
                    self.cache_note = f", saved to {self.cache.entry}{self.cache_note}"
                except Exception as exc:  # a read-only or full disk: the node goes on
                    self.cache_note = (f", not saved to {self.cache.entry} "
                                       f"({type(exc).__name__}: {exc}){self.cache_note}")

        self._thread = threading.Thread(target=quantize, name="live-int8", daemon=True)
        self._thread.start()

    def _decide(self) -> engines_mod.Selection:
        running = self.selection.engine.name
        medians = {name: statistics.median(v) for name, v in self._trial.items()}
        best = min(medians, key=medians.get)
        engine = self.int8 if best == INT8 else self.selection.engine
        times = ", ".join(f"{n} {medians[n]:.1f} ms" for n in sorted(medians, key=medians.get))
        origin = (f"int8 calibrated on its first {self.count} sweeps in "
                  f"{self.calibration_s:.1f} s{self.cache_note}")
        reason = (f"{best}: faster than {running if best == INT8 else INT8} in the node, "
                  f"{origin} ({times}); at start-up: {self.selection.reason}")
        return dataclasses.replace(self.selection, engine=engine, reason=reason,
                                   times_ms={**self.selection.times_ms,
                                             **{f"{n} (in the node)": v
                                                for n, v in medians.items()}})

    def join(self, timeout: float | None = None) -> None:
        """Wait for the quantization thread (tests and shutdown)."""
        if self._thread is not None:
            self._thread.join(timeout)
