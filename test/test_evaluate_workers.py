"""
`evaluate` in worker processes: the figures of one process bit for bit, and when it stays in one.

The samples go to workers and come back as per-sample scores merged in sample order
(evaluation/workers.py, scoring.Scores.merge). Compared here with the same evaluation in
this process on one torch thread (each worker's: the network's sums then run in the
same order), every figure of metrics.json must be equal, not close: the ray metrics,
the Chamfer distances, the occupancy scores against ground truth and the breakdown.
"""
from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from helpers.checkpoints import make_checkpoint
from helpers.configs import tiny_config
from occ_forecast_ros.cli import main as cli_main
from occ_forecast_ros.config import ConfigError
from occ_forecast_ros.core.samples import frames_from_bag
from occ_forecast_ros.evaluation.evaluate import bag_samples, evaluate
from occ_forecast_ros.evaluation.workers import (AUTO_MIN_RAYS, AUTO_MIN_SAMPLES, auto_workers,
                                                 expected_samples, plan_workers, usable_cores)
from occ_forecast_ros.learning.checkpoint import load_checkpoint
from occ_forecast_ros.sim.simulate import simulate

SMALL = tiny_config("small", half_width=8.0, z_range=(-2.4, 2.4), n_in=5, n_out=5)


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    path = tmp_path_factory.mktemp("bags") / "small.mcap"
    simulate(path, seed=4, duration_s=2.6, progress=False, azimuth_count=360)
    return path


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    return load_checkpoint(make_checkpoint(tmp_path_factory.mktemp("ck") / "model.pt", SMALL,
                                           density_bias=None)).model


class BrokenNetwork(torch.nn.Module):
    """A network that fails in its forward pass, as a bad checkpoint or engine would."""

    def forward(self, occupancy):
        raise RuntimeError("the network failed on a worker")


def test_workers_give_the_figures_of_one_process(bag, model, tmp_path):
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # a worker's thread count: the network's sums in its order
    try:
        alone = evaluate([bag], SMALL, tmp_path / "alone", model, n_plots=1, progress=False,
                         breakdown=True, max_samples=5, workers=1)
    finally:
        torch.set_num_threads(threads)
    spread = evaluate([bag], SMALL, tmp_path / "workers", model, n_plots=1, progress=False,
                      breakdown=True, max_samples=5, workers=2)
    assert spread["workers"]["processes"] == 2 and spread["workers"]["threads_each"] == 1
    assert alone["workers"]["processes"] == 1
    assert spread["samples"] == alone["samples"] == 5
    assert "occupancy" in spread and "breakdown" in spread  # ground truth; --breakdown
    for report in (alone, spread):
        del report["workers"]
    assert json.dumps(spread, sort_keys=True) == json.dumps(alone, sort_keys=True)
    for name in ("metrics.json", "breakdown.json"):
        a = json.loads((tmp_path / "alone" / name).read_text())
        b = json.loads((tmp_path / "workers" / name).read_text())
        a.pop("workers", None), b.pop("workers", None)
        assert a == b, name
    # the first sample's pictures, drawn by a worker
    for png in ("bev_0.png", "cloud_0.png", "breakdown_bev_0.png"):
        assert (tmp_path / "workers" / png).stat().st_size > 0, png


def test_auto_keeps_small_samples_in_this_process(bag, model, tmp_path):
    report = evaluate([bag], SMALL, tmp_path, model, n_plots=0, progress=False,
                      max_samples=2, workers=0)
    assert report["workers"]["processes"] == 1
    assert f"under {AUTO_MIN_RAYS}" in report["workers"]["note"]


def test_methods_that_need_one_process_keep_it(bag, model, tmp_path):
    report = evaluate([bag], SMALL, tmp_path, model, n_plots=0, progress=False,
                      max_samples=2, by_class=True, workers=2)
    assert report["workers"]["processes"] == 1
    assert "--by-class" in report["workers"]["note"]
    assert "by_class" in report


def test_a_worker_error_reaches_the_caller(bag, tmp_path):
    with pytest.raises(RuntimeError, match="the network failed on a worker"):
        evaluate([bag], SMALL, tmp_path, BrokenNetwork(), n_plots=0, progress=False,
                 workers=2)


def test_bad_worker_counts_are_refused(bag, tmp_path, capsys):
    rc = cli_main(["evaluate", "--baseline-only", "--preset", "cpu-1s", "--out", str(tmp_path),
                   "--workers", "-1", str(bag)])
    assert rc != 0
    assert "--workers -1" in capsys.readouterr().err
    with pytest.raises(ConfigError, match="--workers -2"):
        auto_workers(-2)
    assert auto_workers(0) == min(usable_cores(), 8) and auto_workers(3) == 3


def test_auto_starts_workers_for_many_large_samples_only(bag, tmp_path):
    def sample(rays):
        return SimpleNamespace(output_points=np.zeros((rays, 4), np.float32))

    large, small = sample(AUTO_MIN_RAYS), sample(AUTO_MIN_RAYS - 1)
    plan = plan_workers(0, large, None, "cpu", None, False, 0, expected=AUTO_MIN_SAMPLES)
    assert plan.processes == auto_workers(0) or "one core" in plan.note
    assert plan_workers(0, small, None, "cpu", None, False, 0, expected=100).processes == 1
    few = plan_workers(0, large, None, "cpu", None, False, 0, expected=AUTO_MIN_SAMPLES - 1)
    assert few.processes == 1 and f"under {AUTO_MIN_SAMPLES}" in few.note
    # an explicit count is kept whatever the samples (one sample aside)
    assert plan_workers(3, small, None, "cpu", None, False, 0, expected=1).processes == 3
    assert plan_workers(3, large, None, "cpu", None, False, 1).processes == 1


def test_expected_samples_is_near_the_count(bag):
    frames = frames_from_bag(bag, None, SMALL.grid)
    samples = list(bag_samples(frames, SMALL, "gt", 1))
    estimate = expected_samples(samples[0], [frames.reader], 1, 0)
    assert abs(estimate - len(samples)) <= 2, (estimate, len(samples))
    assert expected_samples(samples[0], [frames.reader], 1, 3) == 3  # --max-samples caps it


def test_workers_read_no_bag(bag, model, tmp_path):
    """A worker gets each sample with its ground truth: the bag may be gone by then."""
    import shutil

    from occ_forecast_ros.evaluation.groundtruth import ground_truth_of
    from occ_forecast_ros.evaluation.workers import WorkerSetup, score_in_workers

    copy = tmp_path / "copy.mcap"
    shutil.copy(bag, copy)
    truth = ground_truth_of(copy)
    samples = list(bag_samples(frames_from_bag(copy, grid=SMALL.grid), SMALL, "gt", 1))[:2]
    window = truth.window(samples[0].output_stamps_ns)
    assert sorted(window.frames) == sorted(int(s) for s in samples[0].output_stamps_ns)
    assert np.array_equal(window.future_occupancy(samples[0], SMALL.grid),
                          truth.future_occupancy(samples[0], SMALL.grid))
    copy.unlink()
    setup = WorkerSetup(SMALL, WorkerSetup.pack_model(model), "fp32", "median", "carve", True,
                        "paper", False, tmp_path / "out", 0)
    scores = list(score_in_workers(((s, truth) for s in samples), setup, 2))
    assert [s.occupancy.samples for s in scores] == [1, 1]  # scored against the truth
