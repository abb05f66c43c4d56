"""
Ground-truth occupancy of simulated bags, as a bool voxel grid in any reference frame.

A simulated bag (``occ-forecast simulate``) stores its solid primitives as
visualization_msgs/MarkerArray in the `odom` frame: ``/ground_truth/static`` (one message:
buildings, poles, trees, parked cars and the ground slab) and ``/ground_truth/objects``
(one message per frame stamp: the moving cars and pedestrians). Markers are CUBE (oriented
box: pose = centre and orientation, scale = size) or CYLINDER (pose = centre, scale =
diameter, diameter, height; axis along the marker's z). See sim/markers.py.

`GroundTruth.occupancy(stamp_ns, T_world_ref, grid)` marks a voxel occupied when it and a
solid primitive overlap (exact: separating-axis test for boxes; for cylinders exact when
their axis is along the grid's z, else their bounding box is used). Voxels are taken
half-open, [lower, lower + size), like the voxel index floor((x - min) / size): a face
lying exactly on a voxel boundary occupies the voxel that a return on it falls into.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

import numpy as np

from ..io.bags import BagReader
from ..config import GridConfig
from ..errors import OccForecastError
from ..io.transforms import quat_to_matrix

GROUND_TRUTH_TOPIC = "/ground_truth/objects"
GROUND_TRUTH_STATIC_TOPIC = "/ground_truth/static"
CUBE, CYLINDER = 1, 3


class GroundTruthError(OccForecastError, LookupError):
    """No ground truth in a bag, or none at a requested stamp."""


class GroundTruthMissing(GroundTruthError):
    """The bag has no ground-truth topic at all (a real log, not a simulated drive)."""


@dataclass
class Solid:
    """
    A solid primitive in the world frame.

    kind (CUBE / CYLINDER), pose (4x4), size (3,), class name, id.
    """

    kind: int
    T_world_solid: np.ndarray
    size: np.ndarray
    ns: str = ""
    obj_id: int = 0


def solids_from_markers(marker_array) -> list[Solid]:
    """Solids of a MarkerArray (rosbags or rclpy objects); other marker types are ignored."""
    out = []
    for m in marker_array.markers:
        if int(m.type) not in (CUBE, CYLINDER) or int(m.action) not in (0, 1):
            continue
        T = np.eye(4)
        o, p = m.pose.orientation, m.pose.position
        T[:3, :3] = quat_to_matrix((o.x, o.y, o.z, o.w))
        T[:3, 3] = (p.x, p.y, p.z)
        out.append(Solid(int(m.type), T, np.array([m.scale.x, m.scale.y, m.scale.z], float),
                         str(m.ns), int(m.id)))
    return out


class GroundTruth:
    """Static solids plus the moving solids of every frame stamp of a simulated bag."""

    def __init__(self, static: list[Solid], frames: dict[int, list[Solid]],
                 tolerance_ns: int = 1_000_000, name: str = "ground truth"):
        self.static = static
        self.frames = dict(sorted(frames.items()))
        self._stamps = np.array(list(self.frames), dtype=np.int64)
        self.tolerance_ns = int(tolerance_ns)
        self.name = name

    @classmethod
    def from_bag(cls, path, reader: BagReader | None = None) -> "GroundTruth":
        """
        Read the ground-truth topics of a simulated bag (folder or .mcap file).

        reader: the bag's BagReader, opened already by the caller (None: one is opened).
        """
        reader = reader or BagReader(path)
        topics = reader.topics()
        if GROUND_TRUTH_TOPIC not in topics:
            raise GroundTruthMissing(f"{path}: no {GROUND_TRUTH_TOPIC} topic: not a simulated bag "
                                     f"(topics: {', '.join(sorted(topics))})")
        static: list[Solid] = []
        if GROUND_TRUTH_STATIC_TOPIC in topics:
            for _, msg in reader.messages(GROUND_TRUTH_STATIC_TOPIC):
                static.extend(solids_from_markers(msg))
        frames = {}
        for stamp, msg in reader.messages(GROUND_TRUTH_TOPIC):
            if msg.markers:
                h = msg.markers[0].header.stamp
                stamp = int(h.sec) * 1_000_000_000 + int(h.nanosec)
            frames[int(stamp)] = solids_from_markers(msg)
        return cls(static, frames, name=str(path))

    @property
    def stamps_ns(self) -> np.ndarray:
        return self._stamps

    def _nearest(self, stamp_ns: int) -> int | None:
        """Return the frame stamp nearest ``stamp_ns`` (None: no frames)."""
        if len(self._stamps) == 0:
            return None
        return int(self._stamps[int(np.argmin(np.abs(self._stamps - int(stamp_ns))))])

    def solids_at(self, stamp_ns: int) -> list[Solid]:
        """
        Return the static solids and the moving solids of the frame nearest to stamp_ns.

        The frame must lie within tolerance.
        """
        nearest = self._nearest(stamp_ns)
        if nearest is None:
            raise GroundTruthError(f"{self.name}: no ground-truth frames")
        if abs(nearest - int(stamp_ns)) > self.tolerance_ns:
            raise GroundTruthError(f"{self.name}: no ground truth within "
                                   f"{self.tolerance_ns / 1e6:g} ms of stamp "
                                   f"{int(stamp_ns)} (nearest {nearest})")
        return self.static + self.frames[nearest]

    def window(self, stamps_ns: Iterable[int]) -> "GroundTruth":
        """
        Return the static solids and the moving ones of the frames nearest ``stamps_ns``.

        What one sample's scoring reads, and all an evaluation worker is sent with the
        sample (evaluation/workers.py), so that no worker opens the bag again. A stamp
        with no frame within tolerance adds none: solids_at raises there, as on the whole.
        """
        frames: dict[int, list[Solid]] = {}
        for stamp in stamps_ns:
            nearest = self._nearest(stamp)
            if nearest is not None and abs(nearest - int(stamp)) <= self.tolerance_ns:
                frames[nearest] = self.frames[nearest]
        return GroundTruth(self.static, frames, self.tolerance_ns, self.name)

    def occupancy(self, stamp_ns: int, T_world_ref: np.ndarray, grid: GridConfig) -> np.ndarray:
        """
        Return bool [Z, Y, X]: the voxels of `grid` overlapping a solid.

        `grid` is in the reference frame T_world_ref.
        """
        return occupancy_grid(self.solids_at(stamp_ns), T_world_ref, grid)

    def future_occupancy(self, sample, grid: GridConfig) -> np.ndarray:
        """
        Return bool [T_out, Z, Y, X]: the ground truth at a Sample's future stamps.

        In the Sample's reference frame.
        """
        return np.stack([self.occupancy(int(s), sample.T_world_ref, grid)
                         for s in sample.output_stamps_ns])


def occupancy_grid(solids: Iterable[Solid], T_world_ref: np.ndarray,
                   grid: GridConfig) -> np.ndarray:
    """Rasterise solids (world frame) into the grid of the reference frame T_world_ref."""
    T_ref_world = np.linalg.inv(np.asarray(T_world_ref, dtype=np.float64))
    occ = np.zeros(grid.shape_zyx, dtype=bool)
    for solid in solids:
        T = T_ref_world @ solid.T_world_solid
        if solid.kind == CUBE:
            _rasterise_box(occ, T, solid.size / 2, grid)
        else:
            _rasterise_cylinder(occ, T, solid.size, grid)
    return occ


def _candidates(T: np.ndarray, half: np.ndarray, grid: GridConfig):
    """Voxel index ranges covering the axis-aligned bounds of an oriented box, or None."""
    R, c = T[:3, :3], T[:3, 3]
    ext = np.abs(R) @ half
    lo, hi = c - ext, c + ext
    ranges = [grid.index_span(k, lo[k], hi[k]) for k in range(3)]
    if any(a >= b for a, b in ranges):
        return None
    return ranges


def _rasterise_box(occ: np.ndarray, T: np.ndarray, half: np.ndarray, grid: GridConfig) -> None:
    """Mark voxels overlapping the oriented box (centre T[:3,3], axes T[:3,:3], half sizes)."""
    ranges = _candidates(T, half, grid)
    if ranges is None:
        return
    (x0, x1), (y0, y1), (z0, z1) = ranges
    R, c = T[:3, :3], T[:3, 3]
    xs = grid.centres(0, np.arange(x0, x1))
    ys = grid.centres(1, np.arange(y0, y1))
    zs = grid.centres(2, np.arange(z0, z1))
    hv = grid.voxel_size / 2
    eps = 1e-9  # closed overlap: touching counts (a return on a face lies in both voxels' boundary)
    if abs(R[2, 2]) > 1 - 1e-9:
        # Box axis along the grid's z: a 2D separating-axis test per column, z by interval.
        zlo, zhi = c[2] - half[2], c[2] + half[2]
        zmask = (zs + hv >= zlo - eps) & (zs - hv <= zhi + eps)
        if not zmask.any():
            return
        dx = c[0] - xs[None, :]
        dy = c[1] - ys[:, None]
        ok = np.ones((len(ys), len(xs)), bool)
        axes = [np.array([1.0, 0.0]), np.array([0.0, 1.0]), R[:2, 0], R[:2, 1]]
        for L in axes:
            r_vox = hv * (abs(L[0]) + abs(L[1]))
            r_box = half[0] * abs(R[:2, 0] @ L) + half[1] * abs(R[:2, 1] @ L)
            ok &= np.abs(dx * L[0] + dy * L[1]) <= r_vox + r_box + eps
        cols = np.where(zmask)[0] + z0
        occ[cols[:, None, None], np.arange(y0, y1)[None, :, None],
            np.arange(x0, x1)[None, None, :]] |= ok[None]
        return
    # General orientation: the 15-axis separating-axis test between the voxel cube and the box.
    # (z, y, x, 3) as x, y, z
    centres = np.stack(np.meshgrid(zs, ys, xs, indexing="ij"), axis=-1)[..., ::-1]
    d = c - centres
    ok = np.ones(centres.shape[:3], bool)
    axes = [np.eye(3)[k] for k in range(3)] + [R[:, k] for k in range(3)]
    axes += [np.cross(np.eye(3)[i], R[:, j]) for i in range(3) for j in range(3)]
    for L in axes:
        if np.linalg.norm(L) < 1e-9:
            continue
        r_vox = hv * np.abs(L).sum()
        r_box = np.sum(half * np.abs(R.T @ L))
        ok &= np.abs(d @ L) <= r_vox + r_box + eps
    occ[z0:z1, y0:y1, x0:x1] |= ok


def _rasterise_cylinder(occ: np.ndarray, T: np.ndarray, size: np.ndarray, grid: GridConfig) -> None:
    """Mark voxels overlapping a cylinder (axis = T's z, diameter size[0], height size[2])."""
    R, c = T[:3, :3], T[:3, 3]
    radius, half_h = size[0] / 2, size[2] / 2
    if abs(R[2, 2]) < 1 - 1e-9:
        _rasterise_box(occ, T, np.array([radius, radius, half_h]), grid)  # tilted: bounding box
        return
    ranges = _candidates(T, np.array([radius, radius, half_h]), grid)
    if ranges is None:
        return
    (x0, x1), (y0, y1), (z0, z1) = ranges
    v = grid.voxel_size
    xl = grid.lower_faces(0, np.arange(x0, x1))
    yl = grid.lower_faces(1, np.arange(y0, y1))
    zl = grid.lower_faces(2, np.arange(z0, z1))
    eps = 1e-9
    zmask = (zl + v >= c[2] - half_h - eps) & (zl <= c[2] + half_h + eps)
    # Distance from the axis to the nearest point of each voxel column's square.
    gx = np.maximum(np.maximum(xl - c[0], 0.0), c[0] - (xl + v))
    gy = np.maximum(np.maximum(yl - c[1], 0.0), c[1] - (yl + v))
    ok = gx[None, :] ** 2 + gy[:, None] ** 2 <= radius ** 2 + eps
    cols = np.where(zmask)[0] + z0
    occ[cols[:, None, None], np.arange(y0, y1)[None, :, None],
        np.arange(x0, x1)[None, None, :]] |= ok[None]


def ground_truth_of(bag: Path, reader: BagReader | None = None):
    """Return the GroundTruth of a simulated bag, or None when the bag has none (real logs)."""
    try:
        return GroundTruth.from_bag(bag, reader)
    except GroundTruthMissing:
        return None
