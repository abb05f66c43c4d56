"""Evaluator on a small simulated bag: table, metrics.json shape, PNGs; helpful loading errors."""
from __future__ import annotations

import json
import math

import pytest

from helpers.checkpoints import make_checkpoint
from helpers.configs import tiny_config
from occ_forecast_ros.cli import main as cli_main
from occ_forecast_ros.config import HorizonConfig
from helpers.images import image_is_blank
from occ_forecast_ros.sim.simulate import simulate

METRICS = {"l1", "absrel", "chamfer_near_field", "chamfer"}


# 5 in / 5 out at 0.2 s (the bag is 10 Hz) on a 40 x 40 x 12 grid, narrow network.
SMALL = tiny_config("small", half_width=8.0, z_range=(-2.4, 2.4), n_in=5, n_out=5)


@pytest.fixture(scope="module")
def small_bag(tmp_path_factory):
    path = tmp_path_factory.mktemp("bags") / "small.mcap"
    simulate(path, seed=4, duration_s=2.2, progress=False, azimuth_count=360)
    return path


@pytest.fixture(scope="module")
def small_checkpoint(tmp_path_factory):
    return make_checkpoint(tmp_path_factory.mktemp("ck") / "model.pt", SMALL, density_bias=None)


def test_evaluate_writes_table_json_and_pngs(small_bag, small_checkpoint, tmp_path, capsys):
    out = tmp_path / "eval"
    rc = cli_main(["evaluate", "--checkpoint", str(small_checkpoint), "--out", str(out),
                   "--max-samples", "2", "--plots", "1", "--no-progress", str(small_bag)])
    printed = capsys.readouterr().out
    assert rc == 0, printed
    assert "| horizon (s) |" in printed and "ray tracing (paper)" in printed
    assert "voxel ray tracing" in printed and "escaped (%)" in printed
    report = json.loads((out / "metrics.json").read_text())
    assert report["protocol"] == "paper"
    assert "model + past returns" in printed
    assert report["past_returns"] == {"k": 4, "max_angle_deg": 0.4, "max_range_ratio": 1.5}
    for method in ("model", "model_past", "ray_tracing", "voxel_ray_tracing"):
        for horizon in ("0.2", "0.4", "0.6", "0.8", "1.0"):
            row = report[method][horizon]
            assert METRICS | {"escaped", "rays_escaped", "frames"} <= set(row), row
            assert 0.0 <= row["escaped"] <= 1.0
            assert row["l1"] is not None and math.isfinite(row["l1"]) and row["l1"] >= 0
    assert report["samples"] == 2
    # the simulated bag carries ground truth: occupancy IoU / AP for both methods
    assert {"model", "voxel_ray_tracing"} <= set(report["occupancy"])
    assert (out / "metrics.md").read_text().startswith("2 samples")
    for png in ("bev_0.png", "cloud_0.png"):
        assert (out / png).stat().st_size > 0
        assert not image_is_blank(out / png), png


def test_constant_velocity_poses_and_baseline_only(small_bag, tmp_path):
    out = tmp_path / "base"
    rc = cli_main(["evaluate", "--baseline-only", "--config", str(_yaml(tmp_path)),
                   "--poses", "constant-velocity", "--out", str(out), "--max-samples", "1",
                   "--plots", "0", "--no-progress", str(small_bag)])
    assert rc == 0
    report = json.loads((out / "metrics.json").read_text())
    assert "model" not in report and report["poses"] == "constant-velocity"
    assert report["ray_tracing"]["1.0"]["l1"] is not None
    assert report["voxel_ray_tracing"]["1.0"]["l1"] is not None


def test_pooled_protocol_and_a_bad_protocol(small_bag, tmp_path, capsys):
    out = tmp_path / "pooled"
    args = ["evaluate", "--baseline-only", "--config", str(_yaml(tmp_path)), "--out", str(out),
            "--max-samples", "1", "--plots", "0", "--no-progress", str(small_bag)]
    assert cli_main(args + ["--protocol", "pooled"]) == 0
    pooled = json.loads((out / "metrics.json").read_text())
    assert pooled["protocol"] == "pooled"
    assert (out / "metrics.md").read_text().startswith("1 samples, protocol: pooled")
    assert cli_main(args) == 0
    paper = json.loads((out / "metrics.json").read_text())
    # Same rays, other averaging: the figures differ, the ray counts do not.
    assert paper["ray_tracing"]["mean"]["rays_total"] == pooled["ray_tracing"]["mean"]["rays_total"]
    assert paper["ray_tracing"]["mean"]["absrel"] != pooled["ray_tracing"]["mean"]["absrel"]
    capsys.readouterr()
    with pytest.raises(SystemExit):
        cli_main(args + ["--protocol", "mean"])
    assert "invalid choice: 'mean'" in capsys.readouterr().err


def test_free_space_modes_score_the_same_rays_and_are_recorded(small_bag, small_checkpoint,
                                                               tmp_path, capsys):
    args = ["evaluate", "--checkpoint", str(small_checkpoint), "--max-samples", "1",
            "--plots", "0", "--no-progress", str(small_bag)]
    reports = {}
    for mode, more in (("carve", []), ("keep", ["--no-past-returns"])):
        assert cli_main(args + ["--out", str(tmp_path / mode), "--free-space", mode, *more]) == 0
        reports[mode] = json.loads((tmp_path / mode / "metrics.json").read_text())
        assert reports[mode]["free_space"] == mode
        assert f"free space: {mode}" in (tmp_path / mode / "metrics.md").read_text()
    assert "model_past" in reports["carve"] and "model_past" not in reports["keep"]
    assert reports["keep"]["past_returns"] is None
    carved, kept = reports["carve"]["model"]["mean"], reports["keep"]["model"]["mean"]
    assert carved["rays_total"] == kept["rays_total"]
    # The untrained network leaves density in the space the newest sweep saw through:
    # carving it changes the model's depths.
    assert carved["l1"] != kept["l1"]
    # The baselines do not depend on it.
    assert reports["carve"]["ray_tracing"] == reports["keep"]["ray_tracing"]
    capsys.readouterr()
    with pytest.raises(SystemExit):
        cli_main(args + ["--out", str(tmp_path / "bad"), "--free-space", "cut"])
    assert "invalid choice: 'cut'" in capsys.readouterr().err


def _yaml(tmp_path):
    path = tmp_path / "small.yaml"
    SMALL.save_yaml(path)
    return path


def test_checkpoint_not_matching_the_preset_names_the_field(small_bag, small_checkpoint,
                                                            tmp_path, capsys):
    rc = cli_main(["evaluate", "--checkpoint", str(small_checkpoint), "--preset", "cpu-1s",
                   "--out", str(tmp_path), str(small_bag)])
    err = capsys.readouterr().err
    assert rc == 2
    assert "grid.x_range: [-8.0, 8.0] != [-40.0, 40.0]" in err
    assert str(small_checkpoint) in err


def test_bag_too_short_says_frames_it_has_and_needs(tmp_path, small_checkpoint, capsys):
    short = tmp_path / "short.mcap"
    simulate(short, seed=4, duration_s=0.5, progress=False, azimuth_count=90)
    rc = cli_main(["evaluate", "--checkpoint", str(small_checkpoint), "--out", str(tmp_path / "o"),
                   "--no-progress", str(short)])
    err = capsys.readouterr().err
    assert rc == 2
    assert f"{short}: 5 frames spanning 0.40 s give no sample" in err
    assert "needs 10 frames" in err and "spanning 1.80 s" in err


def test_missing_and_corrupt_checkpoints_name_the_file(small_bag, tmp_path, capsys):
    missing = tmp_path / "nope.pt"
    assert cli_main(["evaluate", "--checkpoint", str(missing), "--out", str(tmp_path),
                     str(small_bag)]) == 2
    assert f"{missing}: no such checkpoint file" in capsys.readouterr().err
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(b"PK\x03\x04 definitely not a checkpoint")
    assert cli_main(["evaluate", "--checkpoint", str(corrupt), "--out", str(tmp_path),
                     str(small_bag)]) == 2
    assert f"{corrupt}: not a readable checkpoint" in capsys.readouterr().err


def test_bag_whose_frame_rate_does_not_fit_the_horizon(small_bag, tmp_path, capsys):
    """A 10 Hz bag against a horizon wanting frames every 0.25 s within 0.01 s."""
    config = SMALL.replace(horizon=HorizonConfig(2, 2, 0.25, 0.25, 0.01))
    path = tmp_path / "quarter.yaml"
    config.save_yaml(path)
    rc = cli_main(["evaluate", "--baseline-only", "--config", str(path), "--out",
                   str(tmp_path / "o"), "--no-progress", str(small_bag)])
    err = capsys.readouterr().err
    assert rc == 2
    assert "frames come every 0.100 s (median), which does not fit those periods" in err


@pytest.mark.parametrize("by_class", [False, True])
def test_each_bag_is_opened_once(small_bag, tmp_path, monkeypatch, by_class):
    """One BagReader a bag gives its ground truth, labels, frames and the worker plan."""
    from occ_forecast_ros.config import load_config
    from occ_forecast_ros.evaluation.evaluate import evaluate
    from occ_forecast_ros.io import bags

    opened: list[str] = []
    real_init = bags.BagReader.__init__

    def counting(self, paths, *args, **kwargs):
        opened.append(str(paths))
        real_init(self, paths, *args, **kwargs)

    monkeypatch.setattr(bags.BagReader, "__init__", counting)
    config = load_config("cpu-1s")
    report = evaluate([small_bag, small_bag], config, tmp_path / "eval", None, n_plots=0,
                      progress=False, max_samples=3, by_class=by_class, workers=0)
    assert report["samples"] == 3
    assert opened == [str(small_bag)] * 2  # once for each time the bag is named
