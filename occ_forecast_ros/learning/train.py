"""
Fitting the occupancy network to rosbags, supervised by LiDAR alone.

The command is ``occ-forecast train`` (commands/train.py):

    occ-forecast train [--preset NAME | --config YAML] --out DIR BAG_OR_FOLDER...

Each step voxelizes the past returns, predicts density sigma for every future time,
renders the future query rays through it (render.render, differentiable) and minimises
render.depth_loss (L1 default, L2, AbsRel) with Adam and the paper's step schedule
(lr 5e-4, x0.1 every 5 epochs, 15 epochs: the authors' train script). What OUT gets:

* ``checkpoint.pt``: everything needed to resume (model, optimiser, scheduler, epoch and
  step counters, RNG states, loss history, config), written atomically every epoch and
  every ``--checkpoint-every`` steps; ``--resume`` continues from it exactly: the data
  order of an epoch is a pure function of (seed, epoch) and the steps already taken in
  the epoch are skipped.
* ``model.pt``: weights + config + validation metrics only (small; what inference needs).
* ``train_log.jsonl`` (one line per step and per validation), ``training_curves.png``.

Samples are built once and cached in memory by default (the bundled bags are small);
``--stream`` decodes the bags while training instead, with bounded memory.

Multi-GPU / multi-node: launch with torchrun; DistributedDataParallel over NCCL (GPU) or
gloo (CPU) with a DistributedSampler; only rank 0 writes files. Mixed precision
(``--amp bf16|fp16``) is used on GPU only; the renderer always sees float32 densities.
"""
from __future__ import annotations

import json
import math
import os
import random
import sys
import time
from contextlib import nullcontext
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator, Sequence

import numpy as np
import torch
import torch.distributed as dist
from torch.utils.data import DistributedSampler
from tqdm import tqdm

from .checkpoint import CheckpointError, read_checkpoint, save_checkpoint, unwrap
from ..choices import AMP_MODES
from ..config import Config, ConfigError, TrainConfig
from ..core.batch import Batch, collate_samples
from ..core.samples import DatasetError, LogOptions
from ..core.height_shift import shift_heights
from ..core.thinning import thin_inputs
from .dataset import BagSampleStream, ConcatSamples, load_samples, ray_rng, split_by_time
from ..device import resolve_device
from ..io.frames import Sample
from ..evaluation.accumulator import MetricAccumulator, time_key
from .model import OccupancyNet
from ..evaluation.plots import plot_training_curves
from ..evaluation.predictors import score_depths
from ..core.render import depth_loss, render

CHECKPOINT_NAME = "checkpoint.pt"
MODEL_NAME = "model.pt"
LOG_NAME = "train_log.jsonl"
CURVES_NAME = "training_curves.png"


# ---------------------------------------------------------------------------------------
# distributed set-up


@dataclass
class DistInfo:
    rank: int = 0
    world_size: int = 1
    local_rank: int = 0

    @property
    def enabled(self) -> bool:
        return self.world_size > 1

    @property
    def is_main(self) -> bool:
        return self.rank == 0


def init_distributed(device_type: str) -> DistInfo:
    """Join the torchrun process group when WORLD_SIZE > 1 (NCCL on GPU, gloo on CPU)."""
    world = int(os.environ.get("WORLD_SIZE", "1"))
    if world <= 1:
        return DistInfo()
    if not dist.is_initialized():
        dist.init_process_group(backend="nccl" if device_type == "cuda" else "gloo")
    return DistInfo(rank=dist.get_rank(), world_size=dist.get_world_size(),
                    local_rank=int(os.environ.get("LOCAL_RANK", "0")))


def local_device(device: torch.device, info: DistInfo) -> torch.device:
    """``device``, where a bare "cuda" means this process's GPU (LOCAL_RANK)."""
    if device.type == "cuda" and device.index is None:
        device = torch.device("cuda", info.local_rank)
        torch.cuda.set_device(device)
    return device


# ---------------------------------------------------------------------------------------
# RNG state (kept in the checkpoint so that a resumed run draws what the killed one would)


def rng_state() -> dict[str, Any]:
    np_state = np.random.get_state()
    state = {"torch": torch.get_rng_state(), "python": list(random.getstate()[1]),
             "python_version": random.getstate()[0], "python_gauss": random.getstate()[2],
             "numpy": [np_state[0], torch.from_numpy(np_state[1].astype(np.int64)),
                       int(np_state[2]), int(np_state[3]), float(np_state[4])]}
    if torch.cuda.is_available():
        state["cuda"] = torch.cuda.get_rng_state_all()
    return state


def set_rng_state(state: dict[str, Any]) -> None:
    torch.set_rng_state(state["torch"])
    random.setstate((state["python_version"], tuple(state["python"]), state["python_gauss"]))
    kind, keys, pos, has_gauss, cached = state["numpy"]
    np.random.set_state((kind, keys.numpy().astype(np.uint32), pos, has_gauss, cached))
    if "cuda" in state and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(state["cuda"])


# ---------------------------------------------------------------------------------------
# the trainer


@dataclass
class TrainOptions:
    """Run settings that are not part of the model's Config."""

    device: str | None = None
    amp: str = "off"                 # off | bf16 | fp16 (GPU only)
    checkpoint_every: int = 0        # extra checkpoints every N steps (0: each epoch only)
    max_val_samples: int = 64
    progress: bool = True
    resume: bool = False
    max_steps: int = 0               # stop after this many global steps (0: no limit)
    init_from: Path | None = None    # start from this checkpoint's weights (fine-tuning)
    step_delay_s: float = 0.0        # testing aid: sleep after every step


@dataclass
class TrainResult:
    model: torch.nn.Module
    history: list[dict[str, Any]] = field(default_factory=list)
    val_history: list[dict[str, Any]] = field(default_factory=list)
    step: int = 0
    epoch: int = 0


def _autocast(device: torch.device, amp: str):
    if device.type != "cuda" or amp == "off":
        return nullcontext()
    return torch.autocast("cuda", dtype=torch.bfloat16 if amp == "bf16" else torch.float16)


def forward_loss(model: torch.nn.Module, batch: Batch, config: Config, loss_kind: str,
                 device: torch.device, amp: str = "off"):
    """Density from the model, rays rendered through it, depth loss; returns (loss, result)."""
    with _autocast(device, amp):
        sigma = model(batch.occupancy)
    if unwrap(model).variant == "static":
        sigma = sigma[:, :1]  # one grid for every time: the renderer shares a T = 1 grid
    result = render(sigma.float(), batch.origins, batch.ends, batch.t_index, batch.valid,
                    config.grid)
    return depth_loss(result, loss_kind), result


@torch.no_grad()
def validate(model: torch.nn.Module, samples: Sequence[Sample], config: Config,
             device: torch.device, loss_kind: str, batch_size: int, amp: str = "off"
             ) -> dict[str, Any]:
    """
    Return the validation loss and near-field L1/AbsRel per horizon over all rays of `samples`.

    Under the paper protocol (accumulator.MetricAccumulator without the Chamfer distances:
    a k-d tree per frame would make every epoch's validation several times slower).
    """
    was_training = model.training
    model.eval()
    acc = MetricAccumulator(config.horizon.output_times_s, protocol="paper", chamfer=False)
    loss_sum, rays = 0.0, 0
    for i in range(0, len(samples), batch_size):
        batch = collate_samples(samples[i:i + batch_size], config, device)
        loss, result = forward_loss(model, batch, config, loss_kind, device, amp)
        n = int(result.valid.sum())
        loss_sum += float(loss) * n
        rays += n
        # Scored as evaluate scores by default: the median depth (render.DEPTH_ESTIMATES).
        depth = torch.where(result.valid, result.median.double(), torch.nan).cpu().numpy()
        for b, sample in enumerate(batch.samples):  # the rays of a sample come first, in order
            score_depths(acc, sample, depth[b, :len(sample.output_points)], config.grid)
    model.train(was_training)
    return {"loss": loss_sum / rays if rays else math.nan, "rays": rays,
            "near_field": acc.summary()}


def _batches_in_memory(samples: Sequence[Sample], sampler: DistributedSampler, epoch: int,
                       batch_size: int, skip: int) -> Iterator[list[tuple[int, Sample]]]:
    sampler.set_epoch(epoch)
    order = list(iter(sampler))
    batches = [order[i:i + batch_size] for i in range(0, len(order), batch_size)]
    for idx in batches[skip:]:
        yield [(j, samples[j]) for j in idx]


def _batches_streamed(stream: BagSampleStream, epoch: int, batch_size: int, skip: int
                      ) -> Iterator[list[tuple[int, Sample]]]:
    stream.set_epoch(epoch)
    chunk: list[tuple[int, Sample]] = []
    k = 0
    for item in stream:
        chunk.append(item)
        if len(chunk) == batch_size:
            if k >= skip:
                yield chunk
            k += 1
            chunk = []
    if chunk and k >= skip:
        yield chunk


class _IndexDataset(torch.utils.data.Dataset):
    """Only a length, for DistributedSampler (samples are indexed by position)."""

    def __init__(self, n: int):
        self.n = n

    def __len__(self) -> int:
        return self.n

    def __getitem__(self, i: int) -> int:
        return i


def train(config: Config, train_data: Sequence[Sample] | BagSampleStream,
          val_samples: Sequence[Sample], out_dir: str | Path,
          options: TrainOptions | None = None) -> TrainResult:
    """Train (or resume) and return the model; files go to out_dir on rank 0."""
    opts = options or TrainOptions()
    tc: TrainConfig = config.train
    if opts.amp not in AMP_MODES:
        raise ConfigError(f"--amp {opts.amp!r} is not one of {', '.join(AMP_MODES)}")
    out_dir = Path(out_dir)
    device = resolve_device(opts.device)
    info = init_distributed(device.type)
    device = local_device(device, info)
    amp = opts.amp if device.type == "cuda" else "off"
    streamed = isinstance(train_data, BagSampleStream)
    if not streamed and len(train_data) == 0:
        raise DatasetError("no training samples (check the bags and --val-fraction)")

    torch.manual_seed(tc.seed)
    np.random.seed(tc.seed)
    random.seed(tc.seed)
    model = OccupancyNet(config).to(device)
    optimizer = torch.optim.Adam(model.parameters(), lr=tc.learning_rate,
                                 weight_decay=tc.weight_decay)
    scheduler = torch.optim.lr_scheduler.StepLR(optimizer, step_size=tc.lr_decay_epochs,
                                                gamma=tc.lr_decay)
    scaler = torch.amp.GradScaler("cuda", enabled=(amp == "fp16"))

    epoch, step, step_in_epoch = 0, 0, 0
    history: list[dict[str, Any]] = []
    val_history: list[dict[str, Any]] = []
    ckpt_path = out_dir / CHECKPOINT_NAME
    resuming = opts.resume and ckpt_path.exists()
    if opts.init_from is not None and not resuming:  # a resumed run has its own weights
        load_initial_weights(model, opts.init_from, config)
        if info.is_main:
            print(f"initialised the weights from {opts.init_from}; fresh optimiser and "
                  f"schedule", flush=True)
    if resuming:
        payload = read_checkpoint(ckpt_path, map_location=device)
        stored = Config.from_dict(payload["config"])
        # Everything but the epoch count must match: a run may be extended or shortened.
        diffs = [d for d in stored.differences(config, ("grid", "horizon", "model", "train"))
                 if not d.startswith("train.epochs:")]
        if diffs:
            raise CheckpointError(f"{ckpt_path}: cannot resume with a different config "
                                  f"(checkpoint != requested): " + "; ".join(diffs))
        st = payload["state"]
        model.load_state_dict(payload["model"])
        optimizer.load_state_dict(st["optimizer"])
        scheduler.load_state_dict(st["scheduler"])
        if "scaler" in st:
            scaler.load_state_dict(st["scaler"])
        epoch, step, step_in_epoch = st["epoch"], st["step"], st["step_in_epoch"]
        history, val_history = list(st["history"]), list(st["val_history"])
        set_rng_state(st["rng"])
        if info.is_main:
            print(f"resuming from {ckpt_path}: epoch {epoch}, step {step} "
                  f"({step_in_epoch} steps into the epoch)", flush=True)
    elif opts.resume and info.is_main:
        start = "the --init weights" if opts.init_from is not None else "scratch"
        print(f"--resume: {ckpt_path} does not exist yet; starting from {start}", flush=True)

    ddp_model: torch.nn.Module = model
    if info.enabled:
        ddp_model = torch.nn.parallel.DistributedDataParallel(
            model, device_ids=[device.index] if device.type == "cuda" else None)

    if streamed:
        train_data.rank, train_data.world_size = info.rank, info.world_size
        sampler = None
    else:
        sampler = DistributedSampler(_IndexDataset(len(train_data)), num_replicas=info.world_size,
                                     rank=info.rank, shuffle=True, seed=tc.seed)

    if info.is_main:
        out_dir.mkdir(parents=True, exist_ok=True)
        config.save_yaml(out_dir / "config.yaml")
        _rewrite_log(out_dir / LOG_NAME, history, val_history)
        if opts.init_from is not None and not resuming and len(val_samples):
            # Where fine-tuning starts from: the initial weights on the run's validation.
            val = validate(model, _spread(val_samples, opts.max_val_samples), config, device,
                           tc.loss, tc.batch_size, amp)
            val_history.append({"epoch": 0, "step": 0, **val})
            _append_log(out_dir / LOG_NAME, {"validation": val_history[-1]})

    def save(kind: str) -> None:
        if not info.is_main:
            return
        state = {"optimizer": optimizer.state_dict(), "scheduler": scheduler.state_dict(),
                 "scaler": scaler.state_dict(), "epoch": epoch, "step": step,
                 "step_in_epoch": step_in_epoch, "history": history,
                 "val_history": val_history, "rng": rng_state(), "saved_at": kind}
        save_checkpoint(ckpt_path, model, config, **state)

    ddp_model.train()
    stop = False
    while epoch < tc.epochs and not stop:
        if streamed:
            batches = _batches_streamed(train_data, epoch, tc.batch_size, step_in_epoch)
            total = None
        else:
            batches = _batches_in_memory(train_data, sampler, epoch, tc.batch_size, step_in_epoch)
            total = math.ceil(len(sampler) / tc.batch_size)
        bar = _progress(batches, total, step_in_epoch, epoch, tc.epochs,
                        opts.progress and info.is_main)
        for chunk in bar:
            t0 = time.perf_counter()
            samples = [augmented(s, tc, epoch, index) for index, s in chunk]
            # One generator per (epoch, sample): the ray subset never depends on order.
            rng = ray_rng(tc.seed, epoch, chunk[0][0])
            batch = collate_samples(samples, config, device, tc.rays_per_sample, rng)
            optimizer.zero_grad(set_to_none=True)
            loss, result = forward_loss(ddp_model, batch, config, tc.loss, device, amp)
            scaler.scale(loss).backward()
            scaler.step(optimizer)
            scaler.update()
            step += 1
            step_in_epoch += 1
            dt = time.perf_counter() - t0
            rays = int(result.valid.sum()) * info.world_size
            loss_value = float(loss.detach())
            record = {"step": step, "epoch": epoch, "loss": loss_value,
                      "lr": optimizer.param_groups[0]["lr"], "rays": rays,
                      "samples": len(samples) * info.world_size, "seconds": dt}
            history.append(record)
            if info.is_main:
                _append_log(out_dir / LOG_NAME, record)
                if hasattr(bar, "set_postfix"):
                    bar.set_postfix(loss=f"{loss_value:.3f}", rays_s=f"{rays / dt:,.0f}")
            if opts.checkpoint_every and step % opts.checkpoint_every == 0:
                save("step")
            if opts.step_delay_s:
                time.sleep(opts.step_delay_s)
            if opts.max_steps and step >= opts.max_steps:
                stop = True
                break
        if stop:
            save("step")
            if info.is_main:
                save_checkpoint(out_dir / MODEL_NAME, model, config, epoch=epoch, step=step,
                                validation=val_history[-1] if val_history else None)
            break
        epoch += 1
        step_in_epoch = 0
        scheduler.step()
        if info.enabled:
            _broadcast_buffers(model)
        if info.is_main and len(val_samples):
            val = validate(model, _spread(val_samples, opts.max_val_samples), config, device,
                           tc.loss, tc.batch_size, amp)
            val_record = {"epoch": epoch, "step": step, **val}
            val_history.append(val_record)
            _append_log(out_dir / LOG_NAME, {"validation": val_record})
            last = config.horizon.output_times_s[-1]
            nf = val["near_field"][time_key(last)]
            print(f"epoch {epoch}/{tc.epochs}: val loss {val['loss']:.3f}, near-field L1 @ "
                  f"{last:g} s {nf['l1']:.3f} m, AbsRel {100 * nf['absrel']:.1f} %", flush=True)
        save("epoch")
        if info.is_main:
            plot_training_curves(history, val_history, out_dir / CURVES_NAME,
                                 title=f"{config.name}: {tc.loss.upper()} loss")
            save_checkpoint(out_dir / MODEL_NAME, model, config, epoch=epoch, step=step,
                            validation=val_history[-1] if val_history else None)
        if info.enabled:
            dist.barrier()
    return TrainResult(model=model, history=history, val_history=val_history,
                       step=step, epoch=epoch)


def augmented(sample: Sample, tc: TrainConfig, epoch: int, index: int) -> Sample:
    """Return the training sample as its augmentations leave it: thinned, then shifted."""
    return height_shifted(thinned(sample, tc, epoch, index), tc, epoch, index)


def height_shifted(sample: Sample, tc: TrainConfig, epoch: int, index: int) -> Sample:
    """
    Return the training sample with its heights moved by up to ``tc.height_jitter_m``.

    The height augmentation (core/height_shift.shift_heights): the shift, uniform in
    +-height_jitter_m, is drawn from its own generator of (seed, epoch, sample), apart
    from the thinning's, so a resumed run shifts the same samples by the same amounts.
    """
    if tc.height_jitter_m <= 0:
        return sample
    rng = np.random.default_rng([tc.seed, epoch, index, 2])
    return shift_heights(sample, float(rng.uniform(-tc.height_jitter_m, tc.height_jitter_m)))


def thinned(sample: Sample, tc: TrainConfig, epoch: int, index: int) -> Sample:
    """
    Return the training sample, its input sweeps voxel-filtered for ``tc.thin_inputs`` of them.

    The density augmentation (core/thinning.thin_inputs): whether a sample is thinned,
    and at which cube edge (log-uniform in ``tc.thin_edge_m``), is drawn from its own
    generator of (seed, epoch, sample), so a resumed run thins the same samples.
    """
    if tc.thin_inputs <= 0:
        return sample
    rng = np.random.default_rng([tc.seed, epoch, index, 1])
    if rng.random() >= tc.thin_inputs:
        return sample
    lo, hi = np.log(tc.thin_edge_m[0]), np.log(tc.thin_edge_m[1])
    return thin_inputs(sample, float(np.exp(rng.uniform(lo, hi))))


def initial_weights(path: str | Path, config: Config) -> dict[str, torch.Tensor]:
    """
    Return the weights of the checkpoint ``--init`` names.

    Its grid, horizon, model and samples settings must be the run's, or the weights mean
    nothing.
    """
    payload = read_checkpoint(path)
    stored = Config.from_dict(payload["config"])
    diffs = stored.differences(config, ("grid", "horizon", "model", "samples"))
    if diffs:
        raise CheckpointError(f"{path}: --init needs a checkpoint of the same grid, horizon, "
                              f"model and samples settings as the run (checkpoint != "
                              f"requested): " + "; ".join(diffs))
    return payload["model"]


def load_initial_weights(model: torch.nn.Module, path: str | Path, config: Config) -> None:
    """
    Copy the ``--init`` checkpoint's weights into ``model``.

    float16 exports are cast to the parameters' dtype.
    """
    model.load_state_dict(initial_weights(path, config))


def _spread(samples: Sequence[Sample], n: int) -> list[Sample]:
    """At most n samples spread evenly over the sequence (the whole of it when n <= 0)."""
    if n <= 0 or len(samples) <= n:
        return [samples[i] for i in range(len(samples))]
    return [samples[int(i)] for i in np.linspace(0, len(samples) - 1, n).round()]


def _broadcast_buffers(model: torch.nn.Module) -> None:
    """
    Rank 0's BatchNorm running statistics to every rank.

    DDP keeps parameters equal through the gradient all-reduce and broadcasts buffers at
    the start of each forward pass, but the last forward of an epoch updates each rank's
    statistics locally; this makes every rank hold exactly the saved model.
    """
    for buf in model.buffers():
        dist.broadcast(buf.data, src=0)


def _progress(batches, total, done, epoch, epochs, enabled):
    if not enabled:
        return batches

    return tqdm(batches, total=None if total is None else total - done, initial=0,
                desc=f"epoch {epoch + 1}/{epochs}", unit="batch", dynamic_ncols=True,
                file=sys.stderr)


def _append_log(path: Path, record: dict[str, Any]) -> None:
    with open(path, "a") as fh:
        fh.write(json.dumps(record) + "\n")


def _rewrite_log(path: Path, history: list[dict], val_history: list[dict]) -> None:
    """Rewrite the log as of the checkpoint (a killed run may have logged steps past it)."""
    by_step: list[tuple[int, int, dict]] = [(r["step"], 0, r) for r in history]
    by_step += [(v["step"], 1, {"validation": v}) for v in val_history]
    by_step.sort(key=lambda x: (x[0], x[1]))
    with open(path, "w") as fh:
        for _, _, rec in by_step:
            fh.write(json.dumps(rec) + "\n")


def training_data(bags: Sequence[str | Path], config: Config, *, stride: int = 1,
                  stream: bool = False, val_bags: Sequence[str | Path] | None = None,
                  val_fraction: float | None = None, progress: bool = True,
                  log: LogOptions | None = None
                  ) -> tuple[Sequence[Sample] | BagSampleStream, Sequence[Sample]]:
    """
    (training data, validation samples) of the bags; ``log`` poses and levels their frames.

    stream: decode the training bags while training (BagSampleStream) instead of caching
    them; validation then comes from val_bags only. Otherwise the samples are cached, and
    validation is val_bags or the last val_fraction (default 0.1) of every bag's time line.
    """
    if stream:
        val = ConcatSamples(load_samples(val_bags, config, log=log)) if val_bags else []
        return BagSampleStream(bags, config, seed=config.train.seed, stride=stride, log=log), val
    if val_bags:
        train_data = ConcatSamples(load_samples(bags, config, stride, progress, log))
        return train_data, ConcatSamples(load_samples(val_bags, config, 1, progress, log))
    fraction = 0.1 if val_fraction is None else val_fraction
    if not 0.0 <= fraction < 1.0:
        raise ConfigError(f"--val-fraction = {fraction} must be in [0, 1)")
    parts = [split_by_time(samples, fraction)
             for samples in load_samples(bags, config, stride, progress, log)]
    return ConcatSamples([tr for tr, _ in parts]), ConcatSamples([va for _, va in parts])
