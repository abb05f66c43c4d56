"""
`occ-forecast odometry IN --out OUT`: poses for a bag without them, from KISS-ICP LiDAR odometry.

Writes OUT with every message of IN unchanged, plus nav_msgs/Odometry on --odom-topic and
--odom-frame -> --base-frame on /tf at each cloud's stamp. The library is
convert/odometry.add_lidar_odometry (frames and refusals in its docstring).
"""
from __future__ import annotations

import argparse

from .info import parse_pose


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bag", metavar="IN",
                        help="bag without poses (.mcap/.db3/ROS1 .bag file or rosbag2 folder)")
    parser.add_argument("--out", required=True, metavar="OUT",
                        help="output rosbag2 folder, or a path ending in .mcap for one mcap file")
    parser.add_argument("--cloud-topic", help="PointCloud2 topic (needed when the bag has several)")
    parser.add_argument("--odom-topic", default="/odom",
                        help="topic for the nav_msgs/Odometry written (default /odom)")
    parser.add_argument("--odom-frame", default="odom", help="odometry frame (default odom)")
    parser.add_argument("--base-frame", default="base_link",
                        help="vehicle frame whose pose is written (default base_link)")
    parser.add_argument("--T-base-lidar", dest="T_base_lidar", metavar="X,Y,Z,QX,QY,QZ,QW",
                        help="base -> lidar transform, used when the bag has no /tf_static for "
                             "it (default: identity, base_link at the LiDAR)")
    parser.add_argument("--max-range", type=float, default=100.0, metavar="M",
                        help="returns farther than this are not registered (default 100 m; "
                             "KISS-ICP's map voxel is a hundredth of it)")
    parser.add_argument("--min-range", type=float, default=0.0, metavar="M",
                        help="returns nearer than this are not registered, e.g. the vehicle "
                             "itself (default 0)")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing OUT")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    from ..convert.odometry import add_lidar_odometry

    T = parse_pose(args.T_base_lidar) if args.T_base_lidar else None
    summary = add_lidar_odometry(
        args.bag, args.out, cloud_topic=args.cloud_topic, odom_topic=args.odom_topic,
        odom_frame=args.odom_frame, base_frame=args.base_frame, T_base_lidar=T,
        overwrite=args.overwrite, progress=not args.quiet, max_range_m=args.max_range,
        min_range_m=args.min_range)
    print(f"{summary['bag']}: {summary['clouds']} clouds, KISS-ICP path "
          f"{summary['path_length_m']:.1f} m on {summary['odom_topic']} and /tf, "
          f"T_base_lidar from {summary['T_base_lidar_source']}, {summary['seconds']:.1f} s")
    return 0
