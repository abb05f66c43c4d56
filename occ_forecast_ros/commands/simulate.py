"""`occ-forecast simulate`: a procedural street drive into a rosbag2 with ground truth."""
from __future__ import annotations

import argparse
import json

from ..errors import UsageError
from ..sensors import SENSOR_NAMES
from ..sim.rig import RANDOM
from ..sim.world import WORLD_LAYOUTS


def _value_or_random(text: str) -> float | str:
    if text == RANDOM:
        return RANDOM
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is neither a number nor 'random'") from None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seed", type=int, default=0,
                        help="world and noise seed (same seed = same bytes)")
    parser.add_argument("--duration", type=float, default=60.0, metavar="SECONDS",
                        help="length of the drive")
    parser.add_argument("--out", required=True, metavar="BAG",
                        help="output rosbag2 folder, or a path ending in .mcap for one mcap file")
    parser.add_argument("--world", choices=WORLD_LAYOUTS, default="street",
                        help="street: facades along every street (the bundled bags); mixed: "
                             "fields, car parks, parks, water, slopes, cyclists, sparse to "
                             "dense traffic (docs/simulator.md)")
    parser.add_argument("--sensor", default="vlp32c", metavar="NAME",
                        help=f"LiDAR model (default vlp32c), or 'random' to draw one from the "
                             f"seed: {', '.join(SENSOR_NAMES)}")
    parser.add_argument("--mount-height", type=_value_or_random, default=1.85,
                        metavar="M|random",
                        help="LiDAR height above the ground (default 1.85; random: 0.5-2.5 m)")
    parser.add_argument("--mount-yaw-deg", type=_value_or_random, default=0.0,
                        metavar="DEG|random",
                        help="LiDAR yaw on the vehicle (default 0; random: -180-180)")
    parser.add_argument("--mount-tilt-deg", type=_value_or_random, default=0.0,
                        metavar="DEG|random",
                        help="LiDAR pitch, positive = nose down (default 0; random: -15-15)")
    parser.add_argument("--base-height", type=_value_or_sensor, default=0.0,
                        metavar="M|sensor",
                        help="where the bag puts base_link: this high above the road (default "
                             "0, on it), or sensor: at the LiDAR, as SLAM tools write it")
    parser.add_argument("--rate", type=float, default=10.0, metavar="HZ",
                        help="sweeps per second (default 10)")
    parser.add_argument("--azimuth-count", type=int, default=None, metavar="N",
                        help="firings per revolution (default: the sensor's); fewer makes "
                             "smaller bags")
    parser.add_argument("--max-range", type=float, default=None, metavar="M",
                        help="drop returns beyond this range (default: the sensor's maximum)")
    parser.add_argument("--no-compress", action="store_true",
                        help="write uncompressed mcap chunks")
    parser.add_argument("--ground-relief", type=float, default=0.0, metavar="M",
                        help="the ground's height varies by M (standard deviation, waves of "
                             "20-100 m, at most 0.05; 0: a plane, default)")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing bag")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def _value_or_sensor(text: str) -> float | str:
    if text == "sensor":
        return text
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is neither a number nor 'sensor'") from None


def run(args: argparse.Namespace) -> int:
    from ..sim.simulate import simulate

    if args.duration <= 0 or args.rate <= 0:
        raise UsageError(f"--duration ({args.duration}) and --rate ({args.rate}) must be "
                         "positive")
    from ..sim.world import MAX_RELIEF_M

    if not 0.0 <= args.ground_relief <= MAX_RELIEF_M:
        raise UsageError(f"--ground-relief {args.ground_relief:g} must be in "
                         f"[0, {MAX_RELIEF_M:g}] m")
    if args.azimuth_count is not None and args.azimuth_count < 1:
        raise UsageError(f"--azimuth-count {args.azimuth_count} must be >= 1")
    summary = simulate(args.out, seed=args.seed, duration_s=args.duration, sensor=args.sensor,
                       rate_hz=args.rate, max_range=args.max_range,
                       azimuth_count=args.azimuth_count, compress=not args.no_compress,
                       overwrite=args.overwrite, progress=not args.quiet, world=args.world,
                       mount_height=args.mount_height, mount_yaw_deg=args.mount_yaw_deg,
                       mount_tilt_deg=args.mount_tilt_deg, base_height=args.base_height,
                       ground_relief_m=args.ground_relief)
    print(json.dumps({"out": str(args.out), **summary}, default=float))
    return 0
