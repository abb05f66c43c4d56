"""The same log with other poses: its odometry frame tilted, or base_link moved to the LiDAR."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from occ_forecast_ros.convert.forms import rewrite_bag
from occ_forecast_ros.io.transforms import make_transform

from .poses import rot_x, rot_z


def tilt(deg: float, azimuth_deg: float = 30.0) -> np.ndarray:
    """(4, 4) a rotation by deg about a level axis at azimuth_deg: roll and pitch both."""
    a = np.radians(azimuth_deg)
    return make_transform(rot_z(a) @ rot_x(np.radians(deg)) @ rot_z(-a))


def repose_bag(src: Path, dst: Path, *, tilt_deg: float = 0.0, base_yaw_deg: float | None = None,
               max_frames: int | None = None, skip_topics: tuple[str, ...] = (),
               T_new_odom: np.ndarray | None = None) -> Path:
    """
    Write src's messages to dst with other poses (convert/forms.rewrite_bag).

    tilt_deg: the odometry frame turned by tilt(tilt_deg); T_new_odom: by this instead.
    base_yaw_deg: base_link moved to the LiDAR and yawed by that much. max_frames: only the
    messages up to that many clouds' stamps.
    """
    return rewrite_bag(src, dst, T_new_odom=tilt(tilt_deg) if T_new_odom is None else T_new_odom,
                       base_yaw_deg=base_yaw_deg, max_clouds=max_frames, skip_topics=skip_topics)
