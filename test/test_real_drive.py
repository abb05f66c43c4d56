"""
`make real-drive` on a few real sweeps: convert, score, fine-tune, score again.

tools/real_drive.py runs each step as the `occ-forecast` command a user would run, on 42
of the 100 real KITTI sweeps of ../shared/data (22 to train on, 20 to score), with one
training step and one scored sample, so that the recipe's plumbing is checked on real
scans in every test run; `make real-drive` runs the same code on the whole drive. The
fine-tuning trains on the real windows (here counted twice) beside simulated bags, with
the height augmentation; simulated bags that are not there, and a bad jitter, are named
before anything runs.
"""
from __future__ import annotations

import json

import pytest

from occ_forecast_ros.sim.simulate import simulate

from helpers.processes import load_tool

STEPS = ["convert train", "convert test", "score shipped", "fine-tune", "score fine-tuned"]


def test_recipe_on_a_few_real_sweeps(shared_data, tmp_path, capsys):
    out = tmp_path / "real-drive"
    sim = tmp_path / "sim.mcap"
    simulate(sim, seed=3, duration_s=2.0, sensor="vlp16", azimuth_count=360, progress=False)
    tool = load_tool("real_drive")
    assert tool.main(["--scans", str(shared_data / "kitti_raw_drive_pcd"), "--out", str(out),
                      "--train", "0:22", "--test", "22:42", "--epochs", "1", "--max-steps", "1",
                      "--max-samples", "1", "--plots", "0", "--beside", str(sim),
                      "--repeat", "2"]) == 0
    report = json.loads((out / "report.json").read_text())
    assert list(report["times_s"]) == STEPS and all(t > 0 for t in report["times_s"].values())
    assert len(list((out / "scans_train").iterdir())) == 22
    assert sorted(p.name for p in (out / "scans_test").iterdir())[0] == "0000000022.pcd"
    for part in ("before", "after"):
        scores = report[part]
        assert scores["samples"] == 1 and scores["protocol"] == "paper"
        for method in ("model", "ray_tracing", "voxel_ray_tracing"):
            assert 0.0 < scores[method]["mean"]["l1"] < 10.0, (part, method)
        log = scores["logs"][0]
        assert log["poses"] == "/odom (nav_msgs/Odometry)"  # written by the odometry
        assert log["mount"]["height_m"] == pytest.approx(1.73, abs=0.1)  # KITTI's mount
    # The fine-tuned model is a different model on the same rays; the baselines are not.
    assert report["before"]["ray_tracing"] == report["after"]["ray_tracing"]
    assert (out / "finetune" / "model.pt").is_file()
    text = (out / "report.md").read_text()
    assert "| shipped `cpu-1s` |" in text and "| fine-tuned |" in text
    assert "heights jittered by up to 0.05 m" in text
    command = next(line for line in capsys.readouterr().out.splitlines()
                   if line.startswith("[fine-tune] occ-forecast train"))
    assert command.split().count(str(out / "train.mcap")) == 2
    assert command.split().count(str(sim)) == 1 and "--height-jitter 0.05" in command
    assert "height_jitter_m: 0.05" in (out / "finetune" / "config.yaml").read_text()


def test_missing_simulated_bags_are_named_before_anything_runs(shared_data, tmp_path):
    tool = load_tool("real_drive")
    with pytest.raises(SystemExit, match=r"--beside: .*nowhere\.mcap not found .*make "
                                         r"train-drives"):
        tool.main(["--scans", str(shared_data / "kitti_raw_drive_pcd"), "--out",
                   str(tmp_path / "out"), "--beside", str(tmp_path / "nowhere.mcap")])
    assert not (tmp_path / "out").exists()
    with pytest.raises(SystemExit, match=r"--height-jitter 2 must be in \[0, 1\] m"):
        tool.main(["--scans", str(shared_data / "kitti_raw_drive_pcd"), "--out",
                   str(tmp_path / "out"), "--beside", "--height-jitter", "2"])
    assert not (tmp_path / "out").exists()
