"""
One simulated LiDAR sweep: the sensor model's rays cast against the world at a frame.

The sweep is instantaneous at the frame stamp (no rolling-shutter motion). Returns get
Gaussian range noise clipped to +/- NOISE_CLIP, coordinates rounded to COORDINATE_QUANTUM
(the ground truth is grown by both, GROUND_TRUTH_MARGIN, so it contains every return),
random dropouts, and an intensity from the surface reflectivity and the incidence angle;
rays with no surface within max_range give no return.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.rays import point_at_depth
from ..sensors import SensorModel
from .raycast import NO_HIT, cast_rays
from .world import REFLECTIVITY, World

RANGE_NOISE_STD = 0.015  # metres, VLP-class datasheet accuracy (+/- 3 cm at 2 sigma)
NOISE_CLIP = 0.03  # metres; the ground truth grows every primitive by this margin
DROPOUT = 0.02  # probability that any ray gives no return
GRAZING_DROPOUT = 0.5  # extra dropout probability for grazing incidence (cos < 0.1)
# Coordinates are rounded to 1/256 m (well below the range noise): the low mantissa bits
# become zeros, which halves the zstd-compressed size of the bundled bags.
COORDINATE_QUANTUM = 1.0 / 256.0
# The ground truth grows every primitive by the noise bound plus the rounding
# (<= quantum * sqrt(3) / 2).
GROUND_TRUTH_MARGIN = NOISE_CLIP + COORDINATE_QUANTUM


@dataclass
class LidarNoise:
    range_std: float = RANGE_NOISE_STD
    clip: float = NOISE_CLIP
    dropout: float = DROPOUT
    grazing_dropout: float = GRAZING_DROPOUT


def simulate_sweep(world: World, k: int, sensor: SensorModel, T_base_lidar: np.ndarray,
                   rng: np.random.Generator, max_range: float | None = None,
                   noise: LidarNoise = LidarNoise(),
                   quantum: float = COORDINATE_QUANTUM) -> dict[str, np.ndarray]:
    """
    Return the columns of the cloud of frame k in the LiDAR frame.

    The columns: x, y, z (float32), intensity (uint8), ring (uint16).
    """
    max_range = float(sensor.max_range if max_range is None else min(max_range, sensor.max_range))
    T_world_lidar = world.T_odom_base(k) @ T_base_lidar
    origins, dirs, rings = sensor.ray_pattern(T_world_lidar)
    prims = world.primitives_at(k).near(T_world_lidar[:2, 3], max_range + 1.0)

    n = len(origins)
    # Draw every random number for every ray, hit or not, so the stream does not depend on the
    # scene.
    u_drop = rng.random(n)
    noise_m = np.clip(rng.normal(0.0, noise.range_std, n), -noise.clip, noise.clip)
    u_int = rng.normal(0.0, 3.0, n)
    ray_keys = rng.integers(0, 2 ** 63, n, dtype=np.uint64)  # depths in porous vegetation
    dist, cls, cosi = cast_rays(origins, dirs, prims, max_range, water=world.water,
                                ray_keys=ray_keys, relief=world.relief)
    keep = (cls != NO_HIT) & (u_drop >= noise.dropout)
    keep &= ~((cosi < 0.1) & (u_drop < noise.dropout + noise.grazing_dropout))
    rng_m = dist + noise_m
    keep &= (rng_m >= sensor.min_range) & (rng_m <= max_range)

    # Points in the LiDAR frame: the ray pattern there, scaled by the measured range.
    o_s = sensor.origins()[keep].astype(np.float64)
    d_s = sensor.directions()[keep].astype(np.float64)
    pts = point_at_depth(o_s, d_s, rng_m[keep])
    if quantum:
        pts = np.round(pts / quantum) * quantum
    refl = REFLECTIVITY[cls[keep]]
    intensity = np.clip(255.0 * refl * (0.25 + 0.75 * cosi[keep]) + u_int[keep], 0, 255)
    return {"x": pts[:, 0].astype(np.float32), "y": pts[:, 1].astype(np.float32),
            "z": pts[:, 2].astype(np.float32), "intensity": np.round(intensity).astype(np.uint8),
            "ring": rings[keep].astype(np.uint16)}
