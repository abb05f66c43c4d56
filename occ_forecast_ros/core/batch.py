"""
Samples -> one batch of tensors: voxelized inputs and padded future rays.

The step from a Sample to the network's input and the renderer's rays, for training and
evaluation.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch

from ..config import Config
from ..io.frames import Sample
from .free_space import SeenSpace, seen_by_newest_sweep
from .voxelize import voxelize


@dataclass
class Batch:
    """
    A batch on one device. Rays are padded to the longest sample; `valid` marks real ones.

    occupancy: [B, T_in, Z, Y, X] float32 binary input occupancy (network_input; one more
        slice, the newest sweep's free space, with config.model.free_space_input).
    origins / ends: [B, R, 3] float32 future ray origins and real returns (reference frame).
    t_index: [B, R] int64 output time index of every ray.
    valid: [B, R] bool.
    samples: the Samples the batch was made of (CPU, for metrics and plots).
    """

    occupancy: torch.Tensor
    origins: torch.Tensor
    ends: torch.Tensor
    t_index: torch.Tensor
    valid: torch.Tensor
    samples: list[Sample]

    @property
    def n_rays(self) -> int:
        return int(self.valid.sum())


def select_rays(sample: Sample, rays_per_sample: int, rng: np.random.Generator | None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the sample's future rays, optionally a random subset of `rays_per_sample` of them."""
    origins, ends, t_index = sample.output_rays()
    if rays_per_sample and len(ends) > rays_per_sample:
        rng = rng if rng is not None else np.random.default_rng()
        keep = np.sort(rng.choice(len(ends), rays_per_sample, replace=False))
        origins, ends, t_index = origins[keep], ends[keep], t_index[keep]
    return origins, ends, t_index


def network_input(samples: Sequence[Sample], config: Config, device: torch.device | str = "cpu",
                  seen: Sequence[SeenSpace] | None = None) -> torch.Tensor:
    """
    Return the network's input for ``samples``: [B, T_in, Z, Y, X] float32.

    The binary occupancy of every past sweep; with config.model.free_space_input one more
    slice, 1 where a ray of the newest sweep crossed the voxel. ``seen``: each sample's
    seen_by_newest_sweep, when the caller has it already.
    """
    device = torch.device(device)
    n_input, free_space = config.horizon.n_input, config.model.free_space_input
    occupancy = voxelize([s.input_points for s in samples], n_input, config.grid,
                         device=device, slices=n_input + int(free_space))
    if not free_space:
        return occupancy
    if seen is None:
        seen = [seen_by_newest_sweep(s, config.grid) for s in samples]
    for b, v in enumerate(seen):  # the last slice, left zero by voxelize
        occupancy[b, n_input] = torch.from_numpy(v.free).to(device)
    return occupancy


def collate_samples(samples: Sequence[Sample], config: Config, device: torch.device | str = "cpu",
                    rays_per_sample: int = 0, rng: np.random.Generator | None = None,
                    seen: Sequence[SeenSpace] | None = None) -> Batch:
    """
    Build the network input and pad the future rays of a list of samples into one Batch.

    ``seen``: as network_input.
    """
    device = torch.device(device)
    occupancy = network_input(samples, config, device, seen)
    rays = [select_rays(s, rays_per_sample, rng) for s in samples]
    r_max = max(1, max(len(e) for _, e, _ in rays))
    b = len(samples)
    origins = np.zeros((b, r_max, 3), np.float32)
    ends = np.zeros((b, r_max, 3), np.float32)
    t_index = np.zeros((b, r_max), np.int64)
    valid = np.zeros((b, r_max), bool)
    for i, (o, e, t) in enumerate(rays):
        n = len(e)
        origins[i, :n], ends[i, :n], t_index[i, :n], valid[i, :n] = o, e, t, True
        # Padding rays get a harmless non-degenerate geometry (they are masked anyway).
        origins[i, n:] = 0.0
        ends[i, n:] = (1.0, 0.0, 0.0)
    return Batch(occupancy=occupancy,
                 origins=torch.from_numpy(origins).to(device),
                 ends=torch.from_numpy(ends).to(device),
                 t_index=torch.from_numpy(t_index).to(device),
                 valid=torch.from_numpy(valid).to(device),
                 samples=list(samples))
