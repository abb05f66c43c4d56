"""
The paper's metrics accumulated over samples, per future time, and their tables.

``MetricAccumulator`` adds each sample's rays, scored by the definitions of
``evaluation/metrics.py`` (ray clamping, near-field L1 and AbsRel, both Chamfer
distances, escaped rays) under one of its two protocols, and sums them per future step;
``summary()`` gives the figures per time and their mean, ``format_table`` the Markdown
table of methods side by side, ``json_safe`` strict JSON of them.
"""
from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from ..core.rays import as_points, finite_rows
from .metrics import METRIC_NAMES, PROTOCOLS, escaped_rays, frame_chamfer, real_rays

__all__ = ["time_key", "MetricAccumulator", "format_table", "json_safe"]

_METRIC_LABELS = {
    "l1": "L1 (m)",
    "absrel": "AbsRel (%)",
    "chamfer_near_field": "NF-CD (m²)",
    "chamfer": "CD (m²)",
    "escaped": "escaped (%)",
}
_PERCENT_METRICS = ("absrel", "escaped")


def time_key(t_s: float) -> str:
    """Summary key of a future time: "0.2", "1.0", "3.0" (one decimal unless more are needed)."""
    t = round(float(t_s), 6)
    if abs(t * 10 - round(t * 10)) < 1e-6:
        return f"{t:.1f}"
    return f"{t:g}"


# Per-step sums. The paper protocol adds one frame's L1 / AbsRel (already divided by
# the frame's ray count) to l1_sum / absrel_sum and counts the frame in ``frames``; the
# pooled protocol adds every ray's error and divides by ``rays``.
_SUM_FIELDS = ("l1_sum", "absrel_sum", "frames", "rays", "rays_total", "rays_outside",
               "rays_no_prediction", "rays_escaped", "rays_predicted",
               "chamfer_sum", "samples", "samples_no_chamfer",
               "chamfer_near_field_sum", "samples_near_field", "samples_no_chamfer_near_field")
_COUNT_FIELDS = tuple(name for name in _SUM_FIELDS if not name.endswith("_sum"))
_CHAMFER_COUNTS = ("samples", "samples_no_chamfer", "samples_near_field",
                   "samples_no_chamfer_near_field")


class MetricAccumulator:
    """
    Accumulates the paper's metrics per future time step over many samples.

    ``protocol="paper"`` averages per frame (one future step of one sample), then over
    frames, with the authors' clamp and AbsRel denominator; ``"pooled"`` pools the rays
    of each step (metrics.py's docstring). The two Chamfer distances are computed per frame
    and averaged over frames in both; ``chamfer=False`` skips them (training validation,
    where a k-d tree per frame would dominate). ``"mean"`` is the paper's figure for the
    whole horizon: the mean over all frames (paper) or over the step rows (pooled).

    Parameters
    ----------
    times_s
        The future times of the steps, seconds (``HorizonConfig.output_times_s``);
        ``t_index`` values passed to :meth:`add_sample` index this sequence.

    """

    def __init__(self, times_s: Sequence[float], protocol: str = "paper", chamfer: bool = True):
        self.times_s = tuple(float(t) for t in times_s)
        if not self.times_s:
            raise ValueError("times_s must name at least one future time")
        if protocol not in PROTOCOLS:
            raise ValueError(f"protocol {protocol!r} is not one of {', '.join(PROTOCOLS)}")
        self.protocol = protocol
        self.chamfer = chamfer
        self.keys = tuple(time_key(t) for t in self.times_s)
        if len(set(self.keys)) != len(self.keys):
            raise ValueError(f"times_s {self.times_s} give duplicate keys {self.keys}")
        self._acc = [dict.fromkeys(_SUM_FIELDS, 0.0) for _ in self.times_s]

    def add_sample(self, t_index: np.ndarray, origins: np.ndarray, gt_ends: np.ndarray,
                   pred_ends: np.ndarray, grid: Any) -> None:
        """
        Add one sample's future rays (each future step of it is one frame).

        Parameters
        ----------
        t_index
            (K,) int future step of each ray (index into ``times_s``).
        origins
            (K, 3) ray origins O (sensor origin at the ray's time).
        gt_ends
            (K, 3) real returns Q.
        pred_ends
            (K, 3) predicted points P = O + lambda_hat * d; NaN rows mean
            "no prediction" (counted, left out).
        grid
            The evaluation volume (GridConfig or (lower, upper)).

        """
        t_index = np.asarray(t_index).reshape(-1).astype(np.int64)
        origins = as_points("origins", np.asarray(origins).reshape(-1, 3))
        gt_ends = as_points("gt_ends", np.asarray(gt_ends).reshape(-1, 3))
        pred_ends = as_points("pred_ends", np.asarray(pred_ends).reshape(-1, 3))
        if not (len(t_index) == len(origins) == len(gt_ends) == len(pred_ends)):
            raise ValueError(f"t_index ({len(t_index)}), origins ({len(origins)}), gt_ends "
                             f"({len(gt_ends)}) and pred_ends ({len(pred_ends)}) "
                             f"must have one row per ray")
        if len(t_index) and (t_index.min() < 0 or t_index.max() >= len(self.times_s)):
            raise ValueError(f"t_index values must be in [0, {len(self.times_s) - 1}], "
                             f"got [{t_index.min()}, {t_index.max()}]")
        # The real rays' side of every score is the same for each method of a sample.
        rays = real_rays(t_index, origins, gt_ends, grid, self.protocol)
        oq_valid = rays.oq_valid
        has_pred = finite_rows(pred_ends)
        escaped = escaped_rays(pred_ends, grid) & oq_valid
        if self.protocol == "paper":
            l1, absrel, counted, valid = rays.paper_ray_errors(pred_ends)
        else:
            l1, absrel, valid = rays.near_field_errors(pred_ends)
        for k, sel in rays.frames:
            acc = self._acc[k]
            v = valid[sel]
            if self.protocol == "paper":
                n_counted = int(counted[sel].sum())
                if n_counted:  # a frame whose rays all lack a prediction has no figure
                    acc["l1_sum"] += float(l1[sel][v].sum()) / n_counted
                    acc["absrel_sum"] += float(absrel[sel][v].sum()) / n_counted
                    acc["frames"] += 1
            else:
                acc["l1_sum"] += float(l1[sel][v].sum())
                acc["absrel_sum"] += float(absrel[sel][v].sum())
                acc["frames"] += 1
            acc["rays"] += int(v.sum())
            acc["rays_total"] += int(len(v))
            acc["rays_outside"] += int((~oq_valid[sel]).sum())
            acc["rays_no_prediction"] += int((oq_valid[sel] & ~has_pred[sel]).sum())
            acc["rays_predicted"] += int((oq_valid[sel] & has_pred[sel]).sum())
            acc["rays_escaped"] += int(escaped[sel].sum())
            if self.chamfer:
                self._add_chamfer(acc, pred_ends[sel], gt_ends[sel], grid)

    def merge(self, other: MetricAccumulator) -> None:
        """
        Add the sums of ``other`` (the same times, protocol and Chamfer setting) to these.

        When ``other`` holds one sample (one frame per step: a worker's, workers.py),
        merging samples one by one in their order adds the same terms in the same order
        as add_sample does: the figures are the same bit for bit.
        """
        if (other.times_s, other.protocol, other.chamfer) != (
                self.times_s, self.protocol, self.chamfer):
            raise ValueError(f"cannot merge scores of times {other.times_s}, protocol "
                             f"{other.protocol!r}, chamfer {other.chamfer} into times "
                             f"{self.times_s}, protocol {self.protocol!r}, chamfer {self.chamfer}")
        for mine, theirs in zip(self._acc, other._acc):
            for name in _SUM_FIELDS:
                mine[name] += theirs[name]

    @staticmethod
    def _add_chamfer(acc: dict, pred_k: np.ndarray, gt_k: np.ndarray, grid: Any) -> None:
        # The same figures as chamfer_distance and chamfer_near_field, with the real
        # cloud's tree shared between methods and the near field from the same queries.
        cd, cd_nf = frame_chamfer(pred_k, gt_k, grid)
        if math.isnan(cd):
            acc["samples_no_chamfer"] += 1
        else:
            acc["chamfer_sum"] += cd
            acc["samples"] += 1
        if math.isnan(cd_nf):
            acc["samples_no_chamfer_near_field"] += 1
        else:
            acc["chamfer_near_field_sum"] += cd_nf
            acc["samples_near_field"] += 1

    def _row(self, acc: Mapping[str, float]) -> dict[str, float]:
        per = "frames" if self.protocol == "paper" else "rays"
        row = {
            "l1": _ratio(acc["l1_sum"], acc[per]),
            "absrel": _ratio(acc["absrel_sum"], acc[per]),
            "chamfer_near_field": _ratio(acc["chamfer_near_field_sum"], acc["samples_near_field"]),
            "chamfer": _ratio(acc["chamfer_sum"], acc["samples"]),
            "escaped": _ratio(acc["rays_escaped"], acc["rays_predicted"]),
            **{name: int(acc[name]) for name in _COUNT_FIELDS},
        }
        if not self.chamfer:  # not computed: absent rather than NaN
            for name in ("chamfer_near_field", "chamfer") + _CHAMFER_COUNTS:
                del row[name]
        return row

    def summary(self) -> dict[str, dict[str, float]]:
        """
        Return the figures per time and their mean.

        {"<time>": {"l1", "absrel", "chamfer_near_field", "chamfer", "escaped", counts},
        ..., "mean": {...}}.

        AbsRel and ``escaped`` (the share of predicted rays that escaped) are fractions
        (the table printer shows percent). A metric with no data is NaN. Counts:
        ``frames`` (with an L1 figure), ``rays`` (scored in L1/AbsRel), ``rays_total``,
        ``rays_outside`` (query segment misses the volume), ``rays_no_prediction``,
        ``rays_predicted``, ``rays_escaped``, ``samples`` (frames with a Chamfer
        distance), ``samples_near_field``, ``samples_no_chamfer``,
        ``samples_no_chamfer_near_field``.
        """
        out: dict[str, dict[str, float]] = {key: self._row(acc)
                                            for key, acc in zip(self.keys, self._acc)}
        totals = {name: sum(acc[name] for acc in self._acc) for name in _SUM_FIELDS}
        mean = self._row(totals)  # paper: every frame of every step weighs the same
        if self.protocol == "pooled":  # the mean of the step rows
            for name in METRIC_NAMES:
                if name not in mean:
                    continue
                vals = [out[k][name] for k in self.keys if not math.isnan(out[k][name])]
                mean[name] = float(np.mean(vals)) if vals else math.nan
        out["mean"] = mean
        return out


def _ratio(num: float, den: float) -> float:
    return float(num / den) if den > 0 else math.nan


def format_table(summaries: Mapping[str, Mapping[str, Mapping[str, float]]],
                 keys: Sequence[str] | None = None,
                 metrics: Sequence[str] = METRIC_NAMES, digits: int = 2,
                 horizon_label: str = "horizon (s)") -> str:
    """
    Return a Markdown table with methods side by side, grouped by metric.

    Missing entries print as "-", NaN as "n/a".

    Parameters
    ----------
    summaries
        {method name: MetricAccumulator.summary()}
        e.g. {"model": ..., "ray tracing": ...}.
    keys
        Rows (summary keys, e.g. ["1.0", "mean"]); default: every key of the first
        summary, in its order.
    metrics
        Columns, from ``METRIC_NAMES``; AbsRel is printed in percent.
    digits
        Decimals.
    horizon_label
        Heading of the first column (the row keys).

    """
    if not summaries:
        raise ValueError("format_table needs at least one summary")
    unknown = [m for m in metrics if m not in _METRIC_LABELS]
    if unknown:
        raise ValueError(f"unknown metric {unknown[0]!r} (known: {', '.join(METRIC_NAMES)})")
    methods = list(summaries)
    if keys is None:
        keys = list(next(iter(summaries.values())))
    header = [horizon_label] + [f"{_METRIC_LABELS[m]} {name}" for m in metrics for name in methods]
    lines = ["| " + " | ".join(header) + " |",
             "|" + "|".join(["---"] + ["---:"] * (len(header) - 1)) + "|"]
    for key in keys:
        cells = [str(key)]
        for m in metrics:
            for name in methods:
                row = summaries[name].get(key)
                if row is None or m not in row:
                    cells.append("-")
                    continue
                value = float(row[m]) * (100.0 if m in _PERCENT_METRICS else 1.0)
                cells.append("n/a" if math.isnan(value) else f"{value:.{digits}f}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def json_safe(value: Any) -> Any:
    """Map NaN -> None (and numpy scalars to Python ones) so that metrics files are strict JSON."""
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return None if math.isnan(value) else float(value)
    if isinstance(value, np.integer):
        return int(value)
    return value
