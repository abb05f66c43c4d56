"""Simulated street scenes with exact ground truth: world, ego motion, analytic LiDAR, bag writer.

`simulate(...)` (sim/simulate.py) writes a rosbag2 with /points, /odom, /tf_static and the
ground-truth MarkerArray topics; `occ-forecast simulate` is its command line (sim/command.py).
"""
