"""
The road a little off its estimate: every height of a Sample moved by the same amount.

The level_base grid counts z from the LiDAR height the mount rule chose
(core/samples.reference_pose), and the CPU grid puts the road on the face between two
layers. An estimate a centimetre off moves the road's returns across that face, so a
network that saw one mount only learns where that mount's estimate puts the road within a
layer. ``shift_heights`` moves a Sample's reference frame down by ``dz`` (every height in
it rises by ``dz``), as an estimate ``dz`` too high would; training's height augmentation
(``train.height_jitter_m``: docs/training.md) draws one such shift per sample.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..io.frames import Sample

__all__ = ["shift_heights"]


def shift_heights(sample: Sample, dz: float) -> Sample:
    """Return ``sample`` in its reference frame moved ``dz`` metres down along its z."""
    def raised(rows: np.ndarray) -> np.ndarray:
        out = rows.copy()
        out[..., 2] += np.asarray(dz, out.dtype)
        return out

    T_ref_output = sample.T_ref_output.copy()
    T_ref_output[:, 2, 3] += dz
    T_world_ref = sample.T_world_ref.copy()
    T_world_ref[:3, 3] -= T_world_ref[:3, 2] * dz  # p_world is unchanged for p_ref + dz z
    return replace(sample, input_points=raised(sample.input_points),
                   input_origins=raised(sample.input_origins),
                   output_points=raised(sample.output_points),
                   output_origins=raised(sample.output_origins),
                   T_ref_output=T_ref_output, T_world_ref=T_world_ref)
