"""
What the scans themselves tell about a log that carries no poses or no usable mount.

``ground``: the LiDAR's height above the road under it, and the rule that chooses the
height the level_base grid counts from. ``lidar_odometry``: sensor poses from the sweeps
alone (KISS-ICP).
"""
