"""
`occ-forecast odometry` on a bag with several Odometry topics: what its user is told.

The command's --odom-topic names the topic it writes. A bag with two Odometry topics once
got BagReader's hint for choosing the input topic ("choose one with ... --odom-topic"),
which here named the output option and, followed, gave the same error again. Now such a
bag is handled as one with a single Odometry topic: refused while the output topic
already holds odometry (the message says so and where else there is odometry), written
beside the rest when --odom-topic names a new topic.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer

from occ_forecast_ros.io.bags import BagReader
from occ_forecast_ros.io.pointcloud2 import jazzy_typestore

HELD_OUT = Path(__file__).resolve().parents[1] / "bags" / "sim_heldout.mcap"
pytestmark = pytest.mark.skipif(not HELD_OUT.is_file(), reason="bags/sim_heldout.mcap missing")


def occ_forecast(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "occ_forecast_ros.cli", *args],
                          capture_output=True, text=True, timeout=180)


@pytest.fixture(scope="module")
def two_odometry_bag(tmp_path_factory) -> Path:
    """Write the held-out bag's first 10 clouds with /odom also copied to /odom_wheels."""
    folder = tmp_path_factory.mktemp("odometry") / "two_odometry"
    typestore = jazzy_typestore()
    with AnyReader([HELD_OUT], default_typestore=typestore) as src, \
            Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP) as dst:
        conns, clouds = {}, 0
        for conn, stamp, raw in src.messages():
            for topic in [conn.topic] + (["/odom_wheels"] if conn.topic == "/odom" else []):
                if topic not in conns:
                    conns[topic] = dst.add_connection(topic, conn.msgtype, typestore=typestore)
                dst.write(conns[topic], stamp, raw)
            clouds += conn.topic == "/points"
            if clouds == 10:
                break
    return folder


def test_the_output_topic_holding_odometry_is_refused_naming_the_output_option(
        tmp_path, two_odometry_bag):
    proc = occ_forecast("odometry", str(two_odometry_bag), "--out", str(tmp_path / "out"),
                        "--quiet")
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr == (
        f"occ-forecast odometry: error: {two_odometry_bag}: '/odom' already holds 10 "
        "nav_msgs/msg/Odometry messages (the bag has odometry, also on /odom_wheels); write the "
        "LiDAR odometry to another topic with odom_topic= (command line: --odom-topic)\n")
    assert not (tmp_path / "out").exists()


def test_a_new_output_topic_is_written_beside_both(tmp_path, two_odometry_bag):
    out = tmp_path / "out"
    proc = occ_forecast("odometry", str(two_odometry_bag), "--out", str(out), "--quiet",
                        "--odom-topic", "/lidar_odom")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith(f"{out}: 10 clouds, KISS-ICP path ")
    topics = BagReader(out, odom_topic="/lidar_odom").topics()
    assert {t: n for t, (_, n) in topics.items() if t.startswith("/odom") or t == "/lidar_odom"
            } == {"/odom": 10, "/odom_wheels": 10, "/lidar_odom": 10}
