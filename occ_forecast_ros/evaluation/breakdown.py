"""
Where the errors are: every method's near-field L1 per query ray, binned side by side.

``occ-forecast evaluate --breakdown`` (evaluate.py) feeds one :class:`Breakdown` per run
with every sample's query rays and each method's depth along them. A ray's error is the
paper protocol's (``metrics.paper_ray_errors``: OQ and OP clamped with the authors' 2 cm
box tolerance, |P'Q'|); a ray the clamp drops adds 0 but stays in its frame's divisor, a
ray without a prediction is left out, as in the paper protocol.

Bin means weigh each ray by 1 / (the number of its frame's rays the method is scored
on), so that the "all rays" row is the paper's mean L1 over frames (``metrics.md``'s
``mean`` row), up to the subsample: at most ``MAX_RAYS_PER_FRAME`` evenly spaced rays
of every future frame are classified (deterministic; a 120k-point sweep is thinned).
Per bin: ray count, share of the rays, each method's mean L1 and its share of that
method's total error (sum over the bins: 100 %).

The groupings (each one partitions the rays):

* ``range``: |OQ| of the real return, and "outside the volume" when the return is not
  at least ``metrics.NEAR_FIELD_MARGIN_M`` inside every face (the near-field test);
* ``surface``: what the ray hits, **approximated** from the real return Q's height h
  above the road and the future frame's real returns around it: road (h < 0.3 m);
  too few neighbours (fewer than 5 returns within 0.5 m); vehicle-like (h < 2 m and no
  return above 2.5 m within 0.5 m in x, y: a low, compact object); wall-like (the
  neighbours are planar, rms thickness <= 5 cm over a width >= 10 cm, with a normal
  within about 17 degrees of horizontal); vegetation / clutter (the rest). In the level_base
  frame of the CPU presets h is z; in other frames h is z above the 10th percentile
  of the sample's input z (an approximate road);
* ``geometry``: grazing road rays (road hits whose ray meets the road at less than
  ``GRAZING_DEG``; the road taken as z = const), rays through a gap (Q lies more than
  ``GAP_M`` behind the nearest past return in nearly the same direction, i.e. the ray
  passes a place the past scans saw occupied), both, or neither;
* ``behind``: how far Q lies behind the nearest past return in nearly the same
  direction: among the ``PAST_NEIGHBOURS`` past returns (all input sweeps) nearest in
  angle seen from the ray's origin and within ``PAST_CONE_DEG``, the smallest range;
  "none" when no past return lies in that cone. On a grazing road a small change of
  angle is a large change of range, so road rays land in the far bins more easily;
* ``escaped_<method>``: the method's predicted point on the volume's boundary or beyond
  (``metrics.escaped_rays``), inside, or no prediction.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from scipy.spatial import cKDTree

from .accumulator import json_safe
from .metrics import (NEAR_FIELD_MARGIN_M, MIN_RAY_LENGTH_M, clamp_rays, escaped_rays,
                      inside_volume, paper_ray_errors, volume_bounds)
from .plots import plot_ray_errors_bev, plot_scanline
from ..core.rays import points_along_rays, unit_rows

__all__ = ["Breakdown", "RayTable", "GROUPINGS", "MAX_RAYS_PER_FRAME", "GRAZING_DEG",
           "GAP_M", "PAST_CONE_DEG", "PAST_NEIGHBOURS", "format_breakdown", "plot_breakdown",
           "scanline_rows"]

#: Rays classified per future frame (evenly spaced over the frame's rays).
MAX_RAYS_PER_FRAME = 10000
#: Real returns below this height above the road are road hits.
ROAD_M = 0.3
#: Vehicle-like: a return below this height whose column has nothing above COMPACT_TOP_M.
LOW_M = 2.0
COMPACT_TOP_M = 2.5
#: Neighbours of a real return in its own frame: at most NEIGHBOURS within NEIGHBOUR_M.
NEIGHBOURS = 16
COLUMN_NEIGHBOURS = 48
NEIGHBOUR_M = 0.5
MIN_NEIGHBOURS = 5
#: Planar: rms thickness at most PLANAR_THICKNESS_M, second spread at least PLANAR_WIDTH_M,
#: vertical: the normal's |z| below VERTICAL_NZ.
PLANAR_THICKNESS_M = 0.05
PLANAR_WIDTH_M = 0.1
VERTICAL_NZ = 0.3
#: A road ray meeting the road at less than this angle is grazing.
GRAZING_DEG = 5.0
#: A ray passes through a gap when its real end lies this far behind the nearest past return.
GAP_M = 1.0
#: The nearest past return in nearly the same direction: among this many nearest in angle,
#: within this cone (half-angle).
PAST_NEIGHBOURS = 8
PAST_CONE_DEG = 1.0

RANGE_EDGES_M = (10.0, 20.0, 40.0)
BEHIND_EDGES_M = (0.5, 2.0, 5.0)

#: Groupings common to every method: name -> (title, bin labels).
GROUPINGS: dict[str, tuple[str, tuple[str, ...]]] = {
    "range": ("range of the real return", (
        "0-10 m", "10-20 m", "20-40 m", "> 40 m (inside)", "outside the volume")),
    "surface": ("what the ray hits (approximate)", (
        "road (< 0.3 m)", "too few neighbours", "vehicle-like (0.3-2 m, compact)",
        "wall-like (vertical planar)", "vegetation / clutter")),
    "geometry": ("grazing road rays and rays through gaps", (
        f"grazing road (< {GRAZING_DEG:g} deg)", f"through a gap (> {GAP_M:g} m behind)",
        "grazing road and through a gap", "neither")),
    "behind": ("real end behind the nearest past return in the same direction", (
        "< 0.5 m (or in front)", "0.5-2 m", "2-5 m", "> 5 m",
        f"no past return within {PAST_CONE_DEG:g} deg")),
}
ESCAPED_BINS = ("escaped", "inside the volume", "no prediction")


@dataclass
class RayTable:
    """
    The classified rays of one sample (the subsample), per ray.

    ``index``: the rays' rows in the sample's query rays; ``bins``: {grouping: bin index
    into its labels}; ``l1``: {method: paper per-ray error, 0 where the clamp drops the
    ray, NaN where not counted}; ``depth``: {method: depth along the ray};
    ``weight``: {method: 1 / the frame's counted rays (0 where not counted)}.
    """

    index: np.ndarray
    t_index: np.ndarray
    origins: np.ndarray
    ends: np.ndarray
    range_m: np.ndarray
    height_m: np.ndarray
    behind_m: np.ndarray
    bins: dict[str, np.ndarray] = field(default_factory=dict)
    l1: dict[str, np.ndarray] = field(default_factory=dict)
    depth: dict[str, np.ndarray] = field(default_factory=dict)
    weight: dict[str, np.ndarray] = field(default_factory=dict)


def subsample(t_index: np.ndarray, max_per_frame: int) -> np.ndarray:
    """Return the rows kept: at most ``max_per_frame`` evenly spaced rays of every frame."""
    keep = []
    for k in np.unique(t_index):
        rows = np.flatnonzero(t_index == k)
        if max_per_frame and len(rows) > max_per_frame:
            rows = rows[np.linspace(0, len(rows) - 1, max_per_frame).round().astype(np.int64)]
        keep.append(rows)
    return np.concatenate(keep) if keep else np.zeros(0, np.int64)


def _bin(values: np.ndarray, edges: Sequence[float]) -> np.ndarray:
    """Bin index of each value: below edges[0] -> 0, ..., at or above edges[-1] -> len(edges)."""
    return np.searchsorted(np.asarray(edges, np.float64), values, side="right")


def surface_classes(ends: np.ndarray, height: np.ndarray, frame_points: np.ndarray,
                    frame_height: np.ndarray) -> np.ndarray:
    """
    Return the ``surface`` bin of each real return (GROUPINGS["surface"] order).

    ``ends`` (n, 3) real returns with their heights above the road; ``frame_points``
    (N, 3) every real return of the same future frame, with ``frame_height``.
    """
    out = np.full(len(ends), 4, np.int64)  # vegetation / clutter unless shown otherwise
    if len(ends) == 0:
        return out
    k = min(NEIGHBOURS, len(frame_points))
    dist, idx = cKDTree(frame_points).query(ends, k=k, distance_upper_bound=NEIGHBOUR_M)
    dist, idx = dist.reshape(len(ends), k), idx.reshape(len(ends), k)
    ok = np.isfinite(dist)
    n = ok.sum(axis=1)
    pts = np.where(ok[..., None], frame_points[np.minimum(idx, len(frame_points) - 1)], 0.0)
    mean = pts.sum(axis=1) / np.maximum(n, 1)[:, None]
    centred = np.where(ok[..., None], pts - mean[:, None], 0.0)
    cov = np.einsum("nki,nkj->nij", centred, centred) / np.maximum(n, 1)[:, None, None]
    eigval, eigvec = np.linalg.eigh(cov)  # ascending
    thickness = np.sqrt(np.clip(eigval[:, 0], 0.0, None))
    width = np.sqrt(np.clip(eigval[:, 1], 0.0, None))
    vertical = np.abs(eigvec[:, 2, 0]) < VERTICAL_NZ
    planar = (thickness <= PLANAR_THICKNESS_M) & (width >= PLANAR_WIDTH_M) & vertical
    kc = min(COLUMN_NEIGHBOURS, len(frame_points))
    cdist, cidx = cKDTree(frame_points[:, :2]).query(ends[:, :2], k=kc,
                                                     distance_upper_bound=NEIGHBOUR_M)
    cdist, cidx = cdist.reshape(len(ends), kc), cidx.reshape(len(ends), kc)
    top = np.where(np.isfinite(cdist), frame_height[np.minimum(cidx, len(frame_points) - 1)],
                   -np.inf).max(axis=1)
    top = np.maximum(top, height)
    out[planar] = 3
    out[(height < LOW_M) & (top < COMPACT_TOP_M)] = 2
    out[n < MIN_NEIGHBOURS] = 1
    out[height < ROAD_M] = 0
    return out


def behind_nearest_past(origin: np.ndarray, ends: np.ndarray, past: np.ndarray,
                        tree: cKDTree | None = None) -> np.ndarray:
    """
    Return |OQ| minus the range of the nearest past return in nearly the same direction.

    From ``origin``: among the ``PAST_NEIGHBOURS`` past returns nearest in angle to each
    ray towards ``ends`` and within ``PAST_CONE_DEG``, the smallest range. NaN where no
    past return lies in the cone. ``tree``: the k-d tree of the past returns' unit
    directions from ``origin`` (built here when None).
    """
    origin = np.asarray(origin, np.float64).reshape(3)
    past_dir, past_range = unit_rows(np.asarray(past, np.float64).reshape(-1, 3) - origin)
    keep = past_range > MIN_RAY_LENGTH_M
    past_dir, past_range = past_dir[keep], past_range[keep]
    out = np.full(len(ends), np.nan)
    q_dir, q_range = unit_rows(np.asarray(ends, np.float64).reshape(-1, 3) - origin)
    ok = q_range > 0
    if not len(past_range) or not ok.any():
        return out
    tree = tree if tree is not None else cKDTree(past_dir)
    k = min(PAST_NEIGHBOURS, len(past_range))
    chord = 2.0 * math.sin(math.radians(PAST_CONE_DEG) / 2.0)
    dist, idx = tree.query(q_dir[ok], k=k, distance_upper_bound=chord)
    dist, idx = dist.reshape(-1, k), idx.reshape(-1, k)
    ranges = np.where(np.isfinite(dist), past_range[np.minimum(idx, len(past_range) - 1)],
                      np.inf)
    nearest = ranges.min(axis=1)
    out[ok] = np.where(np.isfinite(nearest), q_range[ok] - nearest, np.nan)
    return out


class Breakdown:
    """
    Per-ray errors of every method, binned by range, surface, geometry and occlusion.

    ``grid`` is the evaluation volume: a GridConfig (its ``frame`` says whether z is the
    height above the road) or a (lower, upper) pair (heights then approximate); the
    method names come in the order the tables show them; ``max_rays_per_frame`` rays
    are classified per future frame (0: all).
    """

    def __init__(self, grid: Any, methods: Sequence[str],
                 max_rays_per_frame: int = MAX_RAYS_PER_FRAME):
        self.grid = grid
        self.lower, self.upper = volume_bounds(grid)
        self.methods = list(methods)
        self.max_rays_per_frame = int(max_rays_per_frame)
        self.level_base = getattr(grid, "frame", None) == "level_base"
        self.groupings = dict(GROUPINGS)
        for m in self.methods:
            self.groupings[f"escaped_{m}"] = (f"escaped rays of {m}", ESCAPED_BINS)
        # Per grouping: counts (bins,), weights and weighted error sums (methods, bins).
        self._count = {g: np.zeros(len(b), np.int64) for g, (_, b) in self.groupings.items()}
        self._w = {g: np.zeros((len(self.methods), len(b))) for g, (_, b)
                   in self.groupings.items()}
        self._e = {g: np.zeros((len(self.methods), len(b))) for g, (_, b)
                   in self.groupings.items()}
        self.samples = 0
        self.rays_seen = 0

    @property
    def height_reference(self) -> str:
        """Say how a return's height above the road is taken."""
        if self.level_base:
            return "z of the level_base frame (height above the road)"
        return "approximate: z above the 10th percentile of the sample's input z"

    def add_sample(self, sample: Any, depths: Mapping[str, np.ndarray]) -> RayTable:
        """Add one Sample's query rays with each method's depths; see :meth:`add`."""
        origins, ends, t_index = sample.output_rays()
        return self.add(origins, ends, t_index, depths, sample.input_points)

    def add(self, origins: np.ndarray, ends: np.ndarray, t_index: np.ndarray,
            depths: Mapping[str, np.ndarray], input_points: np.ndarray) -> RayTable:
        """
        Add one sample: its query rays, every method's depth along them, its past returns.

        Parameters
        ----------
        origins, ends
            (K, 3) the query rays O -> Q (real returns), reference frame.
        t_index
            (K,) future step of each ray.
        depths
            {method: (K,) depth along each ray, NaN for none}, every method of the
            constructor.
        input_points
            (M, 3+) the sample's past returns (all input sweeps), reference frame.

        Returns
        -------
        The sample's classified rays (:class:`RayTable`), for the pictures.

        """
        origins = np.asarray(origins, np.float64).reshape(-1, 3)
        ends = np.asarray(ends, np.float64).reshape(-1, 3)
        t_index = np.asarray(t_index).reshape(-1).astype(np.int64)
        past = np.asarray(input_points, np.float64).reshape(len(input_points), -1)[:, :3]
        missing = [m for m in self.methods if m not in depths]
        if missing:
            raise ValueError(f"no depths for method(s) {', '.join(missing)}")
        rows = subsample(t_index, self.max_rays_per_frame)
        o, q, t = origins[rows], ends[rows], t_index[rows]
        ground = 0.0 if self.level_base or not len(past) else float(
            np.percentile(past[:, 2], 10))
        height = q[:, 2] - ground
        direction, rng = unit_rows(q - o)
        table = RayTable(rows, t, o, q, rng, height, np.full(len(rows), np.nan))
        surface = np.zeros(len(rows), np.int64)
        for k in np.unique(t):
            sel = t == k
            frame = ends[t_index == k]
            surface[sel] = surface_classes(q[sel], height[sel], frame, frame[:, 2] - ground)
            table.behind_m[sel] = behind_nearest_past(o[sel][0], q[sel], past)
        outside = ~inside_volume(q, self.grid, NEAR_FIELD_MARGIN_M)
        table.bins["range"] = np.where(outside, 4, _bin(rng, RANGE_EDGES_M))
        table.bins["surface"] = surface
        grazing = (surface == 0) & (np.degrees(np.arcsin(np.clip(
            np.abs(direction[:, 2]), 0.0, 1.0))) < GRAZING_DEG)
        behind = table.behind_m
        gap = np.nan_to_num(behind, nan=-np.inf) > GAP_M
        table.bins["geometry"] = np.select([grazing & gap, grazing, gap], [2, 0, 1], 3)
        table.bins["behind"] = np.where(np.isnan(behind), 4,
                                        _bin(np.nan_to_num(behind), BEHIND_EDGES_M))
        query_valid = clamp_rays(o, q, self.lower, self.upper)[2]
        for m in self.methods:
            depth = np.asarray(depths[m], np.float64).reshape(-1)
            if len(depth) != len(origins):
                raise ValueError(f"{m}: {len(depth)} depths for {len(origins)} rays")
            pred = points_along_rays(o, q, depth[rows])
            l1, _, counted, scored = paper_ray_errors(o, q, pred, self.grid)
            l1 = np.where(scored, l1, np.where(counted, 0.0, np.nan))
            weight = np.zeros(len(rows))
            for k in np.unique(t):
                sel = (t == k) & counted
                if sel.any():
                    weight[sel] = 1.0 / sel.sum()
            has_pred = np.isfinite(pred).all(axis=1)
            escaped = escaped_rays(pred, self.grid) & query_valid
            table.bins[f"escaped_{m}"] = np.where(~has_pred, 2, np.where(escaped, 0, 1))
            table.l1[m], table.weight[m], table.depth[m] = l1, weight, depth[rows]
        for g, b in table.bins.items():
            n_bins = len(self.groupings[g][1])
            self._count[g] += np.bincount(b, minlength=n_bins)
            for i, m in enumerate(self.methods):
                w = table.weight[m]
                self._w[g][i] += np.bincount(b, weights=w, minlength=n_bins)
                self._e[g][i] += np.bincount(b, weights=w * np.nan_to_num(table.l1[m]),
                                             minlength=n_bins)
        self.samples += 1
        self.rays_seen += len(origins)
        return table

    def merge(self, other: Breakdown) -> None:
        """Add the bins of ``other`` (the same methods and groupings) to these."""
        if other.methods != self.methods or other.groupings.keys() != self.groupings.keys():
            raise ValueError(f"cannot merge the breakdown of methods {other.methods} into "
                             f"that of {self.methods}")
        for g in self.groupings:
            self._count[g] += other._count[g]
            self._w[g] += other._w[g]
            self._e[g] += other._e[g]
        self.samples += other.samples
        self.rays_seen += other.rays_seen

    def summary(self) -> dict[str, Any]:
        """
        Return the tables as a dict (the breakdown.json content).

        {"samples", "rays", "rays_seen", "max_rays_per_frame", "height_reference",
        "l1": {method: mean over all rays}, "groupings": {name: {"title", "bins": [{"bin",
        "rays", "share", "l1": {method}, "error_share": {method}}]}}}; NaN where a bin
        has no scored ray.
        """
        first = next(iter(self._count.values()))
        total = int(first.sum())
        any_g = next(iter(self.groupings))
        w_all, e_all = self._w[any_g].sum(axis=1), self._e[any_g].sum(axis=1)
        out: dict[str, Any] = {
            "samples": self.samples, "rays": total, "rays_seen": self.rays_seen,
            "max_rays_per_frame": self.max_rays_per_frame,
            "height_reference": self.height_reference,
            "l1": {m: _ratio(e_all[i], w_all[i]) for i, m in enumerate(self.methods)},
            "groupings": {}}
        for g, (title, labels) in self.groupings.items():
            bins = []
            for j, label in enumerate(labels):
                n = int(self._count[g][j])
                bins.append({
                    "bin": label, "rays": n, "share": _ratio(n, total),
                    "l1": {m: _ratio(self._e[g][i, j], self._w[g][i, j])
                           for i, m in enumerate(self.methods)},
                    "error_share": {m: _ratio(self._e[g][i, j], e_all[i])
                                    for i, m in enumerate(self.methods)}})
            out["groupings"][g] = {"title": title, "bins": bins}
        return out

    def write(self, out_dir: str | Path, labels: Mapping[str, str] | None = None
              ) -> dict[str, Any]:
        """Write breakdown.json and breakdown.md into ``out_dir``; return the summary."""
        out_dir = Path(out_dir)
        summary = self.summary()
        (out_dir / "breakdown.json").write_text(json.dumps(json_safe(summary), indent=1))
        (out_dir / "breakdown.md").write_text(format_breakdown(summary, labels))
        return summary


def scanline_rows(origins: np.ndarray, ends: np.ndarray, half_width_deg: float = 0.08
                  ) -> tuple[np.ndarray, float]:
    """
    Return (rows, elevation in degrees) of one scan line among rays of one frame.

    The elevations within 3 degrees of horizontal are binned at 0.1 degree; of the bins
    holding at least half as many rays as the fullest one (a beam of the LiDAR), the one
    nearest horizontal is taken, with the rays within ``half_width_deg`` of its mean.
    """
    d, _ = unit_rows(np.asarray(ends, np.float64) - np.asarray(origins, np.float64))
    elev = np.degrees(np.arcsin(np.clip(d[:, 2], -1.0, 1.0)))
    near = np.abs(np.nan_to_num(elev, nan=90.0)) < 3.0
    if not near.any():
        near = np.isfinite(elev)
        if not near.any():
            return np.zeros(0, np.int64), math.nan
    edges = np.arange(-3.0, 3.05, 0.1)
    counts, _ = np.histogram(elev[near], bins=edges)
    if counts.max() == 0:  # every ray is steeper than 3 degrees: the least steep ones
        centre = float(elev[near][np.argmin(np.abs(elev[near]))])
    else:
        centres = 0.5 * (edges[:-1] + edges[1:])
        full = np.flatnonzero(counts >= 0.5 * counts.max())
        j = full[np.argmin(np.abs(centres[full]))]
        in_bin = near & (elev >= edges[j]) & (elev < edges[j + 1])
        centre = float(elev[in_bin].mean())
    rows = np.flatnonzero(np.abs(elev - centre) <= half_width_deg)
    return rows, centre


def plot_breakdown(table: RayTable, sample: Any, depths: Mapping[str, np.ndarray], grid: Any,
                   out_dir: str | Path, i: int, labels: Mapping[str, str] | None = None
                   ) -> list[Path]:
    """
    Write breakdown_bev_<i>.png and breakdown_scanline_<i>.png for one sample.

    The BEV shows the per-ray error (the subsample's) of the model and the paper's ray
    tracing (or the first two methods there are) at the rays' real end points; the scan
    line shows their depths and the real one along the scan line of the first future
    frame nearest horizontal (every ray of it, not the subsample).
    """
    labels = dict(labels or {})
    out_dir = Path(out_dir)
    shown = [m for m in ("model", "ray_tracing") if m in table.l1]
    shown += [m for m in table.l1 if m not in shown][:max(0, 2 - len(shown))]
    t0 = f"t0 = {sample.stamp_ns * 1e-9:.2f} s"
    bev = plot_ray_errors_bev(
        table.ends, {labels.get(m, m): table.l1[m] for m in shown}, sample.output_origins,
        grid, out_dir / f"breakdown_bev_{i}.png",
        title=f"near-field L1 per ray (paper protocol) at the real end point, {t0}")
    origins, ends, t_index = sample.output_rays()
    first = np.flatnonzero(t_index == t_index.min()) if len(t_index) else np.zeros(0, np.int64)
    rows, elevation = scanline_rows(origins[first], ends[first])
    rows = first[rows]
    o, q = np.asarray(origins[rows], np.float64), np.asarray(ends[rows], np.float64)
    d, real = unit_rows(q - o)
    lower, upper = volume_bounds(grid)
    _, exit_point, ok = clamp_rays(o, o + 500.0 * d, lower, upper)
    exit_m = np.where(ok, np.linalg.norm(exit_point - o, axis=1), np.nan)
    azimuth = np.degrees(np.arctan2(d[:, 1], d[:, 0]))
    step = int(t_index.min()) if len(t_index) else 0
    line = plot_scanline(
        azimuth, real, {labels.get(m, m): np.asarray(depths[m])[rows] for m in shown},
        out_dir / f"breakdown_scanline_{i}.png", exit_m=exit_m,
        title=f"one scan line of future step {step} (elevation {elevation:.2f} deg, "
              f"{len(rows)} rays): depth against azimuth, {t0}")
    return [bev, line]


def format_breakdown(summary: Mapping[str, Any], labels: Mapping[str, str] | None = None,
                     digits: int = 2) -> str:
    """Return the breakdown as Markdown: one table per grouping, methods side by side."""
    labels = dict(labels or {})
    methods = list(summary["l1"])
    names = [labels.get(m, m) for m in methods]
    every = ", ".join(f"{n} {_num(summary['l1'][m], digits)} m" for m, n in zip(methods, names))
    lines = ["# Near-field L1 per ray, where the errors are\n",
             f"{summary['samples']} samples, {summary['rays']} rays classified of "
             f"{summary['rays_seen']} (at most {summary['max_rays_per_frame']} per future "
             f"frame, evenly spaced); paper protocol per-ray errors, each ray weighed by "
             f"1 / its frame's ray count. Height above the road: "
             f"{summary['height_reference']}. All rays: {every}.\n"]
    for g, grouping in summary["groupings"].items():
        title = grouping["title"]
        if g.startswith("escaped_"):
            m = g[len("escaped_"):]
            title = f"escaped rays of {labels.get(m, m)}"
        header = (["bin", "rays", "share"] + [f"L1 (m) {n}" for n in names]
                  + [f"error share {n}" for n in names])
        lines += [f"## {title}\n", "| " + " | ".join(header) + " |",
                  "|" + "|".join(["---"] + ["---:"] * (len(header) - 1)) + "|"]
        for b in grouping["bins"]:
            if not b["rays"]:
                continue
            cells = ([b["bin"], str(b["rays"]), _pct(b["share"])]
                     + [_num(b["l1"][m], digits) for m in methods]
                     + [_pct(b["error_share"][m]) for m in methods])
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def _num(value: float | None, digits: int) -> str:
    return "n/a" if value is None or math.isnan(value) else f"{value:.{digits}f}"


def _pct(value: float | None) -> str:
    return "n/a" if value is None or math.isnan(value) else f"{100.0 * value:.1f} %"


def _ratio(num: float, den: float) -> float:
    return float(num / den) if den > 0 else math.nan
