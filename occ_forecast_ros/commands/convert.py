"""
`occ-forecast convert kitti|nuscenes|argoverse2|pcd SOURCE --out BAG`: logs to rosbag2.

SOURCE is a dataset log (KITTI odometry, nuScenes, Argoverse 2) or a folder of scans
(`pcd`: .pcd or KITTI .bin sweeps, one per file, with an optional pose file). Every
converter writes the simulator's topics (/points, /odom, /tf, /tf_static) in ROS axes
(x forward, y left, z up); see each module's docstring for its frames.
"""
from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    subs = parser.add_subparsers(dest="dataset", metavar="DATASET", required=True)

    def common(sub: argparse.ArgumentParser) -> None:
        sub.add_argument("--out", required=True, metavar="BAG",
                         help="output rosbag2 folder, or a path ending in .mcap for one mcap file")
        sub.add_argument("--overwrite", action="store_true", help="replace an existing bag")
        sub.add_argument("--quiet", action="store_true", help="no progress bar")

    kitti = subs.add_parser("kitti", help="a KITTI odometry sequence (velodyne/, poses.txt, "
                                          "calib.txt, times.txt)")
    kitti.add_argument("source", metavar="SEQUENCE_DIR", help="e.g. dataset/sequences/00")
    kitti.add_argument("--start", type=int, default=0, help="first scan index (default 0)")
    kitti.add_argument("--count", type=int, default=None, help="number of scans (default: all)")
    common(kitti)

    nus = subs.add_parser("nuscenes", help="the LIDAR_TOP stream of one nuScenes scene")
    nus.add_argument("source", metavar="DATAROOT",
                     help="folder with samples/, sweeps/ and v1.0-*/")
    nus.add_argument("--version", default="v1.0-mini", help="table folder (default v1.0-mini)")
    nus.add_argument("--scene", default=None,
                     help="scene name or token (required when there are several)")
    nus.add_argument("--keyframes-only", action="store_true",
                     help="2 Hz keyframes only (default: all 20 Hz sweeps)")
    common(nus)

    av2 = subs.add_parser("argoverse2", help="an Argoverse 2 sensor-dataset log")
    av2.add_argument("source", metavar="LOG_DIR",
                     help="folder with sensors/lidar/, city_SE3_egovehicle.feather, calibration/")
    av2.add_argument("--start", type=int, default=0, help="first sweep index (default 0)")
    av2.add_argument("--count", type=int, default=None, help="number of sweeps (default: all)")
    common(av2)

    pcd = subs.add_parser("pcd", help="a folder of scans: .pcd or KITTI .bin sweeps, one per "
                                      "file, in name order (poses from a pose file or LiDAR "
                                      "odometry)")
    pcd.add_argument("source", metavar="DIR",
                     help="folder of .pcd files (ascii, binary or binary_compressed) or of "
                          "KITTI .bin files (float32 x, y, z, reflectance), in the sensor frame")
    pcd.add_argument("--rate", type=float, required=True, metavar="HZ",
                     help="sweep rate: sweep k is stamped k / HZ s after the start (a TUM "
                          "pose file's stamps are used instead)")
    pcd.add_argument("--poses", default=None, metavar="FILE",
                     help="one pose per sweep, T_odom_lidar (the LiDAR's pose): KITTI "
                          "(12 numbers a line, 3x4 row-major) or TUM (timestamp tx ty tz qx "
                          "qy qz qw). A KITTI odometry poses.txt is of camera 0, not the "
                          "LiDAR: it needs calib.txt (use convert kitti). Default: LiDAR "
                          "odometry on the sweeps")
    pcd.add_argument("--frame-id", default="lidar", metavar="ID",
                     help="the clouds' frame (default lidar)")
    pcd.add_argument("--mount-height", type=float, default=None, metavar="M",
                     help="the LiDAR's height above the road: base_link is put that far "
                          "below it (default: estimated from the sweeps)")
    common(pcd)


def run(args: argparse.Namespace) -> int:
    from ..convert.argoverse2 import convert_argoverse2
    from ..convert.kitti import convert_kitti
    from ..convert.nuscenes import convert_nuscenes

    progress = not args.quiet
    if args.dataset == "pcd":
        return _run_scans(args, progress)
    if args.dataset == "kitti":
        n = convert_kitti(args.source, args.out, start=args.start, count=args.count,
                          progress=progress, overwrite=args.overwrite)
    elif args.dataset == "nuscenes":
        n = convert_nuscenes(args.source, args.out, scene=args.scene, version=args.version,
                             keyframes_only=args.keyframes_only, progress=progress,
                             overwrite=args.overwrite)
    else:
        n = convert_argoverse2(args.source, args.out, start=args.start, count=args.count,
                               progress=progress, overwrite=args.overwrite)
    print(f"{args.out}: {n} sweeps")
    return 0


def _run_scans(args: argparse.Namespace, progress: bool) -> int:
    from ..convert.scans import HEIGHT_GIVEN, POSES_FROM_FILE, convert_scans

    summary = convert_scans(args.source, args.out, args.rate, poses=args.poses,
                            frame_id=args.frame_id, mount_height_m=args.mount_height,
                            overwrite=args.overwrite, progress=progress)
    poses = (f"from {args.poses}" if summary["pose_source"] == POSES_FROM_FILE
             else f"from {summary['pose_source']}")
    height = ("given (--mount-height)" if summary["mount_height_source"] == HEIGHT_GIVEN
              else summary["mount_height_source"])
    stamps = (f"{summary['rate_hz']:g} Hz" if summary["stamps"] == "rate"
              else f"stamps from the {summary['stamps']}")
    print(f"{args.out}: {summary['sweeps']} sweeps over {summary['duration_s']:.2f} s "
          f"({stamps}), frame {summary['frame_id']}\n"
          f"  poses: {poses}, path {summary['path_length_m']:.2f} m\n"
          f"  mount: LiDAR {summary['mount_height_m']:.3f} m above base_link on the road, "
          f"{height}")
    return 0
