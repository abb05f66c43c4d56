"""
The per-ray error breakdown (evaluation/breakdown.py) on a hand-built scene.

One future frame seen from O = (0, 0, 1.8) in the level_base frame of the CPU grid
(z = height above the road). Its real returns form seven clusters whose class, range,
occlusion and per-method error are set by construction:

    cluster     where                         class           range      behind
    wall        x = 15, 5 x 15 points         wall-like       10-20 m    3 m (gap)
    vehicle     y = 3, 0.6-1.4 m high         vehicle-like    0-10 m     0
    road_far    z = 0 at x = -25              road, grazing   20-40 m    0
    road_near   z = 0 at x = 3, y = -8        road            0-10 m     none
    clutter     a 3 x 3 x 3 lattice at 2.6 m  clutter         10-20 m    6 m (gap)
    lone        (0, 35, 1)                    few neighbours  20-40 m    in front
    outside     (0, -50, 1.8)                 few neighbours  outside    1.5 m (gap)

A past return is placed along each ray at ``range - behind``. Each method's depth is
the real range plus a per-cluster offset, so its error is |offset| exactly, except the
ray whose real return lies outside the volume: there the clamp puts Q' on the face
y = -40, so a depth of 30 m is 10 m off and one of 60 m (escaped) is 0 m off.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from occ_forecast_ros.cli import main as cli_main
from occ_forecast_ros.config import preset
from occ_forecast_ros.evaluation.breakdown import GROUPINGS, Breakdown
from occ_forecast_ros.evaluation.accumulator import MetricAccumulator
from occ_forecast_ros.core.rays import points_along_rays

REPO = Path(__file__).resolve().parents[1]
GRID = preset("cpu-1s").grid
ORIGIN = np.array([0.0, 0.0, 1.8])


def _cluster_points() -> dict[str, np.ndarray]:
    """Return the real returns of each cluster (reference frame)."""
    def lattice(xs, ys, zs):
        return np.stack(np.meshgrid(xs, ys, zs, indexing="ij"), -1).reshape(-1, 3)

    return {
        "wall": lattice([15.0], np.arange(-0.2, 0.21, 0.1), np.arange(0.6, 3.41, 0.2)),
        "vehicle": lattice(np.arange(4.8, 5.21, 0.1), [3.0], np.arange(0.6, 1.41, 0.2)),
        "road_far": lattice([-25.0, -25.1], [-0.1, 0.0, 0.1], [0.0]),
        "road_near": lattice([3.0, 3.2, 3.4], [-8.0, -7.8], [0.0]),
        "clutter": lattice([-12.0, -11.85, -11.7], [-0.15, 0.0, 0.15], [2.6, 2.75, 2.9]),
        "lone": np.array([[0.0, 35.0, 1.0]]),
        "outside": np.array([[0.0, -50.0, 1.8]]),
    }


#: cluster: (bin per grouping, behind (m) or None, model offset, ray tracing offset).
CLUSTERS = {
    "wall": ({"range": 1, "surface": 3, "geometry": 1, "behind": 2}, 3.0, 0.5, 1.0),
    "vehicle": ({"range": 0, "surface": 2, "geometry": 3, "behind": 0}, 0.0, 2.0, 0.25),
    "road_far": ({"range": 2, "surface": 0, "geometry": 0, "behind": 0}, 0.0, 1.5, -3.0),
    "road_near": ({"range": 0, "surface": 0, "geometry": 3, "behind": 4}, None, 0.1, 0.2),
    "clutter": ({"range": 1, "surface": 4, "geometry": 1, "behind": 3}, 6.0, 1.0, 4.0),
    "lone": ({"range": 2, "surface": 1, "geometry": 3, "behind": 0}, -1.0, 1.0, -2.0),
    "outside": ({"range": 4, "surface": 1, "geometry": 1, "behind": 1}, 1.5, None, None),
}
#: The outside ray's depths and errors (model, ray tracing).
OUTSIDE_DEPTHS = (30.0, 60.0)
OUTSIDE_ERRORS = (10.0, 0.0)


def scene():
    """Return (origins, ends, t_index, depths, past points, per-ray cluster names)."""
    ends, past, names, depth_m, depth_rt = [], [], [], [], []
    for name, pts in _cluster_points().items():
        _, behind, off_m, off_rt = CLUSTERS[name]
        rng = np.linalg.norm(pts - ORIGIN, axis=1)
        d = (pts - ORIGIN) / rng[:, None]
        if behind is not None:
            past.append(ORIGIN + d * (rng - behind)[:, None])
        ends.append(pts)
        names += [name] * len(pts)
        if name == "outside":
            depth_m.append(np.full(len(pts), OUTSIDE_DEPTHS[0]))
            depth_rt.append(np.full(len(pts), OUTSIDE_DEPTHS[1]))
        else:
            depth_m.append(rng + off_m)
            depth_rt.append(rng + off_rt)
    ends = np.concatenate(ends)
    past = np.concatenate(past)
    past = np.concatenate([past, np.zeros((len(past), 1))], axis=1)
    origins = np.broadcast_to(ORIGIN, ends.shape).copy()
    depths = {"model": np.concatenate(depth_m), "ray_tracing": np.concatenate(depth_rt)}
    return origins, ends, np.zeros(len(ends), np.int64), depths, past, np.array(names)


def expected_error(name: str, method: int) -> float:
    """Return the known L1 of a cluster's rays for method 0 (model) or 1 (ray tracing)."""
    if name == "outside":
        return OUTSIDE_ERRORS[method]
    return abs(CLUSTERS[name][2 + method])


def test_bins_counts_and_means_by_hand():
    origins, ends, t_index, depths, past, names = scene()
    bd = Breakdown(GRID, ["model", "ray_tracing"])
    table = bd.add(origins, ends, t_index, depths, past)
    for name, (bins, *_) in CLUSTERS.items():
        rows = names[table.index] == name
        for grouping, expected in bins.items():
            got = table.bins[grouping][rows]
            assert (got == expected).all(), (name, grouping, got)
        for i, m in enumerate(("model", "ray_tracing")):
            np.testing.assert_allclose(table.l1[m][rows], expected_error(name, i), atol=1e-6)
    summary = bd.summary()
    n_all = len(ends)
    assert summary["rays"] == n_all and summary["samples"] == 1
    counts = {name: int((names == name).sum()) for name in CLUSTERS}
    totals = [sum(counts[c] * expected_error(c, i) for c in CLUSTERS) for i in (0, 1)]
    for grouping, (_, labels) in GROUPINGS.items():
        got = summary["groupings"][grouping]["bins"]
        assert [b["bin"] for b in got] == list(labels)
        for j, b in enumerate(got):
            members = [c for c, (bins, *_) in CLUSTERS.items() if bins[grouping] == j]
            n = sum(counts[c] for c in members)
            assert b["rays"] == n, (grouping, b["bin"])
            assert b["share"] == pytest.approx(n / n_all)
            for i, m in enumerate(("model", "ray_tracing")):
                err = sum(counts[c] * expected_error(c, i) for c in members)
                if n:
                    assert b["l1"][m] == pytest.approx(err / n, abs=1e-6), (grouping, j, m)
                    assert b["error_share"][m] == pytest.approx(err / totals[i], abs=1e-6)
                else:
                    assert np.isnan(b["l1"][m])
    escaped = {b["bin"]: b["rays"] for b in summary["groupings"]["escaped_ray_tracing"]["bins"]}
    assert escaped == {"escaped": 1, "inside the volume": n_all - 1, "no prediction": 0}
    assert summary["groupings"]["escaped_model"]["bins"][0]["rays"] == 0


def test_all_rays_row_is_the_paper_l1():
    """Two frames of different sizes: the all-rays mean is the paper's mean over frames."""
    origins, ends, _, depths, past, names = scene()
    t_index = (names == "wall").astype(np.int64)  # frame 1: the wall, frame 0: the rest
    bd = Breakdown(GRID, ["model", "ray_tracing"])
    bd.add(origins, ends, t_index, depths, past)
    summary = bd.summary()
    for m in ("model", "ray_tracing"):
        acc = MetricAccumulator((0.2, 0.4), "paper", chamfer=False)
        acc.add_sample(t_index, origins, ends, points_along_rays(origins, ends, depths[m]),
                       GRID)
        assert summary["l1"][m] == pytest.approx(acc.summary()["mean"]["l1"], rel=1e-9)


def test_subsample_is_deterministic_and_bounded():
    origins, ends, t_index, depths, past, names = scene()
    a = Breakdown(GRID, ["model", "ray_tracing"], max_rays_per_frame=40)
    b = Breakdown(GRID, ["model", "ray_tracing"], max_rays_per_frame=40)
    ta = a.add(origins, ends, t_index, depths, past)
    tb = b.add(origins, ends, t_index, depths, past)
    assert len(ta.index) == 40 and (ta.index == tb.index).all()
    assert json.dumps(a.summary()) == json.dumps(b.summary())
    with pytest.raises(ValueError, match="no depths"):
        a.add(origins, ends, t_index, {"model": depths["model"]}, past)


def test_cli_breakdown_files(tmp_path):
    out = tmp_path / "eval"
    rc = cli_main(["evaluate", "--baseline-only", "--preset", "cpu-1s", "--breakdown",
                   "--max-samples", "1", "--plots", "1", "--no-progress", "--out", str(out),
                   str(REPO / "bags" / "sim_heldout.mcap")])
    assert rc == 0
    for name in ("breakdown.md", "breakdown.json", "breakdown_bev_0.png",
                 "breakdown_scanline_0.png", "metrics.json"):
        assert (out / name).is_file(), name
    data = json.loads((out / "breakdown.json").read_text())
    assert set(data["l1"]) == {"ray_tracing", "voxel_ray_tracing"}
    assert set(data["groupings"]) == set(GROUPINGS) | {"escaped_ray_tracing",
                                                       "escaped_voxel_ray_tracing"}
    for grouping in data["groupings"].values():
        assert sum(b["rays"] for b in grouping["bins"]) == data["rays"]
        shares = [b["error_share"]["ray_tracing"] or 0.0 for b in grouping["bins"]]
        assert sum(shares) == pytest.approx(1.0)
    metrics = json.loads((out / "metrics.json").read_text())
    assert data["l1"]["ray_tracing"] == pytest.approx(metrics["ray_tracing"]["mean"]["l1"],
                                                      rel=0.05)
    text = (out / "breakdown.md").read_text()
    assert "## range of the real return" in text and "ray tracing (paper)" in text
