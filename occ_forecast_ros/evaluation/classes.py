"""
``evaluate --by-class``: the paper's ray metrics restricted to the rays of each class.

A query ray belongs to the class of what its real return hit (io/labels.py: pedestrian,
vehicle, all movable foreground, background; unlabelled rays counted apart, never
dropped). For every class and method, one ``accumulator.MetricAccumulator`` (the same
protocol as the main table) is fed through ``predictors.score_depths`` with only that
class's rays of the sample: under the paper protocol a frame's figure is the sum over
its rays of the class divided by their number, and a frame without a ray of the class
adds no figure. Chamfer distances are left out of the class tables: a Chamfer distance
between the predicted and the real points of one class matches each point against
that class's points only, which is not the paper's metric restricted to a class.

Where the labels come from, per bag (``LabelSource``):

* a per-point ``class_group`` field in the clouds (io/labels.CLASS_FIELD): what the KITTI
  converter writes from SemanticKITTI ``labels/`` and the nuScenes converter from
  nuScenes-lidarseg; frames without it are unlabelled;
* else the simulator's ground truth (evaluation/groundtruth.py): a simulated return lies
  inside the solid it hit (sim/markers.py grows every solid by the noise and rounding
  bound), so a future return inside a pedestrian, car, parked car or cyclist marker at
  its frame's stamp is that object's, and every other simulated return is background
  (the ground or a static solid: the simulator's returns all lie on a solid). The
  lowest ``BOTTOM_CUT_M`` of each grown solid is left out: the objects stand on the
  ground, whose returns lie within the same 3.4 cm bound of the road, so a return there
  is the road's beside the object, not the object's.

A bag with neither is refused (``LabelError``), naming both ways to label it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from scipy.spatial import cKDTree

from ..config import GridConfig
from ..core.samples import LogFrames, LogOptions
from ..io.bags import BagReader
from ..io.frames import Sample
from ..io.labels import (BACKGROUND, CLASS_FIELD, CLASSES, SIMULATOR, LabelError, class_mask)
from ..io.transforms import transform_points
from .groundtruth import CUBE, GroundTruth, Solid
from .accumulator import MetricAccumulator, format_table
from .predictors import score_depths

__all__ = ["ClassScores", "LabelSource", "label_source", "labels_from_solids",
           "simulated_labels", "format_class_tables", "CLASS_METRICS"]

#: The columns of the class tables: ray metrics only (no Chamfer, see the docstring).
CLASS_METRICS = ("l1", "absrel", "escaped")
#: Returns this close to the bottom face of a (grown) foreground solid count as the road:
#: twice the simulator's growth of 3.4 cm (sim/lidar.GROUND_TRUTH_MARGIN).
BOTTOM_CUT_M = 0.07
SOURCE_FIELD = f"cloud field {CLASS_FIELD!r}"
SOURCE_SIMULATOR = "simulator ground truth (markers)"


@dataclass
class LabelSource:
    """Where one bag's labels come from: its frames and, for simulated bags, the truth."""

    bag: Path
    kind: str
    frames: LogFrames
    truth: GroundTruth | None = None

    def labels(self, sample: Sample) -> np.ndarray:
        """Return the class group of each future return of ``sample`` (uint8 (K,))."""
        if self.kind == SOURCE_FIELD:
            if sample.output_labels is None:
                raise LabelError(f"{self.bag}: the sample at {sample.stamp_ns} ns has no "
                                 f"{CLASS_FIELD!r} labels")
            return sample.output_labels
        return simulated_labels(self.truth, sample)

    def record(self) -> dict:
        """JSON-ready: the bag and its label source."""
        return {"bag": str(self.bag), "labels": self.kind}


def _cloud_has_field(reader: BagReader, name: str) -> bool:
    """Whether the bag's first cloud has the per-point field ``name``."""
    it = reader.messages(reader.cloud_topic)
    try:
        first = next(it, None)
    finally:
        it.close()
    return first is not None and any(f.name == name for f in first[1].fields)


def label_source(bag: str | Path, truth: GroundTruth | None, log: LogOptions | None,
                 grid: GridConfig, reader: BagReader | None = None) -> LabelSource:
    """
    Return the labelled frames of one bag (see the module docstring); refuse a bag without.

    ``truth``: the bag's ground truth (None for real logs); ``log``, ``grid``: as
    core/samples.frames_from_bag; ``reader``: the bag's BagReader, opened already by the
    caller (None: one is opened), which then keeps the class field of every cloud.
    """
    bag = Path(bag)
    log = log or LogOptions()
    reader = reader or BagReader(bag, odom_frame=log.odom_frame, base_frame=log.base_frame)
    if _cloud_has_field(reader, CLASS_FIELD):
        if CLASS_FIELD not in reader.extra_fields:  # before its frames are read
            reader.extra_fields = (*reader.extra_fields, CLASS_FIELD)
        return LabelSource(bag, SOURCE_FIELD, LogFrames(bag, log, grid, reader=reader))
    if truth is not None:
        return LabelSource(bag, SOURCE_SIMULATOR, LogFrames(bag, log, grid, reader=reader),
                           truth)
    raise LabelError(f"{bag}: --by-class needs labels, and its clouds on "
                     f"{reader.cloud_topic!r} have no {CLASS_FIELD!r} field and it has no "
                     "simulator ground truth (/ground_truth/objects); convert KITTI with "
                     "SemanticKITTI labels/ beside velodyne/, or nuScenes with lidarseg "
                     "(docs/data.md)")


def _inside(solid: Solid, points_world: np.ndarray, bottom_cut: float = 0.0) -> np.ndarray:
    """
    Bool: the points inside the solid (closed: a return on a face is inside).

    Points less than ``bottom_cut`` above its bottom face (along its own z) are outside.
    """
    local = transform_points(np.linalg.inv(solid.T_world_solid), points_world)
    half_h = solid.size[2] / 2
    z_ok = (local[:, 2] >= bottom_cut - half_h) & (local[:, 2] <= half_h)
    if solid.kind == CUBE:
        return np.all(np.abs(local[:, :2]) <= solid.size[:2] / 2, axis=1) & z_ok
    return (np.hypot(local[:, 0], local[:, 1]) <= solid.size[0] / 2) & z_ok


def labels_from_solids(points_world: np.ndarray, solids: Sequence[Solid]) -> np.ndarray:
    """
    Return the class group of each simulated return (world frame) from the solids it lies in.

    A return inside a solid of a foreground class (io/labels.SIMULATOR, by the marker's
    ns), and not within ``BOTTOM_CUT_M`` of its bottom face, takes that class; any other
    return is background.
    """
    points_world = np.asarray(points_world, np.float64).reshape(-1, 3)
    out = np.full(len(points_world), BACKGROUND, np.uint8)
    movers = [s for s in solids if s.ns in SIMULATOR]
    if not len(points_world) or not movers:
        return out
    tree = cKDTree(points_world)
    for solid in movers:
        # Only the returns within the solid's bounding sphere are tested exactly.
        reach = float(np.linalg.norm(solid.size)) / 2
        near = tree.query_ball_point(solid.T_world_solid[:3, 3], reach)
        if near:
            near = np.asarray(near)
            inside = _inside(solid, points_world[near], BOTTOM_CUT_M)
            out[near[inside]] = SIMULATOR[solid.ns]
    return out


def simulated_labels(truth: GroundTruth, sample: Sample) -> np.ndarray:
    """Return the class group of each future return of a simulated sample (uint8 (K,))."""
    out = np.full(len(sample.output_points), BACKGROUND, np.uint8)
    t_index = sample.output_points[:, 3].astype(np.int64)
    for k, stamp in enumerate(sample.output_stamps_ns):
        rows = np.flatnonzero(t_index == k)
        if len(rows):
            world = transform_points(sample.T_world_ref, sample.output_points[rows, :3])
            out[rows] = labels_from_solids(world, truth.solids_at(int(stamp)))
    return out


class ClassScores:
    """One MetricAccumulator per class and method, fed with each class's rays only."""

    def __init__(self, times_s: Sequence[float], protocol: str, methods: Sequence[str]):
        self.methods = list(methods)
        self.scores = {c: {m: MetricAccumulator(times_s, protocol, chamfer=False)
                           for m in self.methods} for c in CLASSES}
        self.rays = dict.fromkeys(CLASSES, 0)
        self.total = 0
        self.sources: list[LabelSource] = []

    def frames_of(self, bag: str | Path, truth: GroundTruth | None, log: LogOptions | None,
                  grid: GridConfig, reader: BagReader | None = None) -> LogFrames:
        """Return one bag's frames, labelled (``label_source``); remembers the source."""
        self.sources.append(label_source(bag, truth, log, grid, reader))
        return self.sources[-1].frames

    def add(self, sample: Sample, depths: Mapping[str, np.ndarray], grid: Any) -> None:
        """Score one sample of the latest bag: every method's depths, class by class."""
        labels = self.sources[-1].labels(sample)
        if len(labels) != len(sample.output_points):
            raise LabelError(f"{self.sources[-1].bag}: {len(labels)} labels for "
                             f"{len(sample.output_points)} future returns")
        self.total += len(labels)
        for name in CLASSES:
            rows = class_mask(labels, name)
            self.rays[name] += int(rows.sum())
            if not rows.any():
                continue
            part = replace(sample, output_points=sample.output_points[rows], output_labels=None)
            for m in self.methods:
                score_depths(self.scores[name][m], part, np.asarray(depths[m])[rows], grid)

    def report(self) -> dict[str, Any]:
        """Return metrics.json's "by_class": per class its rays and every method's summary."""
        total = self.total
        out: dict[str, Any] = {
            "labels": [s.record() for s in self.sources],
            "chamfer": "not computed per class (ray metrics only)",
            "rays": total}
        for name, (_, description) in CLASSES.items():
            out[name] = {"description": description, "rays": self.rays[name],
                         "share": self.rays[name] / total if total else math.nan,
                         **{m: self.scores[name][m].summary() for m in self.methods}}
        return out


def format_class_tables(by_class: Mapping[str, Any], labels: Mapping[str, str]) -> str:
    """
    Return the Markdown of the class tables: the overview of the means, then one per class.

    ``labels``: table label of each method name (predictors.METHOD_LABELS).
    """
    methods = [m for m in by_class["pedestrian"] if m not in ("description", "rays", "share")]
    names = [labels.get(m, m) for m in methods]
    sources = "; ".join(f"{r['bag']}: {r['labels']}" for r in by_class["labels"])
    head = (["class", "rays", "share"] + [f"L1 (m) {n}" for n in names]
            + [f"AbsRel (%) {n}" for n in names])
    lines = ["", "Per class (`--by-class`): the query rays split by what the real return hit, "
             "the mean over the horizon, same protocol; ray metrics only, Chamfer not computed "
             f"per class. Labels: {sources}.", "",
             "| " + " | ".join(head) + " |", "|" + "|".join(["---"] + ["---:"] * (len(head) - 1))
             + "|"]
    for name in CLASSES:
        row = by_class[name]
        cells = [CLASSES[name][1], str(row["rays"]), _pct(row["share"])]
        cells += [_num(row[m]["mean"]["l1"], 1.0) for m in methods]
        cells += [_num(row[m]["mean"]["absrel"], 100.0) for m in methods]
        lines.append("| " + " | ".join(cells) + " |")
    for name in CLASSES:
        row = by_class[name]
        if not row["rays"]:
            continue
        lines += ["", f"{CLASSES[name][1]} ({row['rays']} rays)", "",
                  format_table({labels.get(m, m): row[m] for m in methods},
                               metrics=CLASS_METRICS)]
    return "\n".join(lines) + "\n"


def _num(value: float | None, scale: float) -> str:
    return "n/a" if value is None or math.isnan(value) else f"{scale * value:.2f}"


def _pct(value: float | None) -> str:
    return "n/a" if value is None or math.isnan(value) else f"{100.0 * value:.1f} %"
