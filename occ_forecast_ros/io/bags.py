"""
Reading Frames from bags and writing bags, with rosbags (no ROS installation needed).

``resolve_bags`` turns the paths a user names into bags, the same way for every command:
a bag file, a rosbag2 folder, or a folder of bags.

BagReader accepts one bag: a rosbag2 folder (metadata.yaml + mcap/sqlite3 storage), a bare
``.mcap`` or ``.db3`` file (rosbags' rosbag2 Reader opens raw storage files directly, a
``.db3`` without metadata.yaml too), or one or several ROS1 ``.bag`` files of one
recording. It reads the odometry once (it is small), then streams the clouds one message at
a time, so a bag of any length is never held in memory.

A bag cut short or damaged (an MCAP without its summary and footer, a corrupt chunk, a
truncated ``.db3``) is read through io/bag_recovery: every whole message that survives, in
the same order; ``BagReader.damage`` says what was lost and one warning names the file.

BagWriter writes rosbag2 with mcap storage. Its output depends only on what is written
(no wall-clock time, no random ids), so equal input gives byte-identical files.
"""
from __future__ import annotations

import functools
import importlib
import logging
import shutil
import sqlite3
import struct
from pathlib import Path
from typing import Any, Iterable, Iterator, Sequence

import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness, QosReliability,
                                QosTime)
from rosbags.rosbag1 import ReaderError as Reader1Error
from rosbags.rosbag2 import (CompressionFormat, CompressionMode, ReaderError as Reader2Error,
                             StoragePlugin, Writer, WriterError)
from rosbags.serde import SerdeError
from rosbags.typesys import TypesysError

from ..errors import OccForecastError
from .bag_recovery import BagDamage, RecoveredBag, RecoveryError, open_recovered, recoverable
from .frames import Frame
from .pointcloud2 import (PointCloudError, jazzy_typestore, read_points, rosbags_header,
                          stamp_to_ns, to_rosbags_cloud)
from .tf_buffer import TfBuffer, TransformLookupError
from .transforms import (PoseBuffer, PoseLookupError, invert, matrix_to_quat, odometry_to_matrix,
                         transform_to_matrix)

log = logging.getLogger(__name__)

CLOUD_TYPE = "sensor_msgs/msg/PointCloud2"
ODOM_TYPE = "nav_msgs/msg/Odometry"
TF_TYPE = "tf2_msgs/msg/TFMessage"
TF_STATIC_TOPIC = "/tf_static"
TF_TOPIC = "/tf"
DEFAULT_CLOUD_TOPIC = "/points"
DEFAULT_ODOM_TOPIC = "/odom"
DEFAULT_ODOM_FRAME = "odom"        # the node's forecast_frame default
DEFAULT_BASE_FRAME = "base_link"   # the node's base_frame default
BAG_SUFFIXES = (".mcap", ".db3", ".bag")
POSE_ERROR_POLICIES = ("skip", "error")
_LOGGED_SKIPS = 5  # clouds without a pose logged one by one; the rest are summed up
_WARNED: set[str] = set()  # the damaged bags this process has warned about


class BagError(OccForecastError, RuntimeError):
    """A bag cannot be read or does not hold what is needed; the message names the file."""


class _Undecodable(Exception):
    """A message whose CDR does not deserialize; the message says where it lies."""


def _read_errors() -> tuple[type[BaseException], ...]:
    """Exceptions rosbags (and what it uses) raise on unreadable, truncated or corrupt files."""
    # Truncated files surface as short reads (struct.error, EOFError), bad sqlite files as
    # sqlite3.DatabaseError or apsw.Error (rosbags reads .db3 through apsw), corrupt zstd
    # chunks as ZstdError (backports.zstd, compression.zstd on Python 3.14, zstandard in
    # the mcap package), and corrupt records as assorted ValueError/KeyError/IndexError
    # deep inside the storage readers.
    return (AnyReaderError, Reader1Error, Reader2Error, SerdeError, TypesysError, struct.error,
            EOFError, OSError, sqlite3.DatabaseError, ValueError, KeyError, IndexError,
            AssertionError, UnicodeDecodeError, RecoveryError, *_optional_errors())


@functools.lru_cache(maxsize=None)
def _optional_errors() -> tuple[type[BaseException], ...]:
    """Return the error classes of the storage libraries rosbags uses that are installed."""
    found: list[type[BaseException]] = []
    for module, name in (("compression.zstd", "ZstdError"), ("backports.zstd", "ZstdError"),
                         ("zstandard", "ZstdError"), ("apsw", "Error")):
        try:
            found.append(getattr(importlib.import_module(module), name))
        except (ImportError, AttributeError):
            continue
    return tuple(found)


def _is_read_error(exc: BaseException) -> bool:
    """Whether exc comes from an unreadable bag (lz4's corrupt frames: a RuntimeError)."""
    if isinstance(exc, BagError):
        return False
    return isinstance(exc, _read_errors()) or (
        type(exc) is RuntimeError and str(exc).startswith("LZ4"))


def resolve_bags(paths: str | Path | Iterable[str | Path]) -> list[Path]:
    """
    Return the bags that user paths name, in order: the one place a path becomes bags.

    A path is a bag file (.mcap, .db3, ROS1 .bag), a rosbag2 folder (it holds
    metadata.yaml), or any other folder: a folder of bags, giving every bag file and
    rosbag2 folder directly inside it, sorted. A folder holding no bag is an error, as is
    a missing path or a file of another kind; each error names the path.
    """
    if isinstance(paths, (str, Path)):
        paths = [paths]
    out: list[Path] = []
    for p in map(Path, paths):
        if not p.exists():
            raise BagError(f"{p}: no such bag file or folder")
        if p.is_file():
            if p.suffix not in BAG_SUFFIXES:
                raise BagError(f"{p}: unknown bag format {p.suffix!r} (expected a rosbag2 "
                               "folder, .mcap, .db3 or ROS1 .bag)")
            out.append(p)
        elif (p / "metadata.yaml").is_file():
            out.append(p)
        else:
            found = sorted(c for c in p.iterdir()
                           if (c.is_file() and c.suffix in BAG_SUFFIXES)
                           or (c.is_dir() and (c / "metadata.yaml").is_file()))
            if not found:
                raise BagError(f"{p}: folder holds no bags ({', '.join(BAG_SUFFIXES)} files "
                               "or rosbag2 folders with metadata.yaml)")
            out.extend(found)
    if not out:
        raise BagError("no bag path given")
    return out


def _one_recording(paths: str | Path | Sequence[str | Path]) -> list[Path]:
    """
    Return the bag files a BagReader opens together.

    One bag, or the parts of one split ROS1 recording (rosbags reads several ROS1 files
    as one, never several rosbag2 bags).
    """
    bags = resolve_bags(paths)
    if len(bags) > 1 and not all(p.suffix == ".bag" for p in bags):
        named = ", ".join(map(str, bags))
        if any(p.suffix == ".bag" for p in bags):
            raise BagError(f"cannot mix ROS1 .bag files with rosbag2 bags: {named}")
        raise BagError(f"{len(bags)} rosbag2 bags ({named}): a reader opens one at a time")
    return bags


def _tf_chain(edges: dict[str, tuple[str, np.ndarray]], base: str, target: str
              ) -> np.ndarray | None:
    """
    T_base_target from child -> (parent, T_parent_child) edges, or None if unconnected.

    Walks from both frames up to the root of the tree, so the target may sit several
    links below base, or both may hang off a common ancestor (e.g. base_footprint).
    """
    def to_root(frame: str) -> dict[str, np.ndarray]:
        chain = {frame: np.eye(4)}  # ancestor -> T_ancestor_frame
        T, seen = np.eye(4), {frame}
        while frame in edges:
            parent, T_parent_child = edges[frame]
            if parent in seen:  # a loop in the transforms; stop rather than spin
                break
            T = T_parent_child @ T
            chain[parent] = T
            seen.add(parent)
            frame = parent
        return chain

    up_target, up_base = to_root(target), to_root(base)
    for ancestor, T_anc_target in up_target.items():
        if ancestor in up_base:
            return invert(up_base[ancestor]) @ T_anc_target
    return None


class BagReader:
    """
    Frames (cloud + pose) from a bag.

    paths: a rosbag2 folder, a .mcap/.db3 file, a ROS1 .bag, the parts of one split ROS1
        recording, or a folder holding exactly one of these (resolve_bags).
    cloud_topic / odom_topic: found automatically when the bag has exactly one
        PointCloud2 / Odometry topic; otherwise name them.
    T_base_lidar: used when the bag has no /tf_static chain from the odometry child
        frame to the cloud frame.
    extra_fields: per-point cloud fields to keep in Frame.fields (e.g. "intensity").
    max_extrapolation_s: how far a cloud stamp may lie outside the odometry.
    max_gap_s: longest odometry gap to interpolate across.
    pose_errors: "skip" (log, count in .stats["skipped_no_pose"]) or "error" (BagError)
        for clouds whose pose cannot be found.
    odom_frame / base_frame: the /tf chain odom_frame -> base_frame (the node's
        forecast_frame and base_frame) gives the poses of a bag without an Odometry topic,
        interpolated to each cloud stamp (``pose_source`` says which was used).
    require_odometry: False lets a bag without any poses open (a replay needs none);
        frames() still needs them.
    read_poses: False for a reader that writes poses of its own (occ-forecast odometry):
        no odometry topic is chosen (odom_topic None, pose_source "not read"), so a bag
        with several Odometry topics opens as one with none does; frames() is refused.

    damage: None for a healthy bag; for one cut short or damaged (io/bag_recovery), a
        BagDamage saying what was lost (``damage.describe()``: one line naming the file),
        also logged as a warning (once per process and damage) when found: on opening, or
        on reading a chunk that turns out corrupt, from which point every read goes
        through the recovery (topic counts then are the recovered ones).
    """

    def __init__(self, paths: str | Path | Sequence[str | Path], cloud_topic: str | None = None,
                 odom_topic: str | None = None, T_base_lidar: np.ndarray | None = None,
                 extra_fields: Sequence[str] = (), max_extrapolation_s: float = 0.1, *,
                 max_gap_s: float = 1.0, pose_errors: str = "skip",
                 require_odometry: bool = True, odom_frame: str = DEFAULT_ODOM_FRAME,
                 base_frame: str = DEFAULT_BASE_FRAME, read_poses: bool = True) -> None:
        self.paths = _one_recording(paths)
        self.name = ", ".join(map(str, self.paths))
        if pose_errors not in POSE_ERROR_POLICIES:
            raise ValueError(f"pose_errors = {pose_errors!r} is not one of "
                             f"{', '.join(POSE_ERROR_POLICIES)}")
        self.extra_fields = tuple(extra_fields)
        self.max_extrapolation_s = float(max_extrapolation_s)
        self.max_gap_s = float(max_gap_s)
        self.pose_errors = pose_errors
        self._T_base_lidar_arg = None if T_base_lidar is None else \
            np.asarray(T_base_lidar, dtype=np.float64).reshape(4, 4)
        self.stats: dict[str, int] = {"clouds": 0, "frames": 0, "skipped_no_pose": 0}
        self.damage: BagDamage | None = None
        self._recovered: RecoveredBag | None = None
        self.cloud_topic = ""

        reader = self._open()
        failed: BaseException | None = None
        try:
            self._read_topics(reader)
        except Exception as exc:
            if not _is_read_error(exc):
                raise
            if isinstance(reader, RecoveredBag):
                raise BagError(f"{self.name}: cannot read the bag's topics: {exc}") from None
            failed = exc
        finally:
            reader.close()
        if failed is not None:
            self._recover(failed, f"{self.name}: cannot read the bag's topics")
            self._read_topics(self._open())
        self.cloud_topic = self._pick_topic(cloud_topic, CLOUD_TYPE, "cloud_topic", "--cloud-topic")
        has_odometry = any(typ == ODOM_TYPE for typ, _ in self._topics.values())
        tf_type, tf_count = self._topics.get(TF_TOPIC, ("", 0))
        has_tf = tf_type == TF_TYPE and tf_count > 0
        self._read_poses = bool(read_poses)
        self.odom_topic = (self._pick_topic(odom_topic, ODOM_TYPE, "odom_topic", "--odom-topic")
                           if read_poses and (odom_topic is not None or has_odometry) else None)
        if self.odom_topic is None and not has_tf and require_odometry and read_poses:
            raise BagError(self._no_poses_message())
        self.odom_frame, self._tf_base_frame = odom_frame.lstrip("/"), base_frame.lstrip("/")
        self.pose_source = ("not read" if not read_poses
                            else f"{self.odom_topic} (nav_msgs/Odometry)" if self.odom_topic
                            else f"/tf {self.odom_frame} -> {self._tf_base_frame}" if has_tf
                            else "none")
        self.frame_count = self._topics[self.cloud_topic][1]
        self._poses: PoseBuffer | _TfPoses | None = None
        self._T_base_lidar: np.ndarray | None = None
        self.T_base_lidar_source = ""
        self.base_frame = ""
        self.lidar_frame = ""

    def _no_poses_message(self) -> str:
        return (f"{self.name}: no poses: no {ODOM_TYPE} topic and no /tf (topics: "
                f"{', '.join(sorted(self._topics)) or 'none'}{self._damage_note()}); add them "
                f"with LiDAR odometry: occ-forecast odometry {self.paths[0]} --out "
                "BAG_WITH_POSES")

    # --- opening and topics ------------------------------------------------------------

    def _open(self):
        """Open the bag with AnyReader; once it proved damaged, its RecoveredBag instead."""
        if self._recovered is not None:
            return self._recovered
        try:
            reader = AnyReader(self.paths, default_typestore=jazzy_typestore())
            reader.open()
        except Exception as exc:
            if not _is_read_error(exc):
                raise
            self._recover(exc, f"{self.name}: not a readable bag (truncated or corrupt?)")
            assert self._recovered is not None
            return self._recovered
        return reader

    def _recover(self, cause: BaseException, failure: str) -> None:
        """
        Read the bag through io/bag_recovery from now on, or raise BagError(failure).

        failure says what rosbags could not do; BagError follows when the bag is not an
        MCAP or sqlite3 one, nothing can be recovered, or every record reads whole (rosbags
        refused it for another reason than damage).
        """
        failure = f"{failure}: {type(cause).__name__}: {cause}"
        if not recoverable(self.paths):
            raise BagError(failure) from None
        try:
            recovered = open_recovered(self.paths[0])
        except RecoveryError as exc:
            raise BagError(f"{failure} ({exc})") from None
        if recovered.damage is None:
            raise BagError(failure) from None
        self._recovered = recovered
        self.damage = recovered.damage
        text = self.damage.describe()
        if text not in _WARNED:  # once per process: a command opens a bag several times
            _WARNED.add(text)
            log.warning("%s", text)
        if self.cloud_topic:  # found while reading: counts and duration are what survives
            self._read_topics(recovered)
            self.frame_count = self._topics.get(self.cloud_topic, ("", 0))[1]

    def _read_topics(self, reader) -> None:
        self._topics = {name: (info.msgtype or "", int(info.msgcount))
                        for name, info in reader.topics.items()}
        self.duration_s = float(reader.duration) * 1e-9  # first to last message

    def _damage_note(self) -> str:
        """'; the bag is damaged: ...' for error messages, '' for a healthy bag."""
        if self.damage is None:
            return ""
        return f"; {self.damage.describe().partition(': ')[2]}"

    def topics(self) -> dict[str, tuple[str, int]]:
        """Map topic -> (message type, message count)."""
        return dict(self._topics)

    def _pick_topic(self, wanted: str | None, msgtype: str, kwarg: str, option: str) -> str:
        candidates = sorted(t for t, (typ, _) in self._topics.items() if typ == msgtype)
        if wanted is not None:
            if wanted not in self._topics:
                raise BagError(f"{self.name}: no topic {wanted!r}; {msgtype} topics: "
                               f"{', '.join(candidates) or 'none'}")
            if self._topics[wanted][0] != msgtype:
                raise BagError(f"{self.name}: topic {wanted!r} is {self._topics[wanted][0]}, "
                               f"not {msgtype}")
            return wanted
        if len(candidates) == 1:
            return candidates[0]
        if not candidates:
            raise BagError(f"{self.name}: no {msgtype} topic (topics: "
                           f"{', '.join(sorted(self._topics)) or 'none'}{self._damage_note()})")
        raise BagError(f"{self.name}: several {msgtype} topics: {', '.join(candidates)}; "
                       f"choose one with {kwarg}= (command line: {option})")

    def messages(self, topic: str) -> Iterator[tuple[int, Any]]:
        """
        (bag timestamp ns, deserialized rosbags message) for every message on topic.

        A chunk found corrupt part-way (or a message that does not deserialize) turns the
        reader to io/bag_recovery, which goes on after the messages already given; a
        message that still does not deserialize is a BagError naming where it lies.
        """
        if topic not in self._topics:
            raise BagError(f"{self.name}: no topic {topic!r} "
                           f"(topics: {', '.join(sorted(self._topics))})")
        last, at_last = None, 0  # the newest stamp given and how many were given at it
        while True:
            reader = self._open()
            recovering = isinstance(reader, RecoveredBag)
            skip = at_last
            try:
                conns = [c for c in reader.connections if c.topic == topic]
                if not conns:  # every message of the topic was lost
                    return
                for conn, timestamp, raw in reader.messages(connections=conns):
                    if last is not None and timestamp <= last:
                        if timestamp < last or skip:  # given before the reader was switched
                            skip -= timestamp == last
                            continue
                    msg = self._deserialize(reader, raw, conn.msgtype, topic, timestamp)
                    at_last = at_last + 1 if timestamp == last else 1
                    last = timestamp
                    yield timestamp, msg
                return
            except _Undecodable as exc:
                if recovering or not recoverable(self.paths):
                    raise BagError(str(exc)) from None
                try:  # a chunk decompressed to garbage? the recovery checks each chunk
                    self._recover(exc, str(exc))
                except BagError:
                    raise BagError(str(exc)) from None
            except Exception as exc:
                if not _is_read_error(exc):
                    raise
                failure = f"{self.name}: failed reading {topic!r} (truncated or corrupt?)"
                if recovering:
                    raise BagError(f"{failure}: {type(exc).__name__}: {exc}") from None
                self._recover(exc, failure)
            finally:
                reader.close()

    def _deserialize(self, reader, raw: bytes, msgtype: str, topic: str, stamp: int) -> Any:
        try:
            return reader.deserialize(raw, msgtype)
        except Exception as exc:
            if not _is_read_error(exc):
                raise
            where = (f" ({reader.location})" if isinstance(reader, RecoveredBag)
                     and reader.location else "")
            raise _Undecodable(f"{self.name}: the message at {stamp} ns on {topic!r}{where} "
                               f"does not deserialize as {msgtype} (corrupt?): "
                               f"{type(exc).__name__}: {exc}") from None

    # --- poses -------------------------------------------------------------------------

    def _load_poses(self) -> None:
        if self._poses is not None:
            return
        if not self._read_poses:
            raise BagError(f"{self.name}: opened without its poses (read_poses=False): no "
                           "frames")
        if self.odom_topic is None:
            self._load_tf_poses()
            return
        # Offline all odometry is at hand: keep it all (no age limit).
        poses = PoseBuffer(self.max_extrapolation_s, max_age_s=float("inf"),
                           max_gap_s=self.max_gap_s)
        child_frames: set[str] = set()
        for _, odom in self.messages(self.odom_topic):
            poses.add(stamp_to_ns(odom.header.stamp), odometry_to_matrix(odom))
            child_frames.add(odom.child_frame_id)
        if not len(poses):
            raise BagError(f"{self.name}: odometry topic {self.odom_topic!r} has no messages"
                           f"{self._damage_note()}")
        if len(child_frames) > 1:
            raise BagError(f"{self.name}: odometry on {self.odom_topic!r} changes child_frame_id "
                           f"({', '.join(sorted(child_frames))})")
        self.base_frame = child_frames.pop()
        self._poses = poses

    def _load_tf_poses(self) -> None:
        """Poses from the /tf chain odom_frame -> base_frame (a bag without Odometry)."""
        if self.pose_source == "none":
            raise BagError(self._no_poses_message())
        # Offline all of /tf is at hand: keep it all (no cache limit).
        tf = TfBuffer(cache_s=float("inf"), max_extrapolation_s=self.max_extrapolation_s,
                      max_gap_s=self.max_gap_s)
        for topic, static in ((TF_STATIC_TOPIC, True), (TF_TOPIC, False)):
            if self._topics.get(topic, ("", 0))[0] != TF_TYPE:
                continue
            for _, msg in self.messages(topic):
                for ts in msg.transforms:
                    try:
                        tf.set_transform(ts.header.frame_id, ts.child_frame_id,
                                         stamp_to_ns(ts.header.stamp),
                                         transform_to_matrix(ts.transform), static)
                    except ValueError as exc:
                        raise BagError(f"{self.name}: bad transform on {topic}: {exc}") from None
        base, odom = self._tf_base_frame, self.odom_frame
        if base not in tf.frames() or odom not in tf.frames():
            raise BagError(
                f"{self.name}: no {ODOM_TYPE} topic, and /tf has no chain {odom!r} -> {base!r} "
                f"(frames on /tf: {', '.join(sorted(tf.frames())) or 'none'}); name the frames "
                f"(command line: --odom-frame, --base-frame) or add poses with LiDAR odometry: "
                f"occ-forecast odometry {self.paths[0]} --out BAG_WITH_POSES")
        self.base_frame = base
        self._poses = _TfPoses(tf, odom, base)

    def _first_cloud_frame(self) -> str:
        for _, cloud in self.messages(self.cloud_topic):
            return cloud.header.frame_id
        raise BagError(f"{self.name}: cloud topic {self.cloud_topic!r} has no messages"
                       f"{self._damage_note()}")

    def _static_edges(self) -> dict[str, tuple[str, np.ndarray]]:
        edges: dict[str, tuple[str, np.ndarray]] = {}
        if self._topics.get(TF_STATIC_TOPIC, ("", 0))[0] != TF_TYPE:
            return edges
        for _, tf in self.messages(TF_STATIC_TOPIC):
            for ts in tf.transforms:
                edges[ts.child_frame_id.lstrip("/")] = (ts.header.frame_id.lstrip("/"),
                                                        transform_to_matrix(ts.transform))
        return edges

    @property
    def T_base_lidar(self) -> np.ndarray:
        """
        T from the odometry child frame (base) to the cloud frame (lidar), (4, 4).

        Identity (with a warning) when the two frame ids are the same; else from /tf_static
        when the bag links the two frames, else the T_base_lidar argument; otherwise
        BagError.
        """
        if self._T_base_lidar is None:
            self._resolve_extrinsics()
        return self._T_base_lidar.copy()

    def _resolve_extrinsics(self) -> None:
        self._load_poses()
        self.lidar_frame = self._first_cloud_frame()
        base, lidar = self.base_frame.lstrip("/"), self.lidar_frame.lstrip("/")
        if base == lidar:
            # The odometry already tracks the sensor frame itself.
            log.warning("%s: the cloud frame %r is the odometry child frame; using identity for "
                        "T_base_lidar%s", self.name, lidar,
                        "" if self._T_base_lidar_arg is None
                        else " (the T_base_lidar argument is not used)")
            self._T_base_lidar, self.T_base_lidar_source = np.eye(4), "identity (same frame)"
            return
        chain = _tf_chain(self._static_edges(), base, lidar) if base and lidar else None
        if chain is not None:
            if (self._T_base_lidar_arg is not None
                    and not np.allclose(chain, self._T_base_lidar_arg, atol=1e-6)):
                log.warning("%s: /tf_static gives T_%s_%s; the T_base_lidar argument, which "
                            "differs, is not used", self.name, base, lidar)
            self._T_base_lidar, self.T_base_lidar_source = chain, TF_STATIC_TOPIC
        elif self._T_base_lidar_arg is not None:
            self._T_base_lidar, self.T_base_lidar_source = self._T_base_lidar_arg, "argument"
        else:
            raise BagError(
                f"{self.name}: no transform from the odometry child frame {base!r} to the cloud "
                f"frame {lidar!r}: the bag has no /tf_static chain between them; pass "
                f"T_base_lidar (command line: --T-base-lidar){self._damage_note()}")

    # --- frames ------------------------------------------------------------------------

    def frames(self, points: bool = True, every: int = 1) -> Iterator[Frame]:
        """
        Stream Frames in bag order: cloud points in the sensor frame, T_world_sensor.

        points=False skips decoding the points (Frame.points has 0 rows): enough to plan
        samples from stamps and poses alone. every=k yields only every k-th cloud (the
        others are not decoded).
        """
        T_base_lidar = self.T_base_lidar
        assert self._poses is not None
        self.stats.update(clouds=0, frames=0, skipped_no_pose=0)
        for index, (_, cloud) in enumerate(self.messages(self.cloud_topic)):
            if index % every:
                continue
            self.stats["clouds"] += 1
            stamp = stamp_to_ns(cloud.header.stamp)
            frame_id = cloud.header.frame_id
            if frame_id.lstrip("/") != self.lidar_frame.lstrip("/"):
                raise BagError(f"{self.name}: cloud at {stamp} ns on {self.cloud_topic!r} is in "
                               f"frame {frame_id!r}, earlier clouds in {self.lidar_frame!r}")
            try:
                T_odom_base = self._poses.lookup(stamp)
            except PoseLookupError as exc:
                if self.pose_errors == "error":
                    raise BagError(f"{self.name}: no pose for the cloud at {stamp} ns: "
                                   f"{exc}") from None
                self.stats["skipped_no_pose"] += 1
                if self.stats["skipped_no_pose"] <= _LOGGED_SKIPS:  # a long gap would flood the log
                    log.warning("%s: skipping the cloud at %d ns: %s", self.name, stamp, exc)
                continue
            if points:
                try:
                    xyz, fields = read_points(cloud, self.extra_fields)
                except PointCloudError as exc:
                    raise BagError(f"{self.name}: cloud at {stamp} ns on {self.cloud_topic!r}: "
                                   f"{exc}") from None
            else:
                xyz, fields = np.zeros((0, 3), np.float32), {}
            self.stats["frames"] += 1
            yield Frame(stamp_ns=stamp, points=xyz, T_world_sensor=T_odom_base @ T_base_lidar,
                        fields=fields, frame_id=frame_id, T_base_sensor=T_base_lidar)
        if self.stats["skipped_no_pose"] > _LOGGED_SKIPS:
            log.warning("%s: %d of %d clouds skipped in all for want of a pose", self.name,
                        self.stats["skipped_no_pose"], self.stats["clouds"])


class _TfPoses:
    """T_odom_base at a stamp from a TfBuffer, looked up as PoseBuffer.lookup is."""

    def __init__(self, tf: TfBuffer, odom_frame: str, base_frame: str) -> None:
        self._tf, self._odom, self._base = tf, odom_frame, base_frame

    def lookup(self, stamp_ns: int) -> np.ndarray:
        try:
            return self._tf.lookup(self._odom, self._base, stamp_ns)
        except TransformLookupError as exc:
            raise PoseLookupError(str(exc)) from None


class BagWriter:
    """
    Writes a rosbag2 with mcap storage (a context manager).

    path: the bag folder (it gets metadata.yaml and <name>.mcap). A path ending in
    ".mcap" instead gives a single self-contained mcap file, which BagReader and
    ``ros2 bag`` both read. Existing paths are refused unless overwrite=True.
    compress=True zstd-compresses the mcap chunks (ros2 bag's storage compression; a
    third of the size for point clouds, read back transparently).
    Output is a function of the written messages only: deterministic input gives
    byte-identical files.
    """

    def __init__(self, path: str | Path, *, overwrite: bool = False,
                 compress: bool = False) -> None:
        self.path = Path(path)
        self.compress = bool(compress)
        self.single_file = self.path.suffix == ".mcap"
        # Single-file output is written as a bag folder named like the file's stem inside a
        # hidden staging folder beside the target (so the storage file, and the file name
        # recorded inside it, is already <stem>.mcap), then moved into place.
        self._staging = (self.path.with_name(f".{self.path.name}.partial")
                         if self.single_file else None)
        self._folder = self._staging / self.path.stem if self._staging else self.path
        self.overwrite = overwrite
        self._writer = None
        self._connections: dict[tuple[str, str], Any] = {}
        self.counts: dict[str, int] = {}

    def __enter__(self) -> "BagWriter":
        if self.path.exists():
            if not self.overwrite:
                raise BagError(f"{self.path}: exists already (not overwriting)")
            self._remove_existing(self.path)
        if self._staging is not None and self._staging.exists():
            shutil.rmtree(self._staging)  # left over from a crashed write of this same path
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self._writer = Writer(self._folder, version=9, storage_plugin=StoragePlugin.MCAP)
            if self.compress:
                self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
            self._writer.open()
        except WriterError as exc:
            raise BagError(f"{self.path}: cannot create bag: {exc}") from None
        return self

    @staticmethod
    def _remove_existing(path: Path) -> None:
        if path.is_file() and path.suffix == ".mcap":
            path.unlink()
        elif path.is_dir() and (path / "metadata.yaml").exists():
            shutil.rmtree(path)
        else:
            raise BagError(f"{path}: exists and is not a bag; not removing it")

    def __exit__(self, exc_type, exc, tb) -> None:
        writer, self._writer = self._writer, None
        if writer is None:
            return
        writer.close()
        if exc_type is not None:
            shutil.rmtree(self._staging or self._folder, ignore_errors=True)
            return
        if self._staging is not None:
            (self._folder / f"{self._folder.name}.mcap").rename(self.path)
            shutil.rmtree(self._staging)

    def close(self) -> None:
        self.__exit__(None, None, None)

    def _connection(self, topic: str, msgtype: str):
        if self._writer is None:
            raise BagError(f"{self.path}: bag is not open (use BagWriter as a context manager)")
        key = (topic, msgtype)
        if key not in self._connections:
            known = {t: m for t, m in self._connections}
            if topic in known:
                raise BagError(f"{self.path}: topic {topic!r} already holds {known[topic]}, "
                               f"cannot also write {msgtype}")
            qos = _latched_qos() if topic == TF_STATIC_TOPIC else ()
            self._connections[key] = self._writer.add_connection(
                topic, msgtype, typestore=jazzy_typestore(), offered_qos_profiles=qos)
        return self._connections[key]

    def write(self, topic: str, msgtype: str, msg: Any, stamp_ns: int) -> None:
        """Write any rosbags message object (e.g. visualization_msgs/msg/MarkerArray)."""
        conn = self._connection(topic, msgtype)
        self._writer.write(conn, int(stamp_ns), jazzy_typestore().serialize_cdr(msg, msgtype))
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def write_cloud(self, topic: str, stamp_ns: int, frame_id: str, columns) -> None:
        """Build a PointCloud2 from columns (name -> (N,) array, or "xyz" -> (N, 3))."""
        self.write(topic, CLOUD_TYPE, to_rosbags_cloud(stamp_ns, frame_id, columns), stamp_ns)

    def write_odometry(self, topic: str, stamp_ns: int, T_odom_base, frame_id: str = "odom",
                       child_frame_id: str = "base_link", linear_velocity=(0.0, 0.0, 0.0),
                       angular_velocity=(0.0, 0.0, 0.0)) -> None:
        """nav_msgs/Odometry with pose T_odom_base; twist (in child frame) optional."""
        self.write(topic, ODOM_TYPE, odometry_msg(stamp_ns, T_odom_base, frame_id, child_frame_id,
                                                  linear_velocity, angular_velocity), stamp_ns)

    def write_tf_static(self, stamp_ns: int, transforms: Iterable[tuple[str, str, Any]]) -> None:
        """One tf2_msgs/TFMessage on /tf_static with (parent, child, T_parent_child) entries."""
        self.write(TF_STATIC_TOPIC, TF_TYPE, tf_msg(stamp_ns, transforms), stamp_ns)

    def write_tf(self, stamp_ns: int, transforms: Iterable[tuple[str, str, Any]]) -> None:
        """
        Write one tf2_msgs/TFMessage on /tf.

        E.g. odom -> base_link beside /odom, as a robot's odometry driver broadcasts it.
        """
        self.write(TF_TOPIC, TF_TYPE, tf_msg(stamp_ns, transforms), stamp_ns)

    def write_pose(self, odom_topic: str | None, stamp_ns: int, T_odom_base, frame_id: str = "odom",
                   child_frame_id: str = "base_link", **twist) -> None:
        """
        Write the vehicle pose both ways a robot publishes it.

        nav_msgs/Odometry on odom_topic (None = none) and odom -> base_link on /tf.
        """
        if odom_topic is not None:
            self.write_odometry(odom_topic, stamp_ns, T_odom_base, frame_id, child_frame_id,
                                **twist)
        self.write_tf(stamp_ns, [(frame_id, child_frame_id, T_odom_base)])


def odometry_msg(stamp_ns: int, T_odom_base, frame_id: str = "odom",
                 child_frame_id: str = "base_link", linear_velocity=(0.0, 0.0, 0.0),
                 angular_velocity=(0.0, 0.0, 0.0)):
    """Build a rosbags nav_msgs/msg/Odometry (zero covariances)."""
    types = jazzy_typestore().types
    vec = types["geometry_msgs/msg/Vector3"]
    return types[ODOM_TYPE](
        header=rosbags_header(stamp_ns, frame_id), child_frame_id=child_frame_id,
        pose=types["geometry_msgs/msg/PoseWithCovariance"](
            pose=_rosbags_pose(T_odom_base), covariance=np.zeros(36)),
        twist=types["geometry_msgs/msg/TwistWithCovariance"](
            twist=types["geometry_msgs/msg/Twist"](linear=vec(*map(float, linear_velocity)),
                                                   angular=vec(*map(float, angular_velocity))),
            covariance=np.zeros(36)))


def tf_msg(stamp_ns: int, transforms: Iterable[tuple[str, str, Any]]):
    """Build a rosbags tf2_msgs/msg/TFMessage from (parent, child, T_parent_child) entries."""
    types = jazzy_typestore().types
    msgs = []
    for parent, child, T in transforms:
        T = np.asarray(T, dtype=np.float64)
        q = matrix_to_quat(T[:3, :3])
        msgs.append(types["geometry_msgs/msg/TransformStamped"](
            header=rosbags_header(stamp_ns, parent), child_frame_id=child,
            transform=types["geometry_msgs/msg/Transform"](
                translation=types["geometry_msgs/msg/Vector3"](*map(float, T[:3, 3])),
                rotation=types["geometry_msgs/msg/Quaternion"](*map(float, q)))))
    return types[TF_TYPE](transforms=msgs)


def _rosbags_pose(T):
    types = jazzy_typestore().types
    T = np.asarray(T, dtype=np.float64)
    q = matrix_to_quat(T[:3, :3])
    return types["geometry_msgs/msg/Pose"](
        position=types["geometry_msgs/msg/Point"](*map(float, T[:3, 3])),
        orientation=types["geometry_msgs/msg/Quaternion"](*map(float, q)))


def _latched_qos():
    """/tf_static is recorded transient-local (latched), as ros2 bag records it."""
    zero = QosTime(0, 0)
    return [Qos(QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL,
                zero, zero, QosLiveliness.AUTOMATIC, zero, False)]
