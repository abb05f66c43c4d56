"""
Typed configuration: grid, horizon, model and training settings, YAML I/O and presets.

Every value is checked on construction; a bad value raises ConfigError naming the key
(dotted, e.g. ``grid.voxel_size``), the value and the allowed range.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import yaml

from .errors import OccForecastError


class ConfigError(OccForecastError, ValueError):
    """A configuration value is missing, of the wrong type, or out of range."""


def _check_range(key: str, value: float, low: float | None = None, high: float | None = None,
                 low_open: bool = False) -> None:
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
        raise ConfigError(f"{key} = {value!r} is not a finite number")
    too_low = low is not None and (value <= low if low_open else value < low)
    too_high = high is not None and value > high
    if too_low or too_high:
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        bracket = "(" if low_open else "["
        raise ConfigError(f"{key} = {value!r} is out of range: allowed {bracket}{lo}, {hi}]")


def _check_int(key: str, value: Any, low: int, high: int) -> None:
    if not isinstance(value, int) or isinstance(value, bool):
        raise ConfigError(f"{key} = {value!r} must be an integer in [{low}, {high}]")
    if not low <= value <= high:
        raise ConfigError(f"{key} = {value!r} is out of range: allowed [{low}, {high}]")


def _check_choice(key: str, value: Any, choices: tuple[str, ...]) -> None:
    if value not in choices:
        raise ConfigError(f"{key} = {value!r} is not one of {', '.join(choices)}")


#: The reference frames a grid can be laid in (GridConfig.frame).
REFERENCE_FRAMES = ("sensor", "level", "level_base")


@dataclass(frozen=True)
class GridConfig:
    """
    Axis-aligned voxel grid in the reference frame of a sample, metres.

    ``frame`` says which frame that is (``REFERENCE_FRAMES``):
      * ``"sensor"``: the LiDAR frame at t0, as in the paper (the paper presets);
      * ``"level"``: origin at the LiDAR at t0, z up along the odometry frame's z, x along
        the heading of base_link (the vehicle), whatever the LiDAR's mounting yaw, tilt
        or roll; so one checkpoint serves any mounting;
      * ``"level_base"``: the same axes, with the origin moved down from the LiDAR by its
        height above the road (``Frame.sensor_height_m``: base_link's plane where the
        mount puts base_link on the road, else the road estimated from the sweeps;
        estimation/ground.py), so z is height above the road whatever the mounting height
        and wherever base_link sits: the road lies at the same place in the layers for
        every LiDAR (the CPU presets; ``base_height_m``).
    The voxel size is the same along x, y and z, so renderer distances in voxel units
    convert to metres by one factor. Tensors index it as [..., Z, Y, X].
    """

    x_range: tuple[float, float] = (-70.0, 70.0)
    y_range: tuple[float, float] = (-70.0, 70.0)
    z_range: tuple[float, float] = (-4.5, 4.5)
    voxel_size: float = 0.2
    frame: str = "sensor"

    def __post_init__(self) -> None:
        if self.frame not in REFERENCE_FRAMES:
            raise ConfigError(f"grid.frame = {self.frame!r} is not one of "
                              f"{', '.join(REFERENCE_FRAMES)}")
        _check_range("grid.voxel_size", self.voxel_size, 0.0, 10.0, low_open=True)
        for name in ("x_range", "y_range", "z_range"):
            rng = getattr(self, name)
            if len(rng) != 2:
                raise ConfigError(f"grid.{name} = {rng!r} must be [min, max]")
            lo, hi = rng
            _check_range(f"grid.{name}[0]", lo, -1000.0, 1000.0)
            _check_range(f"grid.{name}[1]", hi, lo, 1000.0, low_open=True)
            n = (hi - lo) / self.voxel_size
            if abs(n - round(n)) > 1e-6:
                raise ConfigError(
                    f"grid.{name} = {list(rng)} is not a whole number of voxels of "
                    f"grid.voxel_size = {self.voxel_size} ({n:.4f})")
            object.__setattr__(self, name, (float(lo), float(hi)))

    @property
    def shape_zyx(self) -> tuple[int, int, int]:
        """Voxels along z, y and x (the order of the tensors)."""
        v = self.voxel_size
        return (round((self.z_range[1] - self.z_range[0]) / v),
                round((self.y_range[1] - self.y_range[0]) / v),
                round((self.x_range[1] - self.x_range[0]) / v))

    @property
    def lower(self) -> tuple[float, float, float]:
        """Lower corner (x, y, z) in metres."""
        return (self.x_range[0], self.y_range[0], self.z_range[0])

    @property
    def upper(self) -> tuple[float, float, float]:
        """Upper corner (x, y, z) in metres."""
        return (self.x_range[1], self.y_range[1], self.z_range[1])

    @property
    def bev_extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max): the bird's-eye view's bounds, as imshow takes them."""
        return (*self.x_range, *self.y_range)

    @property
    def shape_xyz(self) -> tuple[int, int, int]:
        """Voxels along x, y and z (``shape_zyx`` reversed, in the order of ``lower``)."""
        return self.shape_zyx[::-1]

    def index_of(self, points):
        """
        Voxel index of each point: ((N, 3) int64 ix, iy, iz; (N,) bool inside).

        points: (N, >= 3) x, y, z in metres, a numpy array or a torch tensor (the result
        is of the same kind, on the same device). Floor indexing, half-open voxels:
        ix = floor((x - x_min) / voxel_size) in float64, so a point on the face between
        two voxels belongs to the upper one and a point on the grid's upper face is
        outside. Non-finite points are outside; indices of points outside are clipped to
        [-1, n] so that far-away points cannot overflow.
        """
        if isinstance(points, np.ndarray) or not hasattr(points, "device"):
            p = np.asarray(points, dtype=np.float64)[:, :3]
            idx = np.floor((p - np.asarray(self.lower)) / self.voxel_size)
            idx = np.where(np.isfinite(idx), idx, -1.0)
            idx = np.clip(idx, -1, max(self.shape_zyx)).astype(np.int64)
            inside = ((idx >= 0) & (idx < np.asarray(self.shape_xyz))).all(axis=1)
            return idx, inside
        import torch  # only a tensor caller gets here, and it has torch loaded

        p = points[:, :3].to(torch.float64)
        lower = torch.tensor(self.lower, dtype=torch.float64, device=p.device)
        idx = torch.floor((p - lower) / self.voxel_size)
        idx = torch.where(torch.isfinite(idx), idx, torch.full_like(idx, -1.0))
        idx = idx.clamp(-1, max(self.shape_zyx)).to(torch.int64)
        dims = torch.tensor(self.shape_xyz, dtype=torch.int64, device=p.device)
        return idx, ((idx >= 0) & (idx < dims)).all(dim=1)

    def index_span(self, axis: int, low: float, high: float) -> tuple[int, int]:
        """
        Return indices [a, b) along ``axis`` from the voxel of ``low`` to the voxel of ``high``.

        ``axis`` is 0 (x), 1 (y) or 2 (z); the span is clipped to the grid, and a >= b
        means no voxel.
        """
        lower, v = self.lower[axis], self.voxel_size
        a = int(np.floor((low - lower) / v))
        b = int(np.floor((high - lower) / v)) + 1
        return max(a, 0), min(b, self.shape_xyz[axis])

    def lower_faces(self, axis: int, indices) -> np.ndarray:
        """float64 coordinate along ``axis`` of the lower face of voxels ``indices``."""
        return self.lower[axis] + np.asarray(indices, dtype=np.float64) * self.voxel_size

    def centres(self, axis: int, indices) -> np.ndarray:
        """float64 coordinate along ``axis`` of the centre of voxels ``indices``."""
        return self.lower[axis] + (np.asarray(indices, dtype=np.float64) + 0.5) * self.voxel_size

    def voxel_centres(self, ix, iy, iz) -> np.ndarray:
        """(N, 3) float64 centres x, y, z of the voxels given by index arrays."""
        idx = np.stack([np.asarray(ix), np.asarray(iy), np.asarray(iz)], axis=-1)
        return np.asarray(self.lower) + (idx.astype(np.float64) + 0.5) * self.voxel_size

    @property
    def z_centres(self) -> np.ndarray:
        """(Z,) float64 height of each layer's centre."""
        return self.centres(2, np.arange(self.shape_zyx[0]))

    def base_height_m(self, lidar_height_m: float) -> float:
        """Height of the road (base) plane in this grid, for a LiDAR lidar_height_m above it."""
        return 0.0 if self.frame == "level_base" else -float(lidar_height_m)

    def layers_between(self, z_low: float, z_high: float) -> np.ndarray:
        """(Z,) bool: layers whose centre lies in the closed band [z_low, z_high]."""
        z = self.z_centres
        return (z >= z_low) & (z <= z_high)


@dataclass(frozen=True)
class HorizonConfig:
    """
    Which frames make a sample: n_input past frames ending at t0, n_output after it.

    Input frames are at t0 - k * input_period_s (k = n_input-1 .. 0), output frames at
    t0 + k * output_period_s (k = 1 .. n_output). A frame matches a wanted time when its
    stamp is within tolerance_s of it.
    """

    n_input: int = 5
    n_output: int = 5
    input_period_s: float = 0.2
    output_period_s: float = 0.2
    tolerance_s: float = 0.03

    def __post_init__(self) -> None:
        _check_int("horizon.n_input", self.n_input, 1, 32)
        _check_int("horizon.n_output", self.n_output, 1, 32)
        _check_range("horizon.input_period_s", self.input_period_s, 0.0, 10.0, low_open=True)
        _check_range("horizon.output_period_s", self.output_period_s, 0.0, 10.0, low_open=True)
        half = min(self.input_period_s, self.output_period_s) / 2
        _check_range("horizon.tolerance_s", self.tolerance_s, 0.0, half)

    @property
    def output_times_s(self) -> tuple[float, ...]:
        """Future times after t0, seconds."""
        return tuple(round(self.output_period_s * (k + 1), 9) for k in range(self.n_output))

    @property
    def input_times_s(self) -> tuple[float, ...]:
        """Past times relative to t0 (<= 0), oldest first."""
        return tuple(round(-self.input_period_s * k, 9) for k in reversed(range(self.n_input)))

    @property
    def input_offsets_ns(self) -> tuple[int, ...]:
        """``input_times_s`` in integer nanoseconds (the last is 0, t0 itself)."""
        return tuple(int(round(t * 1e9)) for t in self.input_times_s)

    @property
    def output_offsets_ns(self) -> tuple[int, ...]:
        """``output_times_s`` in integer nanoseconds."""
        return tuple(int(round(t * 1e9)) for t in self.output_times_s)

    @property
    def tolerance_ns(self) -> int:
        """``tolerance_s`` in integer nanoseconds."""
        return int(round(self.tolerance_s * 1e9))

    @property
    def input_span_s(self) -> float:
        """Seconds from the oldest input frame to t0."""
        return round(self.input_period_s * (self.n_input - 1), 9)

    @property
    def output_span_s(self) -> float:
        """Seconds from t0 to the last output frame (the forecast horizon)."""
        return self.output_times_s[-1]

    @property
    def window_span_s(self) -> float:
        """Seconds from the oldest input frame to the last output frame of one sample."""
        return round(self.input_span_s + self.output_span_s, 9)


MODEL_VARIANTS = ("static", "dynamic", "residual")
PAPER_ENCODER_WIDTHS = (32, 64, 128, 256, 256)


@dataclass(frozen=True)
class ModelConfig:
    """The occupancy network (paper appendix); widths are configurable for CPU presets."""

    variant: str = "dynamic"
    encoder_widths: tuple[int, ...] = PAPER_ENCODER_WIDTHS
    encoder_layers: tuple[int, ...] = (2, 2, 3, 6, 5)
    decoder_widths: tuple[int, ...] = (128, 64)
    # Also feed the network the voxels the newest sweep's rays crossed (Z more input
    # channels, core/free_space.py): binary occupancy alone cannot tell space seen empty
    # from space never observed. False = the paper's input.
    free_space_input: bool = False
    # Kernel sizes of the two convolutions at full resolution into the output channels:
    # the skip from the input and the decoder's last conv. 3 = the paper's; 1 costs a
    # ninth of the multiply-adds (the two were a third of the CPU network's time).
    skip_kernel: int = 3
    head_kernel: int = 3

    def __post_init__(self) -> None:
        _check_choice("model.variant", self.variant, MODEL_VARIANTS)
        for name in ("skip_kernel", "head_kernel"):
            if getattr(self, name) not in (1, 3):
                raise ConfigError(f"model.{name} = {getattr(self, name)!r} must be 1 or 3")
        if not isinstance(self.free_space_input, bool):
            raise ConfigError(f"model.free_space_input = {self.free_space_input!r} must be "
                              f"true or false")
        if len(self.encoder_widths) != 5:
            raise ConfigError(f"model.encoder_widths = {list(self.encoder_widths)} "
                              f"must have 5 entries")
        if len(self.encoder_layers) != 5:
            raise ConfigError(f"model.encoder_layers = {list(self.encoder_layers)} "
                              f"must have 5 entries")
        if len(self.decoder_widths) != 2:
            raise ConfigError(f"model.decoder_widths = {list(self.decoder_widths)} "
                              f"must have 2 entries")
        for i, w in enumerate(self.encoder_widths):
            _check_int(f"model.encoder_widths[{i}]", w, 1, 4096)
        for i, n in enumerate(self.encoder_layers):
            _check_int(f"model.encoder_layers[{i}]", n, 1, 64)
        for i, w in enumerate(self.decoder_widths):
            _check_int(f"model.decoder_widths[{i}]", w, 1, 4096)
        object.__setattr__(self, "encoder_widths", tuple(self.encoder_widths))
        object.__setattr__(self, "encoder_layers", tuple(self.encoder_layers))
        object.__setattr__(self, "decoder_widths", tuple(self.decoder_widths))


LOSSES = ("l1", "l2", "absrel")


@dataclass(frozen=True)
class TrainConfig:
    """Optimisation settings. Defaults follow the paper: Adam, step decay of the rate."""

    loss: str = "l1"
    learning_rate: float = 5e-4
    lr_decay_epochs: int = 5
    lr_decay: float = 0.1
    epochs: int = 15
    batch_size: int = 4
    rays_per_sample: int = 0  # 0 = every future return; >0 = random subset per sample
    weight_decay: float = 0.0
    num_workers: int = 0
    seed: int = 0
    # Density augmentation (core/thinning.thin_inputs): this share of the training samples
    # has every input sweep voxel-filtered, at a cube edge drawn log-uniformly from
    # thin_edge_m, as SLAM keyframes are; 0 = off (the paper's training).
    thin_inputs: float = 0.0
    thin_edge_m: tuple[float, float] = (0.2, 0.8)
    # Height augmentation (core/height_shift.shift_heights): every training sample's heights
    # move by one draw, uniform in +-height_jitter_m, as an error of the LiDAR-height
    # estimate would move them; 0 = off (the paper's training).
    height_jitter_m: float = 0.0

    @property
    def final_learning_rate(self) -> float:
        """Return the learning rate of the schedule's last epoch (after its step decays)."""
        return self.learning_rate * self.lr_decay ** ((self.epochs - 1) // self.lr_decay_epochs)

    def __post_init__(self) -> None:
        _check_choice("train.loss", self.loss, LOSSES)
        _check_range("train.learning_rate", self.learning_rate, 0.0, 1.0, low_open=True)
        _check_int("train.lr_decay_epochs", self.lr_decay_epochs, 1, 10000)
        _check_range("train.lr_decay", self.lr_decay, 0.0, 1.0, low_open=True)
        _check_int("train.epochs", self.epochs, 1, 100000)
        _check_int("train.batch_size", self.batch_size, 1, 4096)
        _check_int("train.rays_per_sample", self.rays_per_sample, 0, 10_000_000)
        _check_range("train.weight_decay", self.weight_decay, 0.0, 1.0)
        _check_int("train.num_workers", self.num_workers, 0, 64)
        _check_int("train.seed", self.seed, 0, 2**31 - 1)
        _check_range("train.thin_inputs", self.thin_inputs, 0.0, 1.0)
        _check_range("train.height_jitter_m", self.height_jitter_m, 0.0, 1.0)
        if len(self.thin_edge_m) != 2:
            raise ConfigError(f"train.thin_edge_m = {self.thin_edge_m!r} must be [min, max]")
        lo, hi = (float(v) for v in self.thin_edge_m)
        _check_range("train.thin_edge_m[0]", lo, 0.0, 10.0, low_open=True)
        _check_range("train.thin_edge_m[1]", hi, lo, 10.0)
        object.__setattr__(self, "thin_edge_m", (lo, hi))


@dataclass(frozen=True)
class SampleConfig:
    """How frames become samples: the ego-vehicle box (sensor frame) whose points are dropped."""

    ego_box_min: tuple[float, float, float] = (-3.0, -1.5, -3.0)
    ego_box_max: tuple[float, float, float] = (3.0, 1.5, 1.0)

    def __post_init__(self) -> None:
        for key in ("ego_box_min", "ego_box_max"):
            v = getattr(self, key)
            if len(v) != 3:
                raise ConfigError(f"samples.{key} = {v!r} must be [x, y, z]")
            for i, c in enumerate(v):
                _check_range(f"samples.{key}[{i}]", c, -100.0, 100.0)
            object.__setattr__(self, key, tuple(float(c) for c in v))
        for i in range(3):
            if self.ego_box_min[i] > self.ego_box_max[i]:
                raise ConfigError(
                    f"samples.ego_box_min[{i}] = {self.ego_box_min[i]} is above "
                    f"samples.ego_box_max[{i}] = {self.ego_box_max[i]}")


@dataclass(frozen=True)
class Config:
    """Everything that defines a model and its samples; stored inside checkpoints."""

    name: str = "custom"
    grid: GridConfig = field(default_factory=GridConfig)
    horizon: HorizonConfig = field(default_factory=HorizonConfig)
    model: ModelConfig = field(default_factory=ModelConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    samples: SampleConfig = field(default_factory=SampleConfig)

    def to_dict(self) -> dict[str, Any]:
        return _to_plain(dataclasses.asdict(self))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "Config":
        return _from_dict(cls, data, "")

    def replace(self, **sections: Any) -> "Config":
        return dataclasses.replace(self, **sections)

    def save_yaml(self, path: str | Path) -> None:
        Path(path).write_text(yaml.safe_dump(self.to_dict(), sort_keys=False))

    @classmethod
    def load_yaml(cls, path: str | Path) -> "Config":
        path = Path(path)
        try:
            data = yaml.safe_load(path.read_text())
        except FileNotFoundError:
            raise ConfigError(f"{path}: no such config file") from None
        except yaml.YAMLError as exc:
            raise ConfigError(f"{path}: not valid YAML: {exc}") from None
        if not isinstance(data, Mapping):
            raise ConfigError(f"{path}: expected a mapping at the top level")
        try:
            return cls.from_dict(data)
        except ConfigError as exc:
            raise ConfigError(f"{path}: {exc}") from None

    def differences(self, other: "Config",
                    sections: tuple[str, ...] = ("grid", "horizon")) -> list[str]:
        """Human-readable 'key: mine != theirs' lines for the given sections."""
        mine, theirs = self.to_dict(), other.to_dict()
        out = []
        for sec in sections:
            for key in mine[sec]:
                if mine[sec][key] != theirs[sec].get(key):
                    out.append(f"{sec}.{key}: {mine[sec][key]!r} != {theirs[sec].get(key)!r}")
        return out


def _to_plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _to_plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_to_plain(v) for v in value]
    return value


def _from_dict(cls: type, data: Mapping[str, Any], prefix: str) -> Any:
    if not isinstance(data, Mapping):
        raise ConfigError(f"{prefix.rstrip('.') or 'config'} must be a mapping, got {data!r}")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ConfigError(
            f"unknown key {prefix}{unknown[0]} (allowed: {', '.join(prefix + k for k in fields)})")
    kwargs = {}
    for name, value in data.items():
        sub = _SECTIONS.get(name) if cls is Config else None
        if sub is not None:
            kwargs[name] = _from_dict(sub, value, f"{name}.")
        elif isinstance(fields[name].default, tuple) and not isinstance(value, (list, tuple)):
            # Without this a scalar reaches len() in __post_init__ and the TypeError
            # below would not name the key.
            raise ConfigError(f"{prefix}{name} = {value!r} must be a list")
        elif isinstance(value, list):
            kwargs[name] = tuple(value)
        else:
            kwargs[name] = value
    try:
        return cls(**kwargs)
    except TypeError as exc:
        raise ConfigError(f"{prefix.rstrip('.') or 'config'}: {exc}") from None


_SECTIONS = {"grid": GridConfig, "horizon": HorizonConfig, "model": ModelConfig,
             "train": TrainConfig, "samples": SampleConfig}


# ---------------------------------------------------------------------------------------
# Presets. Paper presets use the paper grid (700 x 700 x 45 at 0.2 m); they are GPU
# presets. CPU presets are chosen by measurement (BENCHMARKS.md).

PAPER_GRID = GridConfig()
CPU_GRID = GridConfig((-40.0, 40.0), (-40.0, 40.0), (-0.4, 4.4), 0.4, frame="level_base")
# cpu-2hz-1s keeps the road inside a layer: retrained with the road on a face it scored
# better on the real drive's 2 Hz keyframes but 3.4 % worse on them thinned to ~13k
# returns, which fails the real-forms gate (docs/network.md "The road on a layer's face").
CPU_GRID_ROAD_IN_LAYER = dataclasses.replace(CPU_GRID, z_range=(-0.6, 4.2))
CPU_MODEL = ModelConfig(variant="dynamic", encoder_widths=(12, 24, 48, 96, 96),
                        encoder_layers=(2, 2, 3, 3, 2), decoder_widths=(48, 24),
                        free_space_input=True, skip_kernel=1, head_kernel=1)
CPU_TRAIN = TrainConfig(batch_size=2, epochs=4, lr_decay_epochs=3, rays_per_sample=16384)


def _paper(name: str, n_in: int, n_out: int, period: float, tol: float) -> Config:
    return Config(name=name, grid=PAPER_GRID,
                  horizon=HorizonConfig(n_in, n_out, period, period, tol))


PRESETS: dict[str, Config] = {
    # nuScenes keyframes are 2 Hz: 1 s = 2 in / 2 out, 3 s = 6 in / 6 out.
    "nuscenes-1s": _paper("nuscenes-1s", 2, 2, 0.5, 0.1),
    "nuscenes-3s": _paper("nuscenes-3s", 6, 6, 0.5, 0.1),
    # KITTI and Argoverse 2 are 10 Hz: 5 in / 5 out at a step of 2 frames (1 s) or 6 (3 s).
    "kitti-1s": _paper("kitti-1s", 5, 5, 0.2, 0.03),
    "kitti-3s": _paper("kitti-3s", 5, 5, 0.6, 0.03),
    "av2-1s": _paper("av2-1s", 5, 5, 0.2, 0.03),
    "av2-3s": _paper("av2-3s", 5, 5, 0.6, 0.03),
    # CPU presets: fit the online step into the 2-core budget (see BENCHMARKS.md).
    # Measured choice: +/-40 m at 0.4 m, z from 0.4 m below the road to 4.4 m above it
    # (12 levels: the skip conv costs (T*Z)^2), in the level frame (one checkpoint for any
    # LiDAR mounting). The road lies on the face between the first two layers, not inside
    # one: a ray stops where it enters the solid layer under the road, at any grazing
    # angle, where inside a layer it stopped metres early (docs/network.md). cpu-2hz-1s
    # keeps the grid before (CPU_GRID_ROAD_IN_LAYER).
    # CPU network (bench/bench_layers.py, docs/network.md "The CPU network"): 1x1 skip
    # and head, blocks 4 and 5 of 3 and 2 layers, 3/4 of every width of the paper network
    # halved (encoder 12-24-48-96-96, decoder 48-24), and the newest sweep's free space as
    # input (model.free_space_input): 2.15 GMAC for cpu-1s instead of 6.9, more accurate
    # on both held-out sets and the real drive than the wider networks it replaced.
    # Training: 16k rays per sample, the paper's schedule (15 epochs, lr x0.1 every 5)
    # compressed to 4 epochs with the x0.1 decay after 3, to fit `make train-demo` into
    # 30 minutes on the shared 2 cores.
    "cpu-1s": Config(name="cpu-1s", grid=CPU_GRID, horizon=HorizonConfig(5, 5, 0.2, 0.2, 0.03),
                     model=CPU_MODEL, train=CPU_TRAIN),
    # 2 Hz logs (nuScenes keyframes, slow-rate LiDARs): 2 in / 2 out at 0.5 s, with the
    # nuScenes presets' 0.1 s tolerance for irregular keyframe spacing.
    "cpu-2hz-1s": Config(name="cpu-2hz-1s", grid=CPU_GRID_ROAD_IN_LAYER,
                         horizon=HorizonConfig(2, 2, 0.5, 0.5, 0.1), model=CPU_MODEL,
                         train=CPU_TRAIN),
}


def preset(name: str) -> Config:
    """Return a named preset; the error lists the known names."""
    try:
        return PRESETS[name]
    except KeyError:
        raise ConfigError(f"unknown preset {name!r} (known: {', '.join(PRESETS)})") from None


def load_config(name_or_path: str | Path) -> Config:
    """Load a preset name, or a path to a YAML file saved by Config.save_yaml."""
    if isinstance(name_or_path, str) and name_or_path in PRESETS:
        return PRESETS[name_or_path]
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return Config.load_yaml(path)
    raise ConfigError(f"unknown preset {str(name_or_path)!r} (known: {', '.join(PRESETS)}) "
                      "and no such YAML file")
