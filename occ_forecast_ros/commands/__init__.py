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
    "replay": "publish a bag's clouds, odometry and TF on live ROS 2 topics",
    "demo": "the held-out bag through the forecaster node over DDS, scored (make demo)",
}
