"""
`occ-forecast info BAG...`: what each bag holds and how many samples it gives.

For every bag the paths name (bagio.resolve_bags: bag files, rosbag2 folders, folders of
bags) prints the topics with message types and counts, the cloud and odometry topics it
would use, T_base_lidar and where it came from, where the poses come from (Odometry or
/tf), the LiDAR's height above the road the grid counts from and why
(core/samples.LogFrames), which way the level grid's up and x point (the angle between
the odometry's z and the road's normal, base_link's x against the direction of travel:
estimation/orientation.py; the CPU presets' level grid unless --preset names another),
the number of frames with a pose, what a bag cut short or damaged lost (io/bag_recovery),
and
with --preset how many samples that preset's horizon yields and how many windows were
skipped (planned from stamps and poses only, without decoding the points).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from . import add_log_arguments, log_options
from ..errors import UsageError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bags", nargs="+", metavar="BAG",
                        help="bag (.mcap/.db3/ROS1 .bag file, rosbag2 folder) or folder of bags")
    parser.add_argument("--cloud-topic", help="PointCloud2 topic (needed when the bag has several)")
    parser.add_argument("--odom-topic", help="Odometry topic (needed when the bag has several)")
    parser.add_argument("--T-base-lidar", dest="T_base_lidar", metavar="X,Y,Z,QX,QY,QZ,QW",
                        help="base -> lidar transform, used when the bag has no /tf_static for it")
    parser.add_argument("--preset", help="preset name or config YAML: count the samples it gives")
    parser.add_argument("--stride", type=int, default=1, help="try every STRIDE-th frame as t0")
    parser.add_argument("--max-extrapolation", type=float, default=0.1, metavar="S",
                        help="how far (s) a cloud stamp may lie outside the odometry")
    add_log_arguments(parser)
    parser.add_argument("--json", action="store_true",
                        help="print JSON instead of text: one object, or a list of them for "
                             "several bags")


def parse_pose(text: str) -> np.ndarray:
    """'x,y,z,qx,qy,qz,qw' -> (4, 4)."""
    from ..io.transforms import make_transform, quat_to_matrix
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise UsageError(f"--T-base-lidar {text!r}: expected 7 comma-separated numbers") from None
    if len(values) != 7:
        raise UsageError(f"--T-base-lidar {text!r}: expected x,y,z,qx,qy,qz,qw (7 numbers), "
                         f"got {len(values)}")
    return make_transform(quat_to_matrix(values[3:]), values[:3])


def bag_info(bag: Path, args: argparse.Namespace, T_arg: np.ndarray | None,
             config=None) -> dict:
    """Describe one bag: what `info` reports about it (samples when config is given)."""
    from ..io.bags import BagReader
    from ..config import CPU_GRID
    from ..core.samples import LogFrames, SampleBuilder

    options = log_options(args)
    reader = BagReader(bag, cloud_topic=args.cloud_topic, odom_topic=args.odom_topic,
                       T_base_lidar=T_arg, max_extrapolation_s=args.max_extrapolation,
                       odom_frame=options.odom_frame, base_frame=options.base_frame)
    log = LogFrames(bag, options, CPU_GRID if config is None else config.grid, reader)
    info = {
        "bag": reader.name,
        "topics": {t: {"type": typ, "count": n} for t, (typ, n) in sorted(reader.topics().items())},
        "cloud_topic": reader.cloud_topic,
        "odom_topic": reader.odom_topic,
        "clouds": reader.frame_count,
    }
    T = reader.T_base_lidar
    info.update(base_frame=reader.base_frame, lidar_frame=reader.lidar_frame,
                T_base_lidar=np.round(T, 6).tolist(),
                T_base_lidar_source=reader.T_base_lidar_source, poses=log.pose_source,
                mount=log.mount.as_dict(), orientation=log.orientation.as_dict())
    frames = reader.frames(points=False)
    if config is not None:
        builder = SampleBuilder(config, stride=args.stride)
        for _ in builder.build(frames):
            pass
        info["samples"] = {"preset": config.name, **{k: v for k, v in builder.stats.items()
                                                     if k != "max_buffered"}}
    else:
        for _ in frames:
            pass
    info["frames"] = reader.stats["frames"]
    info["skipped_no_pose"] = reader.stats["skipped_no_pose"]
    # After every read: a damaged chunk may only show when its messages are decoded.
    info["damage"] = None if reader.damage is None else reader.damage.describe()
    return info


def _print_text(info: dict) -> None:
    print(f"bag: {info['bag']}")
    if info.get("damage"):
        print(f"damaged: {info['damage']}")
    width = max(len(t) for t in info["topics"]) if info["topics"] else 5
    print("topics:")
    for topic, t in info["topics"].items():
        print(f"  {topic:<{width}}  {t['count']:>7}  {t['type']}")
    print(f"cloud topic: {info['cloud_topic']} (frame {info['lidar_frame']!r})")
    print(f"odometry topic: {info['odom_topic']} (child frame {info['base_frame']!r})")
    print(f"T_base_lidar ({info['T_base_lidar_source']}):")
    for row in info["T_base_lidar"]:
        print("  " + "  ".join(f"{v:10.6f}" for v in row))
    print(f"poses: {info['poses']}")
    print(f"LiDAR height: {info['mount']['note']}")
    print(f"grid orientation: {info['orientation']['note']}")
    print(f"frames: {info['frames']} of {info['clouds']} clouds have a pose "
          f"({info['skipped_no_pose']} skipped: no pose at their stamp)")
    if "samples" in info:
        s = info["samples"]
        print(f"samples ({s['preset']}): {s['built']} built from {s['windows']} windows; "
              f"{s['skipped_missing_frames']} skipped for missing frames, "
              f"{s['skipped_out_of_order']} frames out of order")


def run(args: argparse.Namespace) -> int:
    from ..io.bags import resolve_bags
    from ..config import load_config

    if args.stride < 1:
        raise UsageError(f"--stride {args.stride} must be >= 1")
    T_arg = parse_pose(args.T_base_lidar) if args.T_base_lidar else None
    config = load_config(args.preset) if args.preset else None
    infos = [bag_info(bag, args, T_arg, config) for bag in resolve_bags(args.bags)]
    if args.json:
        print(json.dumps(infos[0] if len(infos) == 1 else infos, indent=2))
        return 0
    for i, info in enumerate(infos):
        if i:
            print()
        _print_text(info)
    return 0
