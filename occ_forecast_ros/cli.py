"""The `occ-forecast` command line: one sub-command per offline job.

Each sub-command lives in its own module that defines ``add_arguments(parser)`` and
``run(args) -> int``; modules are imported only when their command is used, so
``occ-forecast --help`` stays fast.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys

# command -> (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "info": ("occ_forecast_ros.bagio_command", "list the topics, frames and samples of a bag"),
    "simulate": ("occ_forecast_ros.sim.command", "simulate a street scene into a rosbag2 with ground truth"),
    "convert": ("occ_forecast_ros.convert.command", "convert KITTI / nuScenes / Argoverse 2 logs to rosbag2"),
    "train": ("occ_forecast_ros.train", "train the occupancy network on rosbags"),
    "evaluate": ("occ_forecast_ros.evaluate", "score a checkpoint and the ray-tracing baseline on rosbags"),
    "replay": ("occ_forecast_ros.ros.replay", "publish a bag's clouds and odometry on live ROS 2 topics"),
}


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="occ-forecast",
        description="4D occupancy forecasting from LiDAR: simulate, convert, train, evaluate, replay.")
    subs = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, help_text) in COMMANDS.items():
        sub = subs.add_parser(name, help=help_text, description=help_text)
        if name == command:
            importlib.import_module(module).add_arguments(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    # torch's OpenMP threads otherwise spin after every op and take the cores from the
    # numba renderer kernels (BENCHMARKS.md, "OpenMP wait policy"); only effective when
    # set before torch loads, which the lazy command imports below guarantee.
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    argv = list(sys.argv[1:] if argv is None else argv)
    command = argv[0] if argv and argv[0] in COMMANDS else None
    args = build_parser(command).parse_args(argv)
    if args.command is None:
        build_parser().print_help()
        return 2
    module = importlib.import_module(COMMANDS[args.command][0])
    return int(module.run(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
