"""A check shared by the simulator and converter tests: /tf carries the same vehicle pose
as /odom (odom -> base_link, one transform per odometry message, same stamps)."""
from __future__ import annotations

import numpy as np

from occ_forecast_ros.bagio import BagReader
from occ_forecast_ros.pointcloud2 import stamp_to_ns
from occ_forecast_ros.transforms import odometry_to_matrix, transform_to_matrix


def assert_tf_carries_odometry(reader: BagReader) -> None:
    odom = {stamp_to_ns(m.header.stamp): (m.header.frame_id, m.child_frame_id, odometry_to_matrix(m))
            for _, m in reader.messages(reader.odom_topic)}
    tf = {}
    for _, msg in reader.messages("/tf"):
        for ts in msg.transforms:
            tf[stamp_to_ns(ts.header.stamp)] = (ts.header.frame_id, ts.child_frame_id,
                                                transform_to_matrix(ts.transform))
    assert sorted(tf) == sorted(odom) and odom
    for stamp, (parent, child, T) in odom.items():
        assert tf[stamp][:2] == (parent, child) == ("odom", "base_link")
        np.testing.assert_allclose(tf[stamp][2], T, atol=1e-9)
