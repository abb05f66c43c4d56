"""
The sub-commands of `occ-forecast`, one module each.

Every module defines ``add_arguments(parser)`` and ``run(args) -> int``. ``cli.main``
imports only the module of the command given (``occ-forecast --help`` imports none), after
``runtime.configure`` has set the OpenMP wait policy that torch reads when it loads. A
command reports a problem with its input by raising ``errors.OccForecastError``;
``cli.main`` prints it.
"""
from __future__ import annotations

# command -> one-line help; the module is occ_forecast_ros.commands.<command>
COMMANDS: dict[str, str] = {
    "info": "list the topics, frames and samples of bags",
    "simulate": "simulate a street scene into a rosbag2 with ground truth",
    "convert": "convert KITTI / nuScenes / Argoverse 2 logs and folders of scans to rosbag2",
    "train": "train the occupancy network on rosbags",
    "evaluate": "score a checkpoint and the ray-tracing baselines on rosbags",
    "export": "write a small inference checkpoint (float16 weights, no optimiser state)",
    "quantize": "quantize a checkpoint's network to int8 ahead of time, calibrated on bags "
                "(OpenVINO + NNCF), beside the checkpoint for the node and evaluate",
    "replay": "publish a bag's clouds, odometry and TF on live ROS 2 topics",
    "demo": "the held-out bag through the forecaster node over DDS, scored (make demo)",
    "odometry": "poses for a bag without them: KISS-ICP LiDAR odometry, written as /odom and "
                "/tf beside the original messages",
    "render": "novel views of the forecast at a sweep of a bag: LiDAR scans of any sensor model "
              "and pinhole depth images, from any viewpoint",
}


def add_rendering_arguments(parser) -> None:
    """Declare the options of evaluate and render that say how the model's density is read."""
    from ..choices import DEPTH_ESTIMATES, FREE_SPACE_MODES

    parser.add_argument("--depth-estimate", choices=DEPTH_ESTIMATES, default="median",
                        help="the model's depth per ray: the median of its termination "
                             "distribution (least expected L1 error; default, as the node) or "
                             "the expectation (the paper's)")
    parser.add_argument("--free-space", choices=FREE_SPACE_MODES, default="carve",
                        help="the model's density where the newest input sweep saw empty "
                             "space: zeroed at every future time (carve; default) or left "
                             "as the network gives it (keep)")


def add_log_arguments(parser) -> None:
    """Declare the options of info, train and evaluate that say how a log is posed and levelled."""
    parser.add_argument("--sensor-height", type=float, default=None, metavar="M",
                        help="the LiDAR's height above the road (m), instead of the mount rule "
                             "(base_link's plane where /tf_static puts it on the road, else "
                             "the height estimated from the scans)")
    parser.add_argument("--odom-frame", default="odom",
                        help="bags without an Odometry topic: poses from /tf ODOM_FRAME -> "
                             "BASE_FRAME (default odom)")
    parser.add_argument("--base-frame", default="base_link",
                        help="the vehicle frame of that /tf chain (default base_link)")


def log_options(args):
    """Return core/samples.LogOptions from the options add_log_arguments declared."""
    from ..core.samples import LogOptions
    from ..errors import UsageError

    if args.sensor_height is not None and not 0.0 < args.sensor_height <= 10.0:
        raise UsageError(f"--sensor-height {args.sensor_height:g} must be in (0, 10] m")
    return LogOptions(sensor_height_m=args.sensor_height, odom_frame=args.odom_frame,
                      base_frame=args.base_frame)
