"""
Samples from bags -> batched tensors for training and evaluation.

Two ways to feed the trainer:

* ``load_samples`` -> ``CachedSamples``: every frame of the bags is decoded once and
  kept in memory (the bundled simulated bags are small: a minute of 10 Hz LiDAR is
  about 0.4 GB of points); samples are built from the cached frames when indexed.
  Epochs then cost no bag decoding, and a seeded permutation per epoch gives an
  exact, resumable data order.
* ``BagSampleStream``: an IterableDataset that decodes the bags while training, with a
  bounded shuffle buffer, for logs too big for memory. Memory stays bounded by the
  buffer; the order is still a pure function of (seed, epoch), so resume skips exactly
  the batches already seen.
"""
from __future__ import annotations

import random
from collections.abc import Sequence
from pathlib import Path
from typing import Iterable, Iterator

import numpy as np
from torch.utils.data import IterableDataset

from ..config import Config
from ..core.samples import LogOptions, frames_from_bag, make_sample, samples_from_frames
from ..io.bags import resolve_bags
from ..io.frames import Frame, Sample


class CachedSamples(Sequence):
    """
    The samples of one bag with its frames decoded once and kept in memory.

    Overlapping windows share frames, so caching the frames (not the Samples) costs
    one copy of the log: a minute of 10 Hz, 50k-point sweeps is about 0.4 GB, where the
    built Samples would hold every frame ten times. Indexing builds the Sample
    (samples.make_sample: a transform of the window's points, a few ms).
    """

    def __init__(self, frames: list[Frame], windows: list[tuple[tuple[int, ...], tuple[int, ...]]],
                 config: Config, source: str | Path = "<frames>"):
        self.frames = frames
        self.windows = windows
        self.config = config
        self.source = Path(source)

    @classmethod
    def from_frames(cls, frames: Iterable[Frame], config: Config, stride: int = 1,
                    source: str | Path = "<frames>") -> "CachedSamples":
        kept: list[Frame] = []

        def keep(it: Iterable[Frame]) -> Iterator[Frame]:
            for f in it:
                kept.append(f)
                yield f

        windows = []
        index_of: dict[int, int] = {}
        for sample in samples_from_frames(keep(frames), config, stride, source):
            # Builder frames arrive in order; map the window's stamps back to frame indices.
            for i in range(len(index_of), len(kept)):
                index_of.setdefault(int(kept[i].stamp_ns), i)
            windows.append((tuple(index_of[int(t)] for t in sample.input_stamps_ns),
                            tuple(index_of[int(t)] for t in sample.output_stamps_ns)))
        return cls(kept, windows, config, source)

    def __len__(self) -> int:
        return len(self.windows)

    def __getitem__(self, i):  # type: ignore[override]
        if isinstance(i, slice):
            return CachedSamples(self.frames, self.windows[i], self.config, self.source)

        ins, outs = self.windows[i]
        return make_sample([self.frames[k] for k in ins], [self.frames[k] for k in outs],
                           self.config)

    def stamps(self, i: int) -> tuple[int, int]:
        """(oldest input stamp, last output stamp) of window i, without building it."""
        ins, outs = self.windows[i]
        return int(self.frames[ins[0]].stamp_ns), int(self.frames[outs[-1]].stamp_ns)

    def subset(self, indices: Iterable[int]) -> "CachedSamples":
        return CachedSamples(self.frames, [self.windows[i] for i in indices], self.config,
                             self.source)


class ConcatSamples(Sequence):
    """Several CachedSamples (or lists) indexed as one sequence."""

    def __init__(self, parts: Sequence[Sequence[Sample]]):
        self.parts = [p for p in parts if len(p)]
        self.offsets = np.cumsum([0] + [len(p) for p in self.parts])

    def __len__(self) -> int:
        return int(self.offsets[-1])

    def __getitem__(self, i):  # type: ignore[override]
        if i < 0:
            i += len(self)
        if not 0 <= i < len(self):
            raise IndexError(i)
        k = int(np.searchsorted(self.offsets, i, side="right") - 1)
        return self.parts[k][i - int(self.offsets[k])]


def load_samples(bags: Sequence[str | Path], config: Config, stride: int = 1,
                 progress: bool = False, log: LogOptions | None = None
                 ) -> list[CachedSamples]:
    """
    Load the samples of every bag, frames cached in memory, one entry per bag as listed.

    A bag listed N times gives N entries (its samples count N times, as BagSampleStream
    reads it N times), decoded once and shared. log: how the frames are posed and
    levelled (core/samples.LogOptions); with progress, each bag's pose source and LiDAR
    height are printed.
    """
    loaded: dict[Path, CachedSamples] = {}
    out: list[CachedSamples] = []
    for bag in resolve_bags(bags):
        if bag not in loaded:
            frames = frames_from_bag(bag, log, config.grid)
            loaded[bag] = CachedSamples.from_frames(frames, config, stride, bag)
            if progress:
                print(frames.describe(), flush=True)
                print(f"{bag}: {len(loaded[bag].frames)} frames, {len(loaded[bag])} samples",
                      flush=True)
        elif progress:
            print(f"{bag}: listed again, its {len(loaded[bag])} samples count once more",
                  flush=True)
        out.append(loaded[bag])
    return out


def split_by_time(samples: Sequence[Sample], val_fraction: float):
    """
    Hold out the last `val_fraction` of a bag's time line: (train, val).

    A sample is in validation when its oldest input frame is at or after the cut and in
    training when its last output frame is before it; windows straddling the cut are
    dropped so that no frame is seen by both.
    """
    if len(samples) == 0 or val_fraction <= 0:
        return samples, samples[:0]
    if isinstance(samples, CachedSamples):
        spans = [samples.stamps(i) for i in range(len(samples))]
    else:
        spans = [(int(s.input_stamps_ns[0]), int(s.output_stamps_ns[-1])) for s in samples]
    first = min(a for a, _ in spans)
    last = max(b for _, b in spans)
    cut = last - val_fraction * (last - first)
    train = [i for i, (_, b) in enumerate(spans) if b < cut]
    val = [i for i, (a, _) in enumerate(spans) if a >= cut]
    if isinstance(samples, CachedSamples):
        return samples.subset(train), samples.subset(val)
    return [samples[i] for i in train], [samples[i] for i in val]


def ray_rng(seed: int, epoch: int, index: int) -> np.random.Generator:
    """Ray-subset generator for one sample of one epoch (independent of any global RNG)."""
    return np.random.default_rng([seed, epoch, index])


class BagSampleStream(IterableDataset):
    """
    Samples decoded from bags while iterating, shuffled within a bounded buffer.

    Memory holds at most `buffer_size` samples. With `rank`/`world_size` each process
    keeps every world_size-th sample of the shuffled stream (DDP sharding). Iterating
    yields (global_index, Sample) so ray subsets stay tied to the sample, not to order.
    """

    def __init__(self, bags: Sequence[str | Path], config: Config, seed: int = 0,
                 stride: int = 1, buffer_size: int = 64, rank: int = 0, world_size: int = 1,
                 log: LogOptions | None = None):
        super().__init__()
        self.log = log
        self.bags = resolve_bags(bags)
        self.config = config
        self.seed = seed
        self.stride = stride
        self.buffer_size = max(1, buffer_size)
        self.rank, self.world_size = rank, world_size
        self.epoch = 0

    def set_epoch(self, epoch: int) -> None:
        self.epoch = epoch

    def _raw(self) -> Iterator[Sample]:
        for bag in self.bags:
            yield from samples_from_frames(frames_from_bag(bag, self.log, self.config.grid),
                                           self.config, self.stride, bag)

    def __iter__(self) -> Iterator[tuple[int, Sample]]:
        rnd = random.Random(self.seed * 100_003 + self.epoch)
        buffer: list[tuple[int, Sample]] = []
        k = 0
        for index, sample in enumerate(self._raw()):
            buffer.append((index, sample))
            if len(buffer) >= self.buffer_size:
                item = buffer.pop(rnd.randrange(len(buffer)))
                if k % self.world_size == self.rank:
                    yield item
                k += 1
        rnd.shuffle(buffer)
        for item in buffer:
            if k % self.world_size == self.rank:
                yield item
            k += 1
