"""
`occ-forecast replay BAG`: a bag's clouds, odometry and TF on live ROS 2 topics.

For machines without `ros2 bag play`; the library is ros/replay.py.
"""
from __future__ import annotations

import argparse

from ..choices import INPUT_QOS


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bag", help="rosbag2 folder, .mcap/.db3 file or ROS1 .bag")
    parser.add_argument("--rate", type=float, default=1.0, help="playback speed factor (default 1)")
    parser.add_argument("--remap", action="append", default=[], metavar="FROM:=TO",
                        help="publish bag topic FROM as TO (repeatable), e.g. "
                             "/points:=/lidar/points")
    parser.add_argument("--loop", action="store_true", help="play again from the start at the end")
    parser.add_argument("--clock", action="store_true", help="publish /clock (rosgraph_msgs/Clock)")
    parser.add_argument("--restamp", action="store_true",
                        help="shift header stamps so that they read as the current wall time")
    parser.add_argument("--qos", choices=INPUT_QOS, default="reliable",
                        help="publisher QoS (reliable also serves best-effort subscribers)")
    parser.add_argument("--cloud-topic", help="PointCloud2 topic when the bag has several")
    parser.add_argument("--odom-topic", help="Odometry topic when the bag has several")
    parser.add_argument("--wait-subscribers", type=float, default=0.0, metavar="SECONDS",
                        help="wait up to this long for a subscriber on the cloud topic first")
    parser.add_argument("--summary", metavar="JSON",
                        help="write the counts, the stamp shift and the play time here at the end")


def run(args: argparse.Namespace) -> int:
    from ..ros.fastdds import use_large_message_profile
    from ..ros.replay import replay

    use_large_message_profile()  # before rclpy starts; the replay logs the profile in use
    published = replay(args.bag, rate=args.rate, remap_rules=args.remap, loop=args.loop,
                       clock=args.clock, restamp=args.restamp, qos=args.qos,
                       cloud_topic=args.cloud_topic, odom_topic=args.odom_topic,
                       wait_subscribers_s=args.wait_subscribers, summary=args.summary,
                       log=lambda message: print(message, flush=True))
    print(f"published {sum(published.values())} messages "
          f"({', '.join(f'{t}: {n}' for t, n in published.items())})", flush=True)
    return 0
