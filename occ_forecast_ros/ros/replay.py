"""
Publishing a bag's clouds, odometry and TF on live ROS 2 topics.

The command is `occ-forecast replay` (commands/replay.py), for machines without
`ros2 bag play`. Messages are read with bagio.BagReader (rosbag2 mcap / sqlite3 or ROS1
bags), re-serialized to CDR with the rosbags typestore and
deserialized into the rclpy message class of the same type, so every field travels
unchanged; then published in bag-time order at the bag's rate (or --rate times it).
The bag's /tf_static goes out reliable and transient local, as robot_state_publisher
latches it (a node started later still gets the mounts), and its /tf as recorded; a bag
whose poses are only on /tf (no Odometry topic) replays too.

  --remap /points:=/lidar   publish a bag topic under another name (repeatable)
  --loop                    start again at the end (header stamps then go backwards,
                            unless --restamp, which keeps them increasing)
  --clock                   publish rosgraph_msgs/Clock on /clock (for use_sim_time)
  --restamp                 shift header stamps by a constant so they read as "now"
                            (pipeline latency against the wall clock is then real)
"""
from __future__ import annotations

import heapq
import importlib
import json
import itertools
import threading
import time
from pathlib import Path
from typing import Iterator, Sequence

from ..io.bags import TF_STATIC_TOPIC, TF_TOPIC, TF_TYPE, BagError, BagReader
from ..errors import UsageError
from ..io.pointcloud2 import jazzy_typestore
from .conversions import ns_to_stamp, stamp_to_ns
from .fastdds import active_profile

DEFAULT_CLOCK_HZ = 100.0


def parse_remaps(rules: Sequence[str]) -> dict[str, str]:
    """['/a:=/b', ...] -> {'/a': '/b'}; UsageError names a malformed rule."""
    out = {}
    for rule in rules:
        src, sep, dst = rule.partition(":=")
        if not sep or not src or not dst:
            raise UsageError(f"--remap {rule!r} is not FROM:=TO (e.g. /points:=/lidar/points)")
        out[src] = dst
    return out


def rclpy_message_class(msgtype: str):
    """'sensor_msgs/msg/PointCloud2' -> the rclpy class sensor_msgs.msg.PointCloud2."""
    pkg, _, name = msgtype.rpartition("/")
    module = pkg.replace("/", ".")
    try:
        return getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError):
        raise BagError(f"message type {msgtype} is not installed for rclpy "
                       f"(no module {module} with {name})") from None


class BagReplayer:
    """
    Publishes a bag's cloud, odometry, /tf and /tf_static topics through an rclpy node.

    node: any rclpy node (publishers are created on it).
    rate: playback speed factor (1 = real time).
    remaps: bag topic -> published topic.
    qos: "reliable" (depth 10; matches both reliable and best-effort subscribers) or
        "sensor_data" (best effort).
    restamp: shift header stamps so the first message reads as the wall-clock time at
        start; `stamp_offset_ns` is the shift of the current loop.
    """

    def __init__(self, node, bag: str | Path, *, rate: float = 1.0,
                 remaps: dict[str, str] | None = None, loop: bool = False, clock: bool = False,
                 restamp: bool = False, qos: str = "reliable", cloud_topic: str | None = None,
                 odom_topic: str | None = None, clock_hz: float = DEFAULT_CLOCK_HZ):
        # lazy: rclpy loads only once a replay runs, not for the command's --help
        from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

        from .tf_listener import TF_QOS, TF_STATIC_QOS

        if not rate > 0:
            raise UsageError(f"--rate {rate} must be > 0")
        self.node = node
        self.reader = BagReader(bag, cloud_topic=cloud_topic, odom_topic=odom_topic,
                                require_odometry=False)
        all_topics = self.reader.topics()
        tf_topics = [t for t in (TF_STATIC_TOPIC, TF_TOPIC)
                     if all_topics.get(t, ("",))[0] == TF_TYPE]
        # Poses and mounts before clouds: at equal stamps they then go out first (_merged).
        self.topics = tf_topics + [t for t in (self.reader.odom_topic, self.reader.cloud_topic)
                                   if t]
        self.rate, self.loop, self.restamp = float(rate), loop, restamp
        self.remaps = dict(remaps or {})
        self.typestore = jazzy_typestore()
        self.msgtypes = {t: all_topics[t][0] for t in self.topics}
        qos_profile = (qos_profile_sensor_data if qos == "sensor_data"
                       else QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        topic_qos = {TF_STATIC_TOPIC: TF_STATIC_QOS, TF_TOPIC: TF_QOS}
        self.classes = {t: rclpy_message_class(self.msgtypes[t]) for t in self.topics}
        self.publishers = {t: node.create_publisher(self.classes[t], self.remaps.get(t, t),
                                                    topic_qos.get(t, qos_profile))
                           for t in self.topics}
        self.clock_pub = None
        self.clock_period = 1.0 / clock_hz if clock_hz > 0 else None
        if clock:
            # lazy: as rclpy
            from rosgraph_msgs.msg import Clock
            self._Clock = Clock
            self.clock_pub = node.create_publisher(Clock, "/clock", 10)
        self.stamp_offset_ns = 0
        self.published = {t: 0 for t in self.topics}
        self.loops = 0

    def published_topic(self, bag_topic: str) -> str:
        return self.remaps.get(bag_topic, bag_topic)

    def _merged(self) -> Iterator[tuple[int, str, object]]:
        def tagged(topic: str):
            for ts, msg in self.reader.messages(topic):
                yield ts, topic, msg

        streams = [tagged(topic) for topic in self.topics]
        # heapq.merge keeps the order of the streams among equal stamps: TF and odometry
        # go out before the cloud they pose, so a node never sees that cloud first.
        return heapq.merge(*streams, key=lambda item: item[0])

    def wait_for_subscribers(self, timeout_s: float, settle_s: float = 3.0) -> bool:
        """
        Wait until the cloud topic has a subscriber (DDS discovery), up to timeout_s.

        Then wait settle_s more: discovery is two-sided, and a best-effort subscriber drops
        samples from a writer it has not matched yet even though the writer already counts
        it. The other side learns of this writer at the latest with the next participant
        announcement (Fast DDS: every 3 s); measured without settling: the first 1.3-1.8 s
        of clouds were lost.
        """
        pubs = [self.publishers[self.reader.cloud_topic]]
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if all(p.get_subscription_count() > 0 for p in pubs):
                time.sleep(settle_s)
                return True
            time.sleep(0.05)
        return all(p.get_subscription_count() > 0 for p in pubs)

    def _to_rclpy(self, topic: str, msg):
        # lazy: as rclpy
        from rclpy.serialization import deserialize_message

        raw = self.typestore.serialize_cdr(msg, self.msgtypes[topic])
        out = deserialize_message(bytes(raw), self.classes[topic])
        if self.stamp_offset_ns:
            # A TFMessage has no header of its own: each transform carries its stamp.
            for stamped in getattr(out, "transforms", [out]):
                if hasattr(stamped, "header"):
                    stamped.header.stamp = ns_to_stamp(stamp_to_ns(stamped.header.stamp)
                                                       + self.stamp_offset_ns)
        return out

    def _publish_clock(self, ns: int) -> None:
        if self.clock_pub is not None:
            self.clock_pub.publish(self._Clock(clock=ns_to_stamp(ns)))

    def run(self, stop: threading.Event | None = None, max_messages: int | None = None) -> int:
        """
        Play (and loop) until the end.

        The end: `stop` is set, the ROS context shuts down or max_messages were sent.
        Returns the number of messages published.
        """
        stop = stop or threading.Event()
        context_ok = self.node.context.ok
        sent = 0
        duration_ns = 0  # of one loop, known after the first
        wall_start: float | None = None  # set at the first message (opening a bag takes time)
        for loop_index in itertools.count():
            self.loops = loop_index
            loop_first = loop_last = None
            count = 0
            for bag_ns, topic, msg in self._merged():
                if (stop.is_set() or not context_ok()
                        or (max_messages is not None and sent >= max_messages)):
                    return sent
                if loop_first is None:
                    loop_first = bag_ns
                if wall_start is None:
                    wall_start = time.monotonic()
                    if self.restamp:
                        self.stamp_offset_ns = time.time_ns() - bag_ns
                # Bag time since the very start, loops laid end to end.
                elapsed_bag = (bag_ns - loop_first) + loop_index * duration_ns
                live_ns = bag_ns + self.stamp_offset_ns
                # Converted before its time comes, so that it goes out at its stamp: a
                # 38k-point cloud takes milliseconds, which a driver does not add.
                out = self._to_rclpy(topic, msg)
                self._sleep_until(wall_start + elapsed_bag * 1e-9 / self.rate, stop, live_ns)
                try:
                    self._publish_clock(live_ns)
                    self.publishers[topic].publish(out)
                except Exception:
                    if not context_ok():  # interrupted: the context went away mid-publish
                        return sent
                    raise
                self.published[topic] += 1
                sent += 1
                count += 1
                loop_last = bag_ns
            if loop_first is None or not self.loop:
                return sent
            if duration_ns == 0:
                # The next loop starts one mean message gap after this one ended.
                span = loop_last - loop_first
                duration_ns = span + max(1, span // max(1, count - 1))
            if self.restamp:
                self.stamp_offset_ns += duration_ns
        return sent

    def flush(self, timeout_s: float = 10.0) -> bool:
        """
        Wait until reliable subscribers acknowledged everything published.

        A process that exits right after the last publish loses what is still in flight (a
        large cloud is many fragments).
        """
        # lazy: as rclpy
        from rclpy.duration import Duration

        return all(pub.wait_for_all_acked(Duration(seconds=timeout_s))
                   for pub in self.publishers.values())

    def _sleep_until(self, wall_target: float, stop: threading.Event, clock_ns: int) -> None:
        while not stop.is_set():
            now = time.monotonic()
            left = wall_target - now
            if left <= 0:
                return
            if self.clock_pub is not None and self.clock_period is not None:
                # Keep /clock ticking between messages, never running ahead of the next one.
                step = min(left, self.clock_period)
                stop.wait(step)
                ahead = int((wall_target - time.monotonic()) * 1e9 * self.rate)
                self._publish_clock(clock_ns - max(ahead, 0))
            else:
                stop.wait(min(left, 0.5))


def replay(bag: str | Path, *, rate: float = 1.0, remap_rules: Sequence[str] = (),
           loop: bool = False, clock: bool = False, restamp: bool = False,
           qos: str = "reliable", cloud_topic: str | None = None, odom_topic: str | None = None,
           wait_subscribers_s: float = 0.0, summary: str | Path | None = None,
           log=print) -> dict[str, int]:
    """
    Play a bag on live topics in a node of its own (Ctrl-C stops it).

    Returns the number of messages published per bag topic. ``summary``: a JSON file to
    write at the end, for a process that runs this one (ros/session.py): those counts,
    ``stamp_offset_ns`` (live stamp - bag stamp, --restamp), ``play_s`` (the wall time
    from the first message to the last), ``play_cpu_s`` (this process's CPU seconds in that
    time) and ``subscribed`` (whether a subscriber came within ``wait_subscribers_s``).
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException

    remaps = parse_remaps(remap_rules)
    # Not sys.argv: rcl would read "--remap A:=B" values as (deprecated) remap rules of
    # this node itself.
    rclpy.init(args=["occ_forecast_replay"])
    node = rclpy.create_node("occ_forecast_replay")
    try:
        replayer = BagReplayer(node, bag, rate=rate, remaps=remaps, loop=loop, clock=clock,
                               restamp=restamp, qos=qos, cloud_topic=cloud_topic,
                               odom_topic=odom_topic)
        shown = ", ".join(f"{t} -> {replayer.published_topic(t)}" for t in replayer.topics)
        log(f"replaying {bag} ({shown}) at {rate:g}x{', looping' if loop else ''}"
            f"{', with /clock' if clock else ''}")
        log(f"Fast DDS profile: {active_profile()}")
        subscribed = (replayer.wait_for_subscribers(wait_subscribers_s)
                      if wait_subscribers_s > 0 else None)
        start, cpu_start = time.monotonic(), time.process_time()
        try:
            replayer.run()
            play_s, play_cpu_s = time.monotonic() - start, time.process_time() - cpu_start
            replayer.flush()
        except (KeyboardInterrupt, ExternalShutdownException):
            play_s, play_cpu_s = time.monotonic() - start, time.process_time() - cpu_start
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    if summary is not None:
        Path(summary).write_text(json.dumps(
            {"published": dict(replayer.published), "stamp_offset_ns": replayer.stamp_offset_ns,
             "play_s": play_s, "play_cpu_s": play_cpu_s, "subscribed": subscribed}) + "\n")
    return dict(replayer.published)
