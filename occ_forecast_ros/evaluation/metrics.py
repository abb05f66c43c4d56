"""
Point-cloud forecasting metrics of Khurana et al. (CVPR 2023, section 4), two protocols.

For each query ray OQ (O = the sensor origin at the future time, Q = the real return)
a method gives a depth lambda_hat along the ray, i.e. a predicted point
P = O + lambda_hat * d with d = (Q - O) / |OQ|.

* Ray clamping (:func:`clamp_rays`): a segment is clipped to the evaluation volume (the
  grid box): the origin moves towards the end point until it touches the volume, then
  the end point moves towards the origin, never passing it. A point inside the volume
  already touches it (the box is closed). A segment that never touches the volume is
  **invalid**.
* Near-field L1: |P'Q'| with OQ and OP each clamped; AbsRel: |P'Q'| over a range.
* Chamfer distance in m^2 (:func:`chamfer_distance`):
  d = 1/(2N) sum_x min ||x - x_hat||^2 + 1/(2M) sum_x_hat min ||x - x_hat||^2;
  the near-field variant (:func:`chamfer_near_field`) keeps only the points at least
  ``NEAR_FIELD_MARGIN_M`` inside the volume, on both sides, with the same test.
* Escaped rays: a prediction whose point P lies on the volume's boundary or beyond it
  (within ``NEAR_FIELD_MARGIN_M`` of a face, or outside) claims no surface inside the
  volume; a renderer puts the escape probability at the grid exit, so a ray that meets
  no density ends exactly on a face. Their share is reported per method and horizon,
  and their points are not part of the near-field Chamfer distance.

The two protocols (``PROTOCOLS``) differ only in how rays are averaged:

``paper`` (the authors' ``utils/evaluation.py`` ``compute_ray_errors`` and ``clamp`` as
written, with ``test.py`` / ``raytracing_baseline.py`` averaging):
  * a *frame* is one future step of one sample; its rays are the real returns with
    |OQ| > ``MIN_RAY_LENGTH_M`` (1 cm);
  * clamping uses the authors' box test with a ``PAPER_BOX_TOLERANCE_M`` (0.02 m)
    tolerance: a point within 2 cm outside a face is left where it is;
  * per frame, L1 = (sum over the rays scored of |P'Q'|) / (number of rays of the
    frame): rays that the clamp drops (the segment misses the volume) or whose clamped
    length |O'Q'| is at most 1 cm add nothing to the sum but stay in the divisor;
  * AbsRel divides each |P'Q'| by the clamped length |O'Q'|;
  * every metric is averaged over frames; the ``mean`` row is the mean over all frames
    of all future steps, which is what the paper reports as "1 s" or "3 s".

``pooled`` (this package's earlier definition): L1 and AbsRel are pooled over the valid
rays of each step (every ray weighs the same, whatever its frame), AbsRel divides by
the unclamped |OQ|, the box has no tolerance, and ``mean`` is the mean of the step rows.

Where both protocols differ from the authors' code, on purpose:
  * the authors match predicted to real rays by nearest angle before clamping; here a
    prediction belongs to its query ray (for depths along the query rays the match is
    the identity up to ties);
  * a ray without a prediction (NaN depth, e.g. a surface fit with no support) is left
    out of its frame (sum and divisor) and counted as ``rays_no_prediction``; the
    authors' methods always predict every ray;
  * the authors' near-field Chamfer counts a frame with an empty near-field cloud as 0;
    here it is NaN, left out of the mean and counted (``samples_no_chamfer_near_field``).
"""
from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np
from numba import njit
from pykdtree.kdtree import KDTree

from ..core.rays import as_points, finite_rows, frame_rows, row_norms, rows_all

__all__ = [
    "volume_bounds", "inside_volume", "clamp_rays", "near_field_errors",
    "paper_clamp", "paper_ray_errors", "escaped_rays", "chamfer_distance",
    "chamfer_near_field", "real_rays", "frame_chamfer", "METRIC_NAMES",
    "PROTOCOLS", "NEAR_FIELD_MARGIN_M", "PAPER_BOX_TOLERANCE_M", "MIN_RAY_LENGTH_M",
]

#: The averaging protocols of ``MetricAccumulator`` (see the module docstring).
PROTOCOLS = ("paper", "pooled")
#: The authors' inside-the-volume test is widened by 2 cm (utils/evaluation.py).
PAPER_BOX_TOLERANCE_M = 0.02
#: The authors score real returns and clamped rays longer than 1 cm only.
MIN_RAY_LENGTH_M = 0.01
#: A point counts as inside the volume for the near-field Chamfer distance, and a
#: prediction as not escaped, when it is at least this far inside every face. Points on
#: a face (escaped rays) then never count, whatever the rounding of their coordinates
#: (float32 rounding at 70 m is about 4 um).
NEAR_FIELD_MARGIN_M = 1e-3

#: The four headline metrics, in the paper's column order.
METRIC_NAMES = ("l1", "absrel", "chamfer_near_field", "chamfer")


def volume_bounds(grid: Any) -> tuple[np.ndarray, np.ndarray]:
    """
    (lower (3,), upper (3,)) float64 of the evaluation volume, x, y, z in metres.

    ``grid`` is a :class:`~occ_forecast_ros.config.GridConfig` (anything with ``lower``
    and ``upper``) or a pair ``(lower, upper)``.
    """
    if hasattr(grid, "lower") and hasattr(grid, "upper"):
        lower, upper = grid.lower, grid.upper
    else:
        try:
            lower, upper = grid
        except (TypeError, ValueError):
            raise TypeError(f"volume must be a GridConfig or a (lower, upper) pair, "
                            f"got {grid!r}") from None
    lower = np.asarray(lower, dtype=np.float64).reshape(3)
    upper = np.asarray(upper, dtype=np.float64).reshape(3)
    if np.any(upper < lower):
        raise ValueError(f"volume upper corner {upper.tolist()} is below lower corner "
                         f"{lower.tolist()}")
    return lower, upper


def inside_volume(points: np.ndarray, grid: Any, margin: float = 0.0) -> np.ndarray:
    """
    Bool (N,): points inside the closed box of the volume (on a face counts as inside).

    ``margin`` > 0 shrinks the box by that many metres on every side, < 0 widens it.
    """
    lower, upper = volume_bounds(grid)
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    lo, hi = lower + margin, upper - margin
    inside = np.ones(len(p), dtype=bool)
    for axis in range(3):  # column by column: rows_all's reason
        inside &= (p[:, axis] >= lo[axis]) & (p[:, axis] <= hi[axis])
    return inside


def escaped_rays(pred_ends: np.ndarray, grid: Any) -> np.ndarray:
    """Bool (N,): finite predictions on the volume's boundary or beyond it (escaped)."""
    p = np.asarray(pred_ends, dtype=np.float64).reshape(-1, 3)
    return finite_rows(p) & ~inside_volume(p, grid, NEAR_FIELD_MARGIN_M)


def clamp_rays(origins: np.ndarray, ends: np.ndarray, lower: np.ndarray, upper: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Clip segments origin -> end to the closed box [lower, upper] (paper section 4).

    The origin moves towards the end point until it touches the box, then the end point
    moves towards the origin until it touches the box, never passing the (moved) origin.
    Points inside the box, or on its faces, edges and corners, already touch it.

    Slab method (a compiled loop, :func:`_clamp_kernel`): with the segment
    x(t) = o + t (e - o), t in [0, 1], each axis keeps the t interval where
    lower <= x <= upper (an axis the segment is parallel to keeps all t when o lies
    within that slab, none otherwise); the segment touches the box on [t_near, t_far] =
    intersection of the axes' intervals and [0, 1].

    Parameters
    ----------
    origins, ends
        (N, 3) segment end points, metres.
    lower, upper
        (3,) box corners.

    Returns
    -------
    (origins' (N,3), ends' (N,3), valid (N,) bool), float64. A segment that does not
    touch the box (including a zero-length one outside it) is invalid; its clamped
    points are NaN so they cannot be used by accident.

    """
    o = as_points("origins", origins)
    e = as_points("ends", ends)
    if o.shape != e.shape:
        raise ValueError(f"origins {o.shape} and ends {e.shape} must have the same shape")
    lower = np.asarray(lower, dtype=np.float64).reshape(3)
    upper = np.asarray(upper, dtype=np.float64).reshape(3)
    return _clamp(o, e, lower, upper, tolerance=None)


def _clamp(o: np.ndarray, e: np.ndarray, lower: np.ndarray, upper: np.ndarray,
           tolerance: float | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Run :func:`_clamp_kernel` on float64 (N, 3) segments; ``tolerance`` as paper_clamp's.

    ``None`` is clamp_rays (no tolerance). The kernel needs C-contiguous rows.
    """
    o = np.ascontiguousarray(o)
    e = np.ascontiguousarray(e)
    o_c = np.empty_like(o)
    e_c = np.empty_like(e)
    valid = np.empty(len(o), dtype=np.bool_)
    use_tol = tolerance is not None
    # The widened box exactly as inside_volume(p, box, -tolerance) forms it.
    margin = -tolerance if use_tol else 0.0
    _clamp_kernel(o, e, lower, upper, lower + margin, upper - margin, use_tol, o_c, e_c, valid)
    return o_c, e_c, valid


# The slab method of clamp_rays, one segment at a time. It forms the same float64
# operations as the former array version (t = (bound - o) / d, o + t * d, the clip to the
# box; no fast-math, so no fused multiply-add), hence bit-identical points, without the
# dozen (N, 3) temporaries that made it cost 0.3 s per 600k rays. With ``use_tol`` it is
# paper_clamp: a point inside the widened box [near_lo, near_hi] stays where it is.
@njit(cache=True)
def _clamp_kernel(o, e, lower, upper, near_lo, near_hi, use_tol, o_c, e_c, valid):
    for i in range(o.shape[0]):
        finite = True
        t_near = 0.0
        t_far = 1.0
        for j in range(3):
            oj = o[i, j]
            ej = e[i, j]
            if not (np.isfinite(oj) and np.isfinite(ej)):
                finite = False
                continue
            d = ej - oj
            if d == 0.0:  # parallel to the slab: all t inside it, none outside
                if oj < lower[j] or oj > upper[j]:
                    t_near = np.inf
                    t_far = -np.inf
                continue
            t_a = (lower[j] - oj) / d
            t_b = (upper[j] - oj) / d
            t_near = max(t_near, min(t_a, t_b))
            t_far = min(t_far, max(t_a, t_b))
        ok = finite and t_near <= t_far
        for j in range(3):
            if ok:
                d = e[i, j] - o[i, j]
                o_c[i, j] = min(max(o[i, j] + t_near * d, lower[j]), upper[j])
                e_c[i, j] = min(max(o[i, j] + t_far * d, lower[j]), upper[j])
            else:
                o_c[i, j] = np.nan
                e_c[i, j] = np.nan
        if use_tol:
            o_near = True
            e_near = True
            for j in range(3):
                o_near = o_near and o[i, j] >= near_lo[j] and o[i, j] <= near_hi[j]
                e_near = e_near and e[i, j] >= near_lo[j] and e[i, j] <= near_hi[j]
            if o_near:
                o_c[i, :] = o[i, :]
            if e_near:
                e_c[i, :] = e[i, :]
            ok = True
            for j in range(3):
                ok = ok and np.isfinite(o_c[i, j]) and np.isfinite(e_c[i, j])
            if not ok:
                o_c[i, :] = np.nan
                e_c[i, :] = np.nan
        valid[i] = ok


def near_field_errors(origins: np.ndarray, gt_ends: np.ndarray, pred_ends: np.ndarray, grid: Any
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Return the near-field L1 |P'Q'| (m) and AbsRel |P'Q'| / |OQ| per query ray.

    OQ (origin -> real return) and OP (origin -> predicted point) are clamped to the
    volume separately (:func:`clamp_rays`), sharing the origin O.

    A ray is valid when OQ has non-zero length, touches the volume, and P is finite.
    When OQ touches the volume but OP does not (only possible when O is outside the
    volume and the prediction stops before reaching it), P' is taken as the point where
    the query ray enters the volume: clamping the prediction onto the volume's part of
    the ray, which is what the paper's clamp gives once OP reaches the volume at all.

    Parameters
    ----------
    origins, gt_ends, pred_ends
        (N, 3) metres, in the same frame as ``grid``.
    grid
        GridConfig or (lower, upper).

    Returns
    -------
    (l1 (N,), absrel (N,), valid (N,) bool); l1 and absrel are NaN where invalid.

    """
    o = as_points("origins", origins)
    q = as_points("gt_ends", gt_ends)
    p = as_points("pred_ends", pred_ends)
    if not (o.shape == q.shape == p.shape):
        raise ValueError(f"origins {o.shape}, gt_ends {q.shape} and pred_ends {p.shape} must match")
    return _RealRays(o, q, grid, "pooled").near_field_errors(p)


def paper_clamp(origins: np.ndarray, ends: np.ndarray, grid: Any
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Apply the authors' ``clamp``: :func:`clamp_rays` with their 2 cm box tolerance.

    A point within ``PAPER_BOX_TOLERANCE_M`` of the box (inside it, or outside by less)
    stays where it is; a point farther out moves onto the box along the segment. A
    segment counts as touching the volume when it touches the box, or when both its
    points lie within the tolerance. Returns (origins', ends', valid) as clamp_rays.
    """
    lower, upper = volume_bounds(grid)
    o = as_points("origins", origins)
    e = as_points("ends", ends)
    if o.shape != e.shape:
        raise ValueError(f"origins {o.shape} and ends {e.shape} must have the same shape")
    return _clamp(o, e, lower, upper, tolerance=PAPER_BOX_TOLERANCE_M)


def paper_ray_errors(origins: np.ndarray, gt_ends: np.ndarray, pred_ends: np.ndarray,
                     grid: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """
    Per-ray near-field errors as the authors' ``compute_ray_errors`` forms them.

    Returns (l1 (N,), absrel (N,), counted (N,) bool, scored (N,) bool):
    ``counted`` rays (|OQ| > 1 cm, with a finite prediction) make a frame's divisor;
    ``scored`` rays (counted, OQ touches the volume, clamped |O'Q'| > 1 cm) add
    l1 = |P'Q'| and absrel = |P'Q'| / |O'Q'| to its sums (NaN elsewhere). OP is clamped
    from the same origin; an OP that misses the volume (only when O lies outside it)
    is taken at the query ray's entry point, as in :func:`near_field_errors`.
    """
    o = as_points("origins", origins)
    q = as_points("gt_ends", gt_ends)
    p = as_points("pred_ends", pred_ends)
    if not (o.shape == q.shape == p.shape):
        raise ValueError(f"origins {o.shape}, gt_ends {q.shape} and pred_ends {p.shape} must match")
    return _RealRays(o, q, grid, "paper").paper_ray_errors(p)


class _RealRays:
    """
    What the scores of one set of query rays O -> Q take from the rays alone.

    The clamped real segments O'Q', their lengths and validity are the same for every
    method scored on the rays; ``MetricAccumulator`` keeps the last set
    (``_REAL_RAYS``) so that a sample's methods share them. ``protocol`` picks the clamp:
    the authors' (paper_clamp) or clamp_rays (pooled); ``oq_valid`` (OQ has non-zero
    length and touches the volume, clamp_rays) and the frames are kept for both.
    """

    def __init__(self, o: np.ndarray, q: np.ndarray, grid: Any, protocol: str,
                 t_index: np.ndarray | None = None):
        self.o, self.q, self.grid, self.protocol = o, q, grid, protocol
        self.bounds = volume_bounds(grid)
        self.t_index = t_index
        length = row_norms(q - o)
        if protocol == "pooled" or t_index is not None:  # not needed by paper_ray_errors
            self.oq_origin, self.oq_end, oq_valid = clamp_rays(o, q, *self.bounds)
            self.oq_valid = oq_valid & (length > 0)
        if protocol == "paper":
            self.long_enough = length > MIN_RAY_LENGTH_M
            self.o_c, self.q_c, q_valid = paper_clamp(o, q, grid)
            self.clamped_length = row_norms(self.q_c - self.o_c)
            self.scorable = q_valid & (np.nan_to_num(self.clamped_length) > MIN_RAY_LENGTH_M)
        else:
            self.length = length
        self.frames = None if t_index is None else frame_rows(t_index)

    def matches(self, t_index: np.ndarray, o: np.ndarray, q: np.ndarray, grid: Any,
                protocol: str) -> bool:
        """Return whether these are the same rays, volume and protocol (exact values)."""
        lower, upper = volume_bounds(grid)
        return (protocol == self.protocol and self.t_index is not None
                and np.array_equal(lower, self.bounds[0])
                and np.array_equal(upper, self.bounds[1])
                and q.shape == self.q.shape and np.array_equal(q, self.q)
                and np.array_equal(o, self.o) and np.array_equal(t_index, self.t_index))

    def paper_ray_errors(self, p: np.ndarray
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Return paper_ray_errors of the predictions ``p`` (N, 3) along these rays."""
        has_pred = finite_rows(p)
        counted = self.long_enough & has_pred
        _, p_c, p_valid = paper_clamp(self.o, np.where(has_pred[:, None], p, self.o),
                                      self.grid)
        p_c = np.where(p_valid[:, None], p_c, self.o_c)
        scored = counted & self.scorable
        # Every row at once, the rows not scored set to NaN after: the same per-row
        # arithmetic as on the scored rows alone, without gathering them.
        l1 = row_norms(p_c - self.q_c)
        l1[~scored] = np.nan
        with np.errstate(divide="ignore", invalid="ignore"):
            absrel = l1 / self.clamped_length
        absrel[~scored] = np.nan
        return l1, absrel, counted, scored

    def near_field_errors(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return near_field_errors of the predictions ``p`` (N, 3) along these rays."""
        p_finite = finite_rows(p)
        _, p_c, op_valid = clamp_rays(self.o, np.where(p_finite[:, None], p, self.o),
                                      *self.bounds)
        p_c = np.where(op_valid[:, None], p_c, self.oq_origin)
        valid = self.oq_valid & p_finite
        l1 = row_norms(p_c - self.oq_end)
        with np.errstate(divide="ignore", invalid="ignore"):
            absrel = l1 / self.length
        l1[~valid] = np.nan
        absrel[~valid] = np.nan
        return l1, absrel, valid


class _LastRays:
    """The _RealRays of the last rays scored, shared by the next method scored on them."""

    def __init__(self):
        self._last: _RealRays | None = None

    def get(self, t_index: np.ndarray, o: np.ndarray, q: np.ndarray, grid: Any,
            protocol: str) -> _RealRays:
        if self._last is None or not self._last.matches(t_index, o, q, grid, protocol):
            self._last = _RealRays(o.copy(), q.copy(), grid, protocol, t_index.copy())
        return self._last


_REAL_RAYS = _LastRays()


def chamfer_distance(pred: np.ndarray, gt: np.ndarray, workers: int = -1) -> float:
    """
    Symmetric Chamfer distance in m^2 (paper section 4).

    d = 1/(2N) sum_{x in gt} min_{x_hat in pred} ||x - x_hat||^2
      + 1/(2M) sum_{x_hat in pred} min_{x in gt} ||x - x_hat||^2,
    N = |gt|, M = |pred|. Nearest neighbours are exact (pykdtree's k-d tree, float64;
    its distances are those of scipy's cKDTree bit for bit, test/test_metrics_fast_path.py).
    Non-finite points are dropped first. Returns NaN when either cloud is empty.
    ``workers`` is kept for compatibility: the tree queries use the OpenMP threads.
    """
    return _chamfer_pair(_Cloud(_finite_points("pred", pred)),
                         _Cloud(_finite_points("gt", gt)), None)[0]


def chamfer_near_field(pred: np.ndarray, gt: np.ndarray, grid: Any, workers: int = -1) -> float:
    """
    Chamfer distance (m^2) between the parts of both clouds inside the volume.

    Inside means at least ``NEAR_FIELD_MARGIN_M`` inside every face, for predicted and
    real points alike: the points of escaped rays, which sit on a face, never count.
    NaN when either cloud has no point inside the volume.
    """
    a = _finite_points("pred", pred)
    b = _finite_points("gt", gt)
    return chamfer_distance(a[inside_volume(a, grid, NEAR_FIELD_MARGIN_M)],
                            b[inside_volume(b, grid, NEAR_FIELD_MARGIN_M)])


class _Cloud:
    """
    The finite points of one cloud, their k-d tree, and which are in the near field.

    ``inside`` is None until a grid is given (inside_volume with NEAR_FIELD_MARGIN_M).
    """

    def __init__(self, points: np.ndarray, grid: Any = None):
        self.points = points
        self.tree = KDTree(points) if len(points) else None
        self.inside = (None if grid is None
                       else inside_volume(points, grid, NEAR_FIELD_MARGIN_M))


def _chamfer_value(d_gt: np.ndarray, d_pred: np.ndarray) -> float:
    """Return the Chamfer distance from the nearest-neighbour distances of both sides."""
    return float(0.5 * np.mean(d_gt ** 2) + 0.5 * np.mean(d_pred ** 2))


def _chamfer_pair(pred: _Cloud, gt: _Cloud, grid: Any,
                  queries: tuple[np.ndarray, ...] | None = None) -> tuple[float, float]:
    """
    (vanilla, near-field) Chamfer distances of two clouds; near-field NaN when grid is None.

    Both come from one query each way on the whole clouds' trees. The near-field
    distances reuse them (:func:`_near_field_distances`), so the clouds' near-field
    parts need no trees of their own. ``queries``: (d_gt, i_gt, d_pred, i_pred), those
    two queries' answers when they are known already (_FrameQueries).
    """
    if gt.tree is None or pred.tree is None:
        return math.nan, math.nan
    if queries is None:
        queries = _nearest_both_ways(pred, gt)
    d_gt, i_gt, d_pred, i_pred = queries
    cd = _chamfer_value(d_gt, d_pred)
    if grid is None or not gt.inside.any() or not pred.inside.any():
        return cd, math.nan
    d_gt_nf = _near_field_distances(gt.points[gt.inside], d_gt[gt.inside], i_gt[gt.inside], pred)
    d_pred_nf = _near_field_distances(pred.points[pred.inside], d_pred[pred.inside],
                                      i_pred[pred.inside], gt)
    return cd, _chamfer_value(d_gt_nf, d_pred_nf)


def _nearest_both_ways(pred: _Cloud, gt: _Cloud) -> tuple[np.ndarray, ...]:
    """(d_gt, i_gt, d_pred, i_pred): each real point's nearest predicted one, and back."""
    d_gt, i_gt = pred.tree.query(gt.points, k=1)    # each real point -> nearest predicted
    d_pred, i_pred = gt.tree.query(pred.points, k=1)  # each predicted point -> nearest real
    return d_gt, i_gt, d_pred, i_pred


def _near_field_distances(queries: np.ndarray, dist: np.ndarray, nearest: np.ndarray,
                          target: _Cloud) -> np.ndarray:
    """
    Distances from ``queries`` to the nearest near-field point of ``target``.

    ``dist`` / ``nearest`` are to the nearest point of the whole target. Where that point
    is in the near field it is also the nearest of the near-field part (the minimum over
    a subset that holds the minimiser), with the same float distance; the other queries
    are searched again with the points outside the near field masked out.
    """
    again = ~target.inside[nearest]
    if not again.any():
        return dist
    dist = dist.copy()
    dist[again] = target.tree.query(queries[again], k=1, mask=~target.inside)[0]
    return dist


class _FrameQueries:
    """
    One method's cloud of a frame, ray by ray, with its nearest-neighbour answers.

    ``points`` (K, 3): the method's point on each of the frame's K rays (NaN: none);
    ``position`` (K,): each ray's index among the finite points (-1: none); ``d_pred`` /
    ``i_pred``: each finite point's nearest real point; ``d_gt`` / ``ray_gt``: each real
    point's nearest point of this cloud and the ray it lies on.
    """

    def __init__(self, points: np.ndarray, rows: np.ndarray, queries: tuple[np.ndarray, ...]):
        self.points = points
        self.position = np.full(len(points), -1, dtype=np.int64)
        self.position[rows] = np.arange(len(rows))
        d_gt, i_gt, self.d_pred, self.i_pred = queries
        self.d_gt = d_gt
        self.ray_gt = rows[i_gt]


def _reused_queries(points: np.ndarray, rows: np.ndarray, pred: _Cloud, gt: _Cloud,
                    earlier: Sequence[_FrameQueries]) -> tuple[np.ndarray, ...]:
    """
    Return (d_gt, i_gt, d_pred, i_pred) of ``pred`` against ``gt``, reusing ``earlier``.

    ``points`` (K, 3) are pred's points per ray (``rows``: the finite ones, pred.points in
    order), ``earlier`` other clouds of the same rays queried against the same real
    cloud (e.g. "model + past returns", whose every point is the model's or the ray
    tracing's point on the same ray). Exact, not approximate:

    * a point equal to an earlier cloud's point on the same ray was queried against
      the same tree: its answer is that one, bit for bit;
    * when every point is such a point, the cloud is a subset of the earlier clouds'
      union; a real point's nearest over that union (the smallest of the earlier
      answers), where it lies on a ray on which this cloud has the same point, is also
      its nearest here. The other real points are searched again in pred's tree.
    """
    d_pred = np.empty(len(rows))
    i_pred = np.zeros(len(rows), dtype=np.int64)
    todo = np.ones(len(rows), dtype=bool)
    equal = [rows_all(e.points == points) for e in earlier]  # (K,): same point on the ray
    for e, on_ray in zip(earlier, equal):
        same = todo & on_ray[rows]
        at = e.position[rows[same]]
        d_pred[same], i_pred[same] = e.d_pred[at], e.i_pred[at]
        todo &= ~same
    if todo.any():
        d_pred[todo], i_pred[todo] = gt.tree.query(pred.points[todo], k=1)
        d_gt, i_gt = pred.tree.query(gt.points, k=1)
        return d_gt, i_gt, d_pred, i_pred
    d_gt = np.full(len(gt.points), np.inf)
    ray = np.zeros(len(gt.points), dtype=np.int64)
    found = np.zeros(len(gt.points), dtype=bool)
    for e, on_ray in zip(earlier, equal):
        member = on_ray[e.ray_gt]
        closer = e.d_gt < d_gt
        take = closer | ((e.d_gt == d_gt) & member & ~found)
        d_gt = np.where(closer, e.d_gt, d_gt)
        ray = np.where(take, e.ray_gt, ray)
        found = np.where(closer, member, found | (take & member))
    position = np.full(len(points), -1, dtype=np.int64)
    position[rows] = np.arange(len(rows))
    i_gt = position[ray]
    again = ~found
    if again.any():
        d_gt[again], i_gt[again] = pred.tree.query(gt.points[again], k=1)
    return d_gt, i_gt, d_pred, i_pred


class _RealClouds:
    """
    The real cloud of each recent frame with its tree, shared by the methods scored on it.

    Every method of a sample is scored against the same real returns, one
    MetricAccumulator per method; keeping the last few real clouds (matched by their
    exact coordinates and the volume) builds each real tree once per frame instead of
    once per method. ``size`` frames cover the presets' horizons (at most 6 future steps);
    a longer one only builds the trees again, with the same figures. The methods' clouds
    scored on each of the ``size`` newest (at most ``methods`` per frame, _FrameQueries)
    let a later method reuse their answers (_reused_queries).
    """

    def __init__(self, size: int = 8, methods: int = 4):
        self.size = size
        self.methods = methods
        self._entries: list[tuple[np.ndarray, tuple, _Cloud, list[_FrameQueries]]] = []

    def get(self, gt: np.ndarray, grid: Any) -> _Cloud:
        return self._entry(gt, grid)[2]

    def _entry(self, gt: np.ndarray, grid: Any) -> tuple[np.ndarray, tuple, _Cloud, list]:
        bounds = tuple(np.concatenate(volume_bounds(grid)).tolist())
        for entry in self._entries:
            points, key, _, _ = entry
            if key == bounds and points.shape == gt.shape and np.array_equal(points, gt):
                return entry
        entry = (gt.copy(), bounds, _Cloud(_finite_points("gt", gt), grid), [])
        self._entries.append(entry)
        del self._entries[:-self.size]
        return entry

    def chamfer(self, pred_k: np.ndarray, gt_k: np.ndarray, grid: Any) -> tuple[float, float]:
        """Return _chamfer_pair of one frame's predicted and real points (K, 3) each."""
        _, _, gt, earlier = self._entry(gt_k, grid)
        points = np.array(pred_k, dtype=np.float64).reshape(-1, 3)
        rows = np.flatnonzero(finite_rows(points))
        pred = _Cloud(points[rows], grid)
        if gt.tree is None or pred.tree is None:
            return math.nan, math.nan
        same_rays = [e for e in earlier if e.points.shape == points.shape]
        queries = (_reused_queries(points, rows, pred, gt, same_rays) if same_rays
                   else _nearest_both_ways(pred, gt))
        earlier.append(_FrameQueries(points, rows, queries))
        del earlier[:-self.methods]
        return _chamfer_pair(pred, gt, grid, queries)


_REAL_CLOUDS = _RealClouds()


def _finite_points(name: str, pts: np.ndarray) -> np.ndarray:
    arr = np.asarray(pts, dtype=np.float64)
    if arr.size == 0:
        return arr.reshape(0, 3)
    arr = as_points(name, arr)
    return arr[finite_rows(arr)]


def real_rays(t_index: np.ndarray, origins: np.ndarray, gt_ends: np.ndarray, grid: Any,
              protocol: str) -> _RealRays:
    """
    Return the real rays' side of every score of a sample's query rays (clamped, per frame).

    The same for each method scored on the same rays: the last set is kept and shared.
    """
    return _REAL_RAYS.get(t_index, origins, gt_ends, grid, protocol)


def frame_chamfer(pred_k: np.ndarray, gt_k: np.ndarray, grid: Any) -> tuple[float, float]:
    """
    Return both Chamfer distances of one frame (all points, near field); NaN: undefined.

    The figures of chamfer_distance and chamfer_near_field, with the real cloud's k-d tree
    kept for the next method scored on the same frame and the near field from the same
    queries.
    """
    return _REAL_CLOUDS.chamfer(pred_k, gt_k, grid)
