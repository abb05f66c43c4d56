"""
The choice lists of the online forecaster, in one place.

The Forecaster checks its arguments against them, the node's parameter table
(ros/params.py) declares them as the parameters' allowed values (and so writes them into
config/forecaster.param.yaml and docs/parameters.md), and the command-line tools
(occ-forecast train, occ-forecast replay) offer them as argparse choices.
"""
from __future__ import annotations

MOTION_MODELS = ("constant_velocity", "stationary")
# The network's inference engine and its arithmetic (core/engines.py): auto = the fastest
# candidate measured at start-up; bf16 only where the device computes it natively; int8
# (OpenVINO + NNCF) only where a bag to calibrate on is named
BACKENDS = ("auto", "torch", "openvino", "onnxruntime")
PRECISIONS = ("auto", "fp32", "bf16", "int8")
# auto = CUDA when available, else the CPU; cuda:N is accepted beside these names
DEVICES = ("auto", "cpu", "cuda")
EXTRINSIC_SOURCES = ("tf", "parameters")
ODOMETRY_SOURCES = ("topic", "tf")
INPUT_QOS = ("sensor_data", "reliable")  # the node's input and the replay's output QoS
# a ray's depth from its rendered termination distribution: the median (least expected L1
# error, the default) or the expectation (the paper's, and the training target's)
DEPTH_ESTIMATES = ("median", "expected")
# mixed precision of training (occ-forecast train --amp; GPU only)
AMP_MODES = ("off", "bf16", "fp16")
# the forecast density in the voxels the newest sweep saw empty: zeroed at every future
# time (carve, the default) or left as the network gives it (keep; core/free_space.py)
FREE_SPACE_MODES = ("carve", "keep")
