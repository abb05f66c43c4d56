"""Checkpoints of untrained networks, saved like trained ones."""
from __future__ import annotations

from pathlib import Path

import torch

from occ_forecast_ros.learning.checkpoint import save_checkpoint
from occ_forecast_ros.config import Config
from occ_forecast_ros.learning.model import OccupancyNet

from .configs import node_config
from .processes import REPO

#: The shipped 10 Hz checkpoint, which tests score real and simulated drives with.
SHIPPED_CPU_1S = REPO / "models" / "cpu-1s.pt"


def make_checkpoint(path: Path, config: Config | None = None,
                    density_bias: float | None = 0.2) -> Path:
    """
    Save an untrained OccupancyNet of `config` (default: node_config()) like a trained one.

    The output biases are raised to density_bias so that the untrained net predicts
    some density everywhere (rays stop, voxels pass the threshold) instead of ReLU zeros;
    None keeps them as initialised.
    """
    torch.manual_seed(0)
    config = config or node_config()
    model = OccupancyNet(config).eval()
    if density_bias is not None:
        with torch.no_grad():
            model.skip.bias.fill_(density_bias)
    save_checkpoint(path, model, config)
    return path
