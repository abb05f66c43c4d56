"""
How well KISS-ICP LiDAR odometry (estimation/lidar_odometry.py) finds the poses of a log.

    .venv/bin/python tools/measure_odometry.py [--duration 20] [--worlds street mixed]
        [--sensors vlp16 vlp32c hdl64e] [--seeds 0 1] [--azimuth-count 900]
        [--kitti ../shared/data/kitti_odometry_seq00] [--work runs/measure-odometry]

(a) Simulated drives (sim/simulate.py), whose poses are exact. For each drive, with both
LiDAR trajectories moved so that they share the first pose: the translation error per
frame (mean, max; the largest horizontal one), the rotation and heading errors (max),
the final position error over the path length (drift, m per 100 m), the same from 1 s on
(both trajectories re-anchored at frame 10: the start-up left out), and KITTI's relative
errors over 100-800 m segments (kiss_icp.metrics.sequence_error) where the path is long
enough.
(b) The KITTI odometry scans against their ground truth (approximate: shared data
README): the length and heading change of every step from each, the heading error.

Prints Markdown tables (and the machine). Simulated bags are kept under --work, so a
second run only repeats the odometry.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from kiss_icp.metrics import sequence_error

from occ_forecast_ros.convert import kitti
from occ_forecast_ros.estimation.lidar_odometry import lidar_poses
from occ_forecast_ros.io.bags import BagReader
from occ_forecast_ros.io.transforms import invert, rotation_log
from occ_forecast_ros.sim.simulate import simulate

REPO = Path(__file__).resolve().parents[1]
DEFAULT_KITTI = REPO.parent / "shared" / "data" / "kitti_odometry_seq00"
START_UP_FRAMES = 10  # "from 1 s on" at 10 Hz


def machine() -> str:
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.partition(":")[2].strip()
    return "unknown CPU"


def rotation_deg(A: np.ndarray, B: np.ndarray) -> float:
    """Angle (deg) of the rotation from A's to B's orientation."""
    return float(np.degrees(np.linalg.norm(rotation_log(A[:3, :3].T @ B[:3, :3]))))


def heading_deg(T: np.ndarray) -> np.ndarray:
    return np.degrees(np.arctan2(T[..., 1, 0], T[..., 0, 0]))


def angle_deg(a) -> np.ndarray:
    """Angles (deg) wrapped to [-180, 180)."""
    return (np.asarray(a) + 180.0) % 360.0 - 180.0


def drift_per_100m(true: np.ndarray, est: np.ndarray) -> tuple[float, float]:
    """Return (final position error over the path length * 100, path length m)."""
    path = float(np.linalg.norm(np.diff(true[:, :3, 3], axis=0), axis=1).sum())
    return 100.0 * float(np.linalg.norm(est[-1, :3, 3] - true[-1, :3, 3])) / path, path


def simulated_drive(work: Path, world: str, sensor: str, seed: int, duration_s: float,
                    azimuth_count: int) -> dict:
    """Simulate (or reuse) one drive, run the odometry on it, score it."""
    bag = work / f"{world}_{sensor}_az{azimuth_count}_{duration_s:g}s_seed{seed}.mcap"
    if not bag.exists():
        simulate(bag, seed=seed, duration_s=duration_s, sensor=sensor,
                 azimuth_count=azimuth_count, world=world, progress=False)
    frames = list(BagReader(bag).frames())
    true = invert(frames[0].T_world_sensor) @ np.array([f.T_world_sensor for f in frames])
    t0 = time.perf_counter()
    est = lidar_poses([f.points for f in frames])
    seconds = time.perf_counter() - t0
    error = np.linalg.norm(est[:, :3, 3] - true[:, :3, 3], axis=1)
    drift, path = drift_per_100m(true, est)
    k0 = START_UP_FRAMES
    late_drift, _ = drift_per_100m(invert(true[k0]) @ true[k0:], invert(est[k0]) @ est[k0:])
    if path >= 100.0:
        kitti_t, kitti_r = sequence_error(list(true), list(est))
    else:
        kitti_t = kitti_r = float("nan")
    return {"world": world, "sensor": sensor, "seed": seed, "frames": len(frames),
            "points": float(np.mean([len(f.points) for f in frames])), "path_m": path,
            "mean_m": float(error.mean()), "max_m": float(error.max()),
            "max_xy_m": float(np.linalg.norm(est[:, :2, 3] - true[:, :2, 3], axis=1).max()),
            "at_1s_m": float(error[min(k0, len(error) - 1)]),
            "rot_deg": max(rotation_deg(t, e) for t, e in zip(true, est)),
            "heading_deg": float(np.abs(angle_deg(heading_deg(est) - heading_deg(true))).max()),
            "drift": drift, "late_drift": late_drift, "kitti_t": kitti_t,
            "kitti_r": kitti_r * 100.0, "ms": 1000.0 * seconds / len(frames)}


def kitti_steps(folder: Path) -> list[dict]:
    scans = [kitti.read_scan(p)[:, :3] for p in sorted((folder / "velodyne").glob("*.bin"))]
    truth = kitti.lidar_poses(kitti.read_poses(folder / "poses.txt")[:len(scans)],
                              kitti.read_calib_tr(folder / "calib.txt"))
    truth = invert(truth[0]) @ truth
    t0 = time.perf_counter()
    est = lidar_poses(scans)
    seconds = time.perf_counter() - t0
    heading, true_heading = heading_deg(est), heading_deg(truth)
    rows = []
    for k in range(1, len(scans)):
        st, se = truth[k, :3, 3] - truth[k - 1, :3, 3], est[k, :3, 3] - est[k - 1, :3, 3]
        cos = float(st @ se / np.linalg.norm(st) / np.linalg.norm(se))
        rows.append({"step": f"{k - 1} -> {k}", "true_m": float(np.linalg.norm(st)),
                     "est_m": float(np.linalg.norm(se)),
                     "true_turn": float(angle_deg(true_heading[k] - true_heading[k - 1])),
                     "est_turn": float(angle_deg(heading[k] - heading[k - 1])),
                     "heading_error": float(angle_deg(heading[k] - true_heading[k])),
                     "direction": float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))),
                     "ms": 1000.0 * seconds / len(scans)})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=20.0, help="seconds per drive")
    parser.add_argument("--worlds", nargs="+", default=["street", "mixed"])
    parser.add_argument("--sensors", nargs="+", default=["vlp16", "vlp32c", "hdl64e"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1])
    parser.add_argument("--azimuth-count", type=int, default=900,
                        help="firings per revolution of every sensor (default 900: 0.4 deg)")
    parser.add_argument("--kitti", type=Path, default=DEFAULT_KITTI)
    parser.add_argument("--work", type=Path, default=REPO / "runs" / "measure-odometry")
    args = parser.parse_args()
    args.work.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()

    print(f"Machine: {machine()}; KISS-ICP defaults (voxel = max range / 100 = 1 m), one "
          "thread.\n")
    print(f"(a) Simulated drives, {args.duration:g} s at 10 Hz, {args.azimuth_count} firings "
          "per revolution; errors of the LiDAR pose, the trajectories sharing their first "
          "pose.\n")
    print("| world | sensor | seed | returns/sweep | path (m) | mean error (m) | max error (m) "
          "| max horizontal error (m) | error at 1 s (m) | max rotation error (deg) "
          "| max heading error (deg) | drift (m/100 m) | drift from 1 s on (m/100 m) "
          "| KITTI t_rel (%) | KITTI r_rel (deg/100 m) | ms/sweep |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for world in args.worlds:
        for sensor in args.sensors:
            for seed in args.seeds:
                r = simulated_drive(args.work, world, sensor, seed, args.duration,
                                    args.azimuth_count)
                print(f"| {r['world']} | {r['sensor']} | {r['seed']} | {r['points']:,.0f} "
                      f"| {r['path_m']:.0f} | {r['mean_m']:.2f} | {r['max_m']:.2f} "
                      f"| {r['max_xy_m']:.2f} "
                      f"| {r['at_1s_m']:.2f} | {r['rot_deg']:.2f} | {r['heading_deg']:.2f} "
                      f"| {r['drift']:.2f} "
                      f"| {r['late_drift']:.2f} | {r['kitti_t']:.2f} | {r['kitti_r']:.3f} "
                      f"| {r['ms']:.0f} |", flush=True)

    rows = kitti_steps(args.kitti)
    print(f"\n(b) KITTI odometry {args.kitti.name}, {len(rows) + 1} scans against poses.txt "
          f"(approximate), {rows[0]['ms']:.0f} ms/scan.\n")
    print("| step | ground truth (m) | KISS-ICP (m) | turn, ground truth (deg) "
          "| turn, KISS-ICP (deg) | heading error (deg) | step direction error (deg) |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['step']} | {r['true_m']:.3f} | {r['est_m']:.3f} | {r['true_turn']:.3f} "
              f"| {r['est_turn']:.3f} | {r['heading_error']:.3f} | {r['direction']:.1f} |")
    print(f"\n{time.perf_counter() - t_start:.0f} s in all")


if __name__ == "__main__":
    main()
