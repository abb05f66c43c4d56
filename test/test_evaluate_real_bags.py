"""`occ-forecast evaluate` on bags converted from the real KITTI and Argoverse 2 samples."""
from __future__ import annotations

import json
import math
from pathlib import Path

from helpers.checkpoints import make_checkpoint
from helpers.configs import tiny_config
from occ_forecast_ros.io.bags import BagWriter
from occ_forecast_ros.cli import main as cli_main
from occ_forecast_ros.config import Config, GridConfig
from occ_forecast_ros.convert.argoverse2 import convert_argoverse2
from occ_forecast_ros.convert.kitti import (convert_kitti, lidar_poses, read_calib_tr, read_poses,
                                            read_scan)

# The samples hold 6 KITTI scans and 2 AV2 sweeps at 10 Hz: short horizons at 0.1 s.
GRID = GridConfig((-32.0, 32.0), (-32.0, 32.0), (-3.2, 3.2), 0.4)


def config(n_in: int, n_out: int) -> Config:
    return tiny_config(f"real-{n_in}-{n_out}", grid=GRID, n_in=n_in, n_out=n_out, period=0.1)


def evaluate(args: list[str], capsys) -> dict:
    rc = cli_main(["evaluate", "--no-progress", "--plots", "1", *args])
    printed = capsys.readouterr().out
    assert rc == 0, printed
    assert "| horizon (s) |" in printed
    out = args[args.index("--out") + 1]
    report = json.loads((Path(out) / "metrics.json").read_text())
    assert "occupancy" not in report  # real logs carry no ground truth: no error, no table
    return report


def test_evaluate_on_converted_kitti(kitti_dir, tmp_path, capsys):
    bag = tmp_path / "kitti.mcap"
    assert convert_kitti(kitti_dir, bag, progress=False) == 6
    cfg = config(2, 2)
    cfg.save_yaml(tmp_path / "cfg.yaml")
    make_checkpoint(tmp_path / "model.pt", cfg, density_bias=None)

    report = evaluate(["--checkpoint", str(tmp_path / "model.pt"),
                       "--config", str(tmp_path / "cfg.yaml"),
                       "--out", str(tmp_path / "eval"), str(bag)], capsys)
    # 6 scans, 2 in / 2 out: t0 = scans 1, 2, 3.
    assert report["samples"] == 3
    # Samples of 2 real scans (about 240k returns) but only 3 of them: scored here, since
    # workers would start slower than these score (--workers 0, workers.plan_workers)
    assert report["workers"]["processes"] == 1
    assert "about 2 samples, under 8" in report["workers"]["note"], report["workers"]
    for method in ("model", "ray_tracing", "voxel_ray_tracing"):
        for horizon in ("0.1", "0.2"):
            row = report[method][horizon]
            assert all(math.isfinite(row[k]) and row[k] >= 0
                       for k in ("l1", "absrel", "chamfer_near_field", "chamfer")), row
    # Aggregated past returns predict the next real scans well (a street seen 0.1 s apart).
    assert report["ray_tracing"]["0.1"]["l1"] < 2.0
    assert report["voxel_ray_tracing"]["0.1"]["l1"] < 2.5
    assert (tmp_path / "eval" / "bev_0.png").stat().st_size > 0


def test_evaluate_baseline_on_converted_argoverse2(shared_data, tmp_path, capsys):
    bag = tmp_path / "av2.mcap"
    assert convert_argoverse2(shared_data / "argoverse2_sensor_log", bag, progress=False) == 2
    config(1, 1).save_yaml(tmp_path / "cfg.yaml")
    report = evaluate(["--baseline-only", "--config", str(tmp_path / "cfg.yaml"),
                       "--out", str(tmp_path / "eval"), str(bag)], capsys)
    assert report["samples"] == 1
    row = report["voxel_ray_tracing"]["0.1"]
    # The ego barely moves between the two sweeps, so the voxel baseline's error is the
    # 0.4 m voxels' own (grazing ground rays stop in the first ground voxel they cross).
    # A wrong frame or pose is tens of metres.
    assert math.isfinite(row["l1"]) and row["l1"] < 3.0
    assert row["absrel"] < 0.15
    assert row["chamfer_near_field"] < 1.0
    # The paper's baseline has no voxels: the same sweep seen 7 cm later is nearly exact.
    paper = report["ray_tracing"]["0.1"]
    assert paper["l1"] < 0.5 * row["l1"] and paper["absrel"] < 0.05


def test_paper_baseline_on_a_2hz_drive_with_irregular_spacing(kitti_dir, tmp_path, capsys):
    """
    The six real KITTI scans restamped as a 2 Hz log, scored by `evaluate --baseline-only`.

    The frames come 0.45-0.54 s apart (as keyframes do), scored with the nuScenes preset
    (paper grid, 2 in / 2 out at 0.5 s, 0.1 s tolerance).
    """
    stamps_s = [0.0, 0.50, 1.04, 1.49, 2.02, 2.50]
    poses = lidar_poses(read_poses(kitti_dir / "poses.txt")[:6],
                        read_calib_tr(kitti_dir / "calib.txt"))
    bag_path = tmp_path / "kitti_2hz.mcap"
    with BagWriter(bag_path) as bag:
        for i, t in enumerate(stamps_s):
            stamp = 1_000_000_000 + int(t * 1e9)
            bag.write_odometry("/odom", stamp, poses[i])
            pts = read_scan(kitti_dir / "velodyne" / f"{i:06d}.bin")[:, :3]
            bag.write_cloud("/points", stamp, "base_link", {"xyz": pts})
    report = evaluate(["--baseline-only", "--preset", "nuscenes-1s", "--out",
                       str(tmp_path / "eval"), str(bag_path)], capsys)
    # t0 = 0.50, 1.04 and 1.49 s find their frames within the tolerance.
    assert report["samples"] == 3 and report["protocol"] == "paper"
    paper, voxel = report["ray_tracing"]["mean"], report["voxel_ray_tracing"]["mean"]
    assert paper["frames"] == 6
    # A real street 0.9 m per frame: the paper's baseline about 1 m, the voxel one worse.
    assert 0.3 < paper["l1"] < 3.0 and paper["absrel"] < 0.15, paper
    assert paper["l1"] < voxel["l1"]
