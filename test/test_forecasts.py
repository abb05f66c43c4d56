"""
evaluate --forecasts: another method's point clouds scored on the query rays.

The exactness check: the paper's ray-tracing baseline predicts, for each query ray, the
range of the aggregated past return nearest in angle; the authors score point-cloud
forecasters with that same interpolation. So the aggregated past clouds written out as
forecasts, half of them in the world frame and half in the LiDAR frame of their future
time, must score the ``ray_tracing`` figures. The frame transforms round in float64
(about 1e-14 m here), so the per-ray depths are compared to 1e-9 m and the figures to a
relative 1e-9, with every count identical; a cloud placed in the wrong frame moves
depths by metres.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from helpers.bags import T_base_lidar, write_street_bag
from helpers.configs import tiny_config
from helpers.poses import rot_x, rot_z
from occ_forecast_ros.cli import main as cli_main
from occ_forecast_ros.core.samples import frames_from_bag
from occ_forecast_ros.evaluation.baseline import nearest_angle_depths, nearest_angle_ranges
from occ_forecast_ros.evaluation.evaluate import bag_samples
from occ_forecast_ros.evaluation.forecasts import (ForecastError, ForecastPredictor,
                                                   ForecastWriter, forecast_predictors,
                                                   forecast_topic)
from occ_forecast_ros.io.bags import BagWriter
from occ_forecast_ros.io.transforms import invert, make_transform, transform_points

# 3 in / 2 out at 0.2 s on a 10 Hz street drive: 4 samples from 12 sweeps.
CONFIG = tiny_config("forecasts", half_width=8.0, z_range=(-2.4, 2.4), n_in=3, n_out=2)
LIDAR = "lidar"


@pytest.fixture(scope="module")
def street(tmp_path_factory):
    """Write a street drive, its LiDAR yawed and tilted on the car; return it and its samples."""
    path = tmp_path_factory.mktemp("street") / "street.mcap"
    mount = make_transform(R=rot_z(0.5) @ rot_x(0.05), t=T_base_lidar()[:3, 3])
    write_street_bag(path, n_frames=12, lidar_frame=LIDAR, mount=[("base_link", LIDAR, mount)])
    samples = list(bag_samples(frames_from_bag(path, None, CONFIG.grid), CONFIG, "gt", 1))
    assert len(samples) == 4 and samples[0].frame_id == LIDAR
    return path, samples


def past_cloud(sample, k, frame):
    """Return the aggregated past returns (the baseline's prediction) in ``frame`` at step k."""
    past = sample.input_points[:, :3].astype(np.float64)
    if frame == "odom":
        return transform_points(sample.T_world_ref, past)
    return transform_points(invert(sample.T_ref_output[k]), past)


def write_past_clouds(path, samples, skip=(), frame_of=None, extra=None, **writer):
    """Write every sample's past cloud as its forecast for every step, except (i, k) in skip."""
    frame_of = frame_of or (lambda i: "odom" if i % 2 else LIDAR)
    with ForecastWriter(path, **writer) as w:
        for i, s in enumerate(samples):
            for k in range(s.n_output):
                if (i, k) in skip:
                    continue
                pts = past_cloud(s, k, frame_of(i))
                conf = None
                if extra is not None:
                    pts, conf = extra(pts)
                w.write(s.stamp_ns, s.output_stamps_ns[k], pts, frame_of(i), conf)
    return path


@pytest.fixture(scope="module")
def past_bag(street, tmp_path_factory):
    return write_past_clouds(tmp_path_factory.mktemp("fc") / "past.mcap", street[1])


def test_past_clouds_as_forecasts_give_the_ray_tracing_depths(street, past_bag):
    _, samples = street
    predictor = ForecastPredictor(past_bag, CONFIG.horizon)
    for s in samples:
        got, want = predictor.predict(s).depth, nearest_angle_depths(s)
        assert np.array_equal(np.isnan(got), np.isnan(want))
        assert np.nanmax(np.abs(got - want)) < 1e-9
    record = predictor.record()
    assert record["frames"] == {"odom": 4, LIDAR: 4}
    assert record["t0s_scored"] == 4 and record["t0s_unused"] == 0


def test_a_cloud_in_the_wrong_frame_does_not_match(street, tmp_path):
    # The control: LiDAR-frame points labelled odom land metres away.
    _, samples = street
    path = tmp_path / "wrong.mcap"
    with ForecastWriter(path) as w:
        s = samples[0]
        for k in range(s.n_output):
            w.write(s.stamp_ns, s.output_stamps_ns[k], past_cloud(s, k, LIDAR), "odom")
    got = ForecastPredictor(path, CONFIG.horizon).predict(s).depth
    assert np.nanmedian(np.abs(got - nearest_angle_depths(s))) > 0.5


def test_cli_scores_the_forecasts_beside_the_baselines(street, past_bag, tmp_path, capsys):
    bag, samples = street
    config = tmp_path / "forecasts.yaml"
    CONFIG.save_yaml(config)
    out = tmp_path / "eval"
    rc = cli_main(["evaluate", "--baseline-only", "--config", str(config), "--out", str(out),
                   "--forecasts", f"past={past_bag}", "--plots", "0", "--no-progress", str(bag)])
    printed = capsys.readouterr().out
    assert rc == 0, printed
    report = json.loads((out / "metrics.json").read_text())
    assert report["samples"] == 4
    for horizon in ("0.2", "0.4", "mean"):
        mine, paper = report["past"][horizon], report["ray_tracing"][horizon]
        assert set(mine) == set(paper)
        for key, value in paper.items():
            if isinstance(value, int):
                assert mine[key] == value, (horizon, key)
            else:
                assert math.isclose(mine[key], value, rel_tol=1e-9, abs_tol=1e-12), (horizon, key)
    assert report["past"]["mean"]["rays_no_prediction"] == 0
    assert report["forecasts"]["past"]["clouds"] == 8
    assert "| horizon (s) |" in printed and " past |" in printed
    assert "- past: forecasts from" in (out / "metrics.md").read_text()


def test_nan_points_are_dropped_and_counted(street, tmp_path):
    _, samples = street

    def with_nans(pts):
        bad = np.full((7, 3), np.nan)
        bad[3] = [np.inf, 0.0, 0.0]
        return np.concatenate([pts, bad]), None

    path = write_past_clouds(tmp_path / "nan.mcap", samples, extra=with_nans)
    predictor = ForecastPredictor(path, CONFIG.horizon)
    s = samples[1]
    assert np.nanmax(np.abs(predictor.predict(s).depth - nearest_angle_depths(s))) < 1e-9
    record = predictor.record()
    assert record["points_not_finite"] == 7 * s.n_output
    assert "14 not finite (dropped)" in record["note"]


def confidence_of(n):
    """Return a confidence per point that depends on its index only; NaN for every 50th."""
    conf = ((np.arange(n) * 37) % 100 / 100.0).astype(np.float32)
    conf[::50] = np.nan  # no confidence: never passes the filter
    return conf


def test_min_confidence_drops_points_before_the_fit(street, tmp_path):
    _, samples = street
    path = write_past_clouds(tmp_path / "conf.mcap", samples,
                             extra=lambda pts: (pts, confidence_of(len(pts))))
    s = samples[2]
    keep = confidence_of(len(s.input_points)) >= 0.05
    predictor = ForecastPredictor(path, CONFIG.horizon, min_confidence=0.05)
    got = predictor.predict(s).depth
    _, ends, t_index = s.output_rays()
    for k in range(s.n_output):
        rays = t_index == k
        want = nearest_angle_ranges(s.input_points[keep, :3], s.output_origins[k], ends[rays])
        assert np.nanmax(np.abs(got[rays] - want)) < 1e-9
    assert predictor.record()["points_below_confidence"] == s.n_output * int((~keep).sum())
    assert (~keep).sum() > len(keep) // 20
    # Unfiltered, every point counts: the baseline's depths.
    unfiltered = ForecastPredictor(path, CONFIG.horizon).predict(s).depth
    assert np.nanmax(np.abs(unfiltered - nearest_angle_depths(s))) < 1e-9


def test_min_confidence_needs_the_field(street, past_bag):
    _, samples = street
    with pytest.raises(ForecastError, match="no 'confidence' field, which --min-confidence"):
        ForecastPredictor(past_bag, CONFIG.horizon, min_confidence=0.05).predict(samples[0])


def test_a_missing_future_time_is_an_error_naming_it(street, tmp_path, capsys):
    bag, samples = street
    path = write_past_clouds(tmp_path / "gap.mcap", samples, skip={(1, 1)})
    missing = samples[1].output_stamps_ns[1]
    config = tmp_path / "forecasts.yaml"
    CONFIG.save_yaml(config)
    rc = cli_main(["evaluate", "--baseline-only", "--config", str(config), "--out",
                   str(tmp_path / "eval"), "--forecasts", str(path), "--plots", "0",
                   "--no-progress", str(bag)])
    err = capsys.readouterr().err
    assert rc == 2
    assert f"occ-forecast evaluate: error: {path}: the forecast made at t0 = " \
           f"{samples[1].stamp_ns} ns lacks 1 of its 2 future times: no cloud stamped " \
           f"{missing}" in err


def test_a_missing_t0_is_an_error_naming_it(street, tmp_path):
    _, samples = street
    path = write_past_clouds(tmp_path / "late.mcap", samples, skip={(0, 0), (0, 1)})
    with pytest.raises(ForecastError) as info:
        ForecastPredictor(path, CONFIG.horizon).predict(samples[0])
    msg = str(info.value)
    assert f"no forecast made at t0 = {samples[0].stamp_ns} ns" in msg
    assert f"the forecasts hold 3 t0s from {samples[1].stamp_ns}" in msg
    assert forecast_topic(samples[0].stamp_ns) in msg


def test_an_unknown_frame_is_an_error_naming_it(street, tmp_path):
    _, samples = street
    path = write_past_clouds(tmp_path / "map.mcap", samples[:1], frame_of=lambda i: "map")
    with pytest.raises(ForecastError, match="frame_id 'map' is neither the world frame 'odom' "
                                            r"\(--odom-frame\) or the LiDAR frame 'lidar'"):
        ForecastPredictor(path, CONFIG.horizon).predict(samples[0])
    # The same clouds with --odom-frame map: accepted as world-frame points.
    depth = ForecastPredictor(path, CONFIG.horizon, world_frame="map").predict(samples[0]).depth
    assert np.isfinite(depth).any()


def test_stamps_match_the_real_or_the_nominal_future_time(street, tmp_path):
    _, samples = street
    s = samples[0]
    offsets = CONFIG.horizon.output_offsets_ns
    # t0 through float seconds, as exporters often keep it (off by up to a microsecond),
    # and the nominal future times t0 + k * period instead of the real sweeps' stamps.
    t0 = int(float(s.stamp_ns * 1e-9) * 1e9)
    for name, stamps in (("nominal", [t0 + o for o in offsets]),
                         ("stray", [t0 + o for o in offsets] + [t0 + 10 * offsets[0]])):
        path = tmp_path / f"{name}.mcap"
        with ForecastWriter(path) as w:
            for k, stamp in enumerate(stamps):
                w.write(t0, stamp, past_cloud(s, min(k, 1), "odom"), "odom")
        predictor = ForecastPredictor(path, CONFIG.horizon)
        if name == "nominal":
            assert np.nanmax(np.abs(predictor.predict(s).depth - nearest_angle_depths(s))) < 1e-9
        else:
            with pytest.raises(ForecastError, match=f"stamp {stamps[-1]} matches no future time "
                                                    f"of the sample at t0 = {s.stamp_ns} ns"):
                predictor.predict(s)


def test_bad_topics_names_and_folders(street, past_bag, tmp_path):
    _, samples = street
    s = samples[0]
    plain = tmp_path / "plain.mcap"
    with BagWriter(plain) as bag:
        bag.write_cloud("/points", s.stamp_ns, "odom", {"xyz": np.zeros((3, 3), np.float32)})
    with pytest.raises(ForecastError, match="topic '/points' does not name the t0"):
        ForecastPredictor(plain, CONFIG.horizon)
    with pytest.raises(ForecastError, match="no such forecast bag or folder"):
        ForecastPredictor(tmp_path / "nothing.mcap", CONFIG.horizon)
    with pytest.raises(ForecastError, match="the name 'ray_tracing' is a key of metrics.json"):
        forecast_predictors([f"ray_tracing={past_bag}"], CONFIG.horizon)
    with pytest.raises(ForecastError, match="'a' already names another --forecasts"):
        forecast_predictors([f"a={past_bag}", f"a={past_bag}"], CONFIG.horizon)
    (tmp_path / "empty").mkdir()
    with pytest.raises(ForecastError, match="no frame_id.txt"):
        ForecastPredictor(tmp_path / "empty", CONFIG.horizon)


def test_folder_format_reads_like_the_bag(street, tmp_path):
    _, samples = street
    folder = write_past_clouds(tmp_path / "folder", samples[:2], frame_of=lambda i: "odom",
                               folder=True)
    assert (folder / "frame_id.txt").read_text().strip() == "odom"
    assert (folder / f"t0_{samples[0].stamp_ns}" / f"t_{samples[0].output_stamps_ns[1]}.npy"
            ).is_file()
    predictor = ForecastPredictor(folder, CONFIG.horizon)
    for s in samples[:2]:
        assert np.nanmax(np.abs(predictor.predict(s).depth - nearest_angle_depths(s))) < 1e-9
    np.save(folder / f"t0_{samples[0].stamp_ns}" / "t_12.npy", np.zeros((4, 2)))
    with pytest.raises(ForecastError, match=r"t_12.npy: expected an \(N, 3\) or \(N, 4\) float"):
        ForecastPredictor(folder, CONFIG.horizon).predict(samples[0])


def test_mesh_surface_through_the_baseline_points(street, tmp_path):
    # The baseline's per-ray points P as the forecast: the mesh fit gives back their depths
    # where the query ray passes through its own point (most rays; the z-buffer keeps the
    # nearest point of a pixel, so a few take a neighbour's surface).
    _, samples = street
    s = samples[3]
    origins, ends, t_index = s.output_rays()
    depth = nearest_angle_depths(s)
    unit = (ends - origins) / np.linalg.norm(ends - origins, axis=1, keepdims=True)
    points = origins + depth[:, None] * unit
    path = tmp_path / "rays.mcap"
    with ForecastWriter(path) as w:
        for k in range(s.n_output):
            w.write(s.stamp_ns, s.output_stamps_ns[k],
                    transform_points(s.T_world_ref, points[t_index == k]), "odom")
    got = ForecastPredictor(path, CONFIG.horizon, surface="mesh").predict(s).depth
    err = np.abs(got - depth)
    assert np.isfinite(got).mean() > 0.99
    assert np.nanmedian(err) < 1e-6 and np.nanmean(err < 1e-3) > 0.8


def test_min_confidence_without_forecasts_is_refused(street, tmp_path, capsys):
    bag, _ = street
    rc = cli_main(["evaluate", "--baseline-only", "--preset", "cpu-1s", "--out", str(tmp_path),
                   "--min-confidence", "0.05", str(bag)])
    assert rc == 2
    assert "error: --min-confidence filters the points of --forecasts; none given" in \
        capsys.readouterr().err


def test_duplicates_and_stray_files_are_errors(street, tmp_path):
    _, samples = street
    s = samples[0]
    cloud = past_cloud(s, 0, "odom")
    twice = tmp_path / "twice.mcap"
    with ForecastWriter(twice) as w:
        w.write(s.stamp_ns, s.output_stamps_ns[0], cloud, "odom")
        w.write(s.stamp_ns, s.output_stamps_ns[0] + 1000, cloud, "odom")
    with pytest.raises(ForecastError, match=f"a second forecast for the future time "
                                            f"{s.output_stamps_ns[0]} ns of t0 = {s.stamp_ns}"):
        ForecastPredictor(twice, CONFIG.horizon).predict(s)
    two_methods = tmp_path / "two.mcap"
    with BagWriter(two_methods) as bag:
        for namespace in ("/a", "/b"):
            bag.write_cloud(forecast_topic(s.stamp_ns, namespace), s.output_stamps_ns[0], "odom",
                            {"xyz": cloud[:5].astype(np.float32)})
    with pytest.raises(ForecastError, match=f"topics '/a/t0_{s.stamp_ns}' and '/b/t0_"
                                            f"{s.stamp_ns}' both hold forecasts"):
        ForecastPredictor(two_methods, CONFIG.horizon)
    ros1 = tmp_path / "old.bag"
    ros1.write_bytes(b"")
    with pytest.raises(ForecastError, match=r"old.bag: forecasts are a rosbag2 .* not '.bag'"):
        ForecastPredictor(ros1, CONFIG.horizon)
    folder = write_past_clouds(tmp_path / "folder", samples[:1], frame_of=lambda i: "odom",
                               folder=True)
    (folder / "notes.txt").write_text("exported by hand\n")
    with pytest.raises(ForecastError, match=r"notes.txt: not a forecast folder t0_<t0"):
        ForecastPredictor(folder, CONFIG.horizon)
