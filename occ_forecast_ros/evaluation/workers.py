"""
Scoring a log's samples in worker processes, with the figures of one process bit for bit.

On real sweeps (about 120k returns each) a sample's scoring is seconds of exact
nearest-neighbour queries, ray casts over 600k past returns and array arithmetic, much
of it on one core. One worker process per core, each on one thread, keeps every core
busy instead (BENCHMARKS.md "Evaluation speed"). The main process reads the bags and
builds the samples in order (a sample needs the frames before it), hands each to a
worker, and merges the workers' per-sample ``scoring.Scores`` in sample order, so every
sum grows by the same terms in the same order as in one process.

The network's figures depend on its thread count (the order of a convolution's sums):
one thread per worker gives the same figures on any number of cores; the figures of
``--workers 1`` (this process, every core) differ from them in the tenth digit.

Workers are spawned, not forked: the parent's torch, numba and OpenMP thread pools do
not survive a fork. A worker sets its thread counts before it imports any of them, so
this module imports neither at the top.
"""
from __future__ import annotations

import io
import math
import os
from collections import deque
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path
from typing import Any, Iterable, Iterator

from ..config import Config, ConfigError

__all__ = ["AUTO_MIN_RAYS", "AUTO_MIN_SAMPLES", "MAX_AUTO_WORKERS", "WorkerPlan", "WorkerSetup",
           "auto_workers", "expected_samples", "plan_workers", "usable_cores",
           "score_in_workers"]

#: ``--workers 0`` starts one worker per core, at most this many (each holds a model and
#: a few samples of 600k past returns: about 1 GB).
MAX_AUTO_WORKERS = 8
#: ``--workers 0`` starts workers when a sample has at least this many future returns
#: to score (a real 64-beam drive: about 600k). Starting a worker takes a few seconds
#: (its imports), scoring a sample of 100k returns about one.
AUTO_MIN_RAYS = 100_000
#: ... and when the logs hold at least this many samples (estimated from the first):
#: fewer are scored before the workers' start-up has paid for itself.
AUTO_MIN_SAMPLES = 8


def usable_cores() -> int:
    """Return the cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def auto_workers(requested: int) -> int:
    """Return ``requested``, or for 0 one per usable core up to MAX_AUTO_WORKERS."""
    if requested < 0:
        raise ConfigError(f"--workers {requested}: give 0 (auto), 1 (this process) or more")
    return requested or min(usable_cores(), MAX_AUTO_WORKERS)


@dataclass(frozen=True)
class WorkerPlan:
    """How an evaluation scores its samples: ``processes`` (1: this process), and why."""

    processes: int
    note: str

    def to_dict(self) -> dict[str, Any]:
        """Return metrics.json's "workers": processes, threads of each, the note."""
        import torch

        threads = 1 if self.processes > 1 else torch.get_num_threads()
        return {"processes": self.processes, "threads_each": threads, "note": self.note}


def expected_samples(first: Any, readers: Iterable[Any], stride: int, max_samples: int) -> float:
    """
    Estimate how many samples the logs give, from the first sample's time span.

    readers: the logs' io/bags.BagReader objects. A log of N clouds over D seconds gives
    about N (1 - span / D) / stride sample windows of span seconds (the first sample's
    oldest input to its last future scan).
    """
    span_s = (int(first.output_stamps_ns[-1]) - int(first.input_stamps_ns[0])) * 1e-9
    total = 0.0
    for reader in readers:
        if reader.duration_s > 0:
            total += reader.frame_count * max(0.0, 1.0 - span_s / reader.duration_s) / stride
    return min(total, max_samples) if max_samples else total


def plan_workers(requested: int, first: Any, methods: Any, device: Any, engine: Any,
                 by_class: bool, max_samples: int, expected: float = math.inf) -> WorkerPlan:
    """
    Decide where an evaluation's samples are scored.

    ``requested``: evaluate's ``workers`` (0: auto, 1: this process, N: N workers);
    ``first``: the first sample (None: there is none); ``expected``: how many samples
    there are (expected_samples). Workers build the default methods
    themselves (the model, the model with the past returns, both baselines) on the CPU
    with the torch engine, so given ``methods`` (they may keep state across samples), a
    GPU (shared badly between processes), another engine (compiled in this process) and
    ``by_class`` (labels read along the bag) keep the samples here. Auto starts workers
    only for samples of at least AUTO_MIN_RAYS future returns, and at least
    AUTO_MIN_SAMPLES of them.
    """
    import torch

    auto_workers(requested)  # refuses a negative count
    if requested == 1:
        return WorkerPlan(1, "--workers 1: scored in this process")
    reasons = [(first is None, "no sample"),
               (max_samples == 1, "one sample"),
               (methods is not None, "the methods given (--forecasts) keep one process"),
               (torch.device(device).type != "cpu", f"the model runs on {device}"),
               (engine is not None and engine.backend != "torch",
                f"the {getattr(engine, 'backend', '')} engine runs in this process only"),
               (by_class, "--by-class reads the labels in one process")]
    why = next((text for hit, text in reasons if hit), "")
    if not why and requested == 0:
        rays = len(first.output_points)
        if rays < AUTO_MIN_RAYS:
            why = (f"small samples ({rays} future returns, under {AUTO_MIN_RAYS}): scored "
                   "faster than workers start")
        elif expected < AUTO_MIN_SAMPLES:
            why = (f"about {expected:.0f} samples, under {AUTO_MIN_SAMPLES}: scored faster than "
                   "workers start")
        elif auto_workers(0) == 1:
            why = "one core"
    if why:
        return WorkerPlan(1, f"scored in this process: {why}")
    processes = auto_workers(requested)
    return WorkerPlan(processes, f"scored in {processes} worker processes of one thread each")


@dataclass(frozen=True)
class WorkerSetup:
    """
    What every worker builds its methods from (picklable without torch).

    ``model``: the network as torch.save bytes (None: baselines only), run by the torch
    engine at ``precision``; the rest as ``evaluate`` takes them.
    """

    config: Config
    model: bytes | None
    precision: str
    depth_estimate: str
    free_space: str
    past_returns: bool
    protocol: str
    breakdown: bool
    out_dir: Path
    n_plots: int
    threads: int = 1

    @staticmethod
    def pack_model(model: Any) -> bytes | None:
        """Return the torch module as bytes for ``model`` (None stays None)."""
        if model is None:
            return None
        import torch

        buffer = io.BytesIO()
        torch.save(model, buffer)
        return buffer.getvalue()


_WORKER: dict[str, Any] = {}  # in a worker: its setup and methods


def _start_worker(setup: WorkerSetup) -> None:
    """Initialise a worker: its thread counts first, then its methods."""
    threads = str(setup.threads)
    for name in ("OMP_NUM_THREADS", "NUMBA_NUM_THREADS", "MKL_NUM_THREADS",
                 "OPENBLAS_NUM_THREADS"):
        os.environ[name] = threads
    from .. import runtime

    runtime.configure(setup.threads)
    import torch

    from ..core.engines import TorchEngine
    from .predictors import predictors_for

    model = None
    if setup.model is not None:
        model = torch.load(io.BytesIO(setup.model), map_location="cpu", weights_only=False)
    engine = TorchEngine(model, setup.precision) if model is not None else None
    methods = predictors_for(setup.config, model, "cpu", setup.depth_estimate,
                             setup.free_space, setup.past_returns, engine)
    _WORKER.update(setup=setup, methods=methods)


def _score_one(index: int, sample: Any, truth: Any):
    """
    Score one sample in a worker; returns its Scores.

    ``truth``: the part of the bag's GroundTruth the sample reads (GroundTruth.window),
    or None for a real log: the worker never opens the bag itself.
    """
    from .scoring import Scores, score_sample

    setup: WorkerSetup = _WORKER["setup"]
    methods = _WORKER["methods"]
    scores = Scores.new(setup.config, [m.name for m in methods], setup.protocol,
                        setup.breakdown)
    score_sample(sample, index, methods, scores, truth, setup.config, setup.out_dir,
                 setup.n_plots)
    return scores


def score_in_workers(samples: Iterable[tuple[Any, Any]], setup: WorkerSetup,
                     workers: int) -> Iterator[Any]:
    """
    Score ``samples`` ((Sample, GroundTruth or None) pairs, in order) in ``workers`` processes.

    Each sample goes with the ground truth of its own stamps (GroundTruth.window), so a
    worker reads nothing from the bags.

    Yields each sample's Scores in the samples' order. At most two samples per worker
    are in flight, so a long log is never held in memory. A worker's error is raised
    here, as the worker raised it.
    """
    pending: deque[Future] = deque()
    with ProcessPoolExecutor(workers, mp_context=get_context("spawn"),
                             initializer=_start_worker, initargs=(setup,)) as pool:
        try:
            for index, (sample, truth) in enumerate(samples):
                window = None if truth is None else truth.window(sample.output_stamps_ns)
                pending.append(pool.submit(_score_one, index, sample, window))
                while len(pending) >= 2 * workers:
                    yield pending.popleft().result()
            while pending:
                yield pending.popleft().result()
        finally:
            for future in pending:
                future.cancel()
