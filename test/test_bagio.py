"""Bag reading and writing: formats, topic detection, extrinsics, poses, errors, determinism."""
from __future__ import annotations

import hashlib
import json
import logging
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag1 import Writer as Ros1Writer
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from helpers.bags import LIDAR_HEIGHT, odometry_message, write_street_bag
from helpers.poses import rot_z
from occ_forecast_ros.io.bags import BagError, BagReader, BagWriter, odometry_msg
from occ_forecast_ros.cli import main
from occ_forecast_ros.config import Config, HorizonConfig
from occ_forecast_ros.io.pointcloud2 import (jazzy_typestore, pack_points, rosbags_header,
                                             to_rosbags_cloud)
from occ_forecast_ros.io.transforms import invert, make_transform, matrix_to_quat

S = 1_000_000_000  # 1 s in ns
T0 = 50 * S


def odom_pose(t: float) -> np.ndarray:
    """Return the pose of a vehicle driving a gentle left curve at 5 m/s."""
    return make_transform(rot_z(0.1 * t), (5 * t, 0.2 * t * t, 0.01 * t))


def cloud_points(k: int, n: int = 200) -> np.ndarray:
    rng = np.random.default_rng(k)
    return rng.uniform(-30, 30, size=(n, 3)).astype(np.float32)


T_BASE_MOUNT = make_transform(rot_z(0.05), (1.2, 0.0, 1.5))
T_MOUNT_LIDAR = make_transform(rot_z(-0.3), (0.1, -0.05, 0.25))


def write_synthetic(path: Path, n_clouds: int = 10, *, cloud_topics=("/points",),
                    odom_topics=("/odom",), tf=True, lidar_frame="lidar", odom_rate=50,
                    cloud_offset_s=0.013, n_points=200, extra_odom_s=0.2) -> Path:
    """
    Write odometry at odom_rate Hz, clouds at 10 Hz and a two-link /tf_static chain.

    The clouds are offset from the odometry stamps; the chain is
    base_link -> lidar_mount -> lidar.
    """
    with BagWriter(path) as bag:
        if tf:
            bag.write_tf_static(T0, [("base_link", "lidar_mount", T_BASE_MOUNT),
                                     ("lidar_mount", lidar_frame, T_MOUNT_LIDAR)])
        events = []
        duration = (n_clouds - 1) * 0.1 + cloud_offset_s + extra_odom_s
        for i in range(int(duration * odom_rate) + 1):
            events.append((T0 + i * S // odom_rate, "odom", None))
        for k in range(n_clouds):
            events.append((T0 + int((k * 0.1 + cloud_offset_s) * S), "cloud", k))
        for stamp, kind, k in sorted(events, key=lambda e: e[0]):
            if kind == "odom":
                for topic in odom_topics:
                    bag.write_odometry(topic, stamp, odom_pose((stamp - T0) / S))
            else:
                pts = cloud_points(k, n_points)
                for topic in cloud_topics:
                    bag.write_cloud(topic, stamp, lidar_frame,
                                    {"xyz": pts, "intensity": np.full(len(pts), k, np.float32),
                                     "ring": (np.arange(len(pts)) % 32).astype(np.uint16)})
    return path


def test_write_read_round_trip_with_tf_chain_and_interpolation(tmp_path):
    bag = write_synthetic(tmp_path / "bag")
    assert sorted(p.name for p in bag.iterdir()) == ["bag.mcap", "metadata.yaml"]
    reader = BagReader(bag, extra_fields=("intensity", "ring"))
    assert reader.topics() == {"/points": ("sensor_msgs/msg/PointCloud2", 10),
                               "/odom": ("nav_msgs/msg/Odometry", 56),
                               "/tf_static": ("tf2_msgs/msg/TFMessage", 1)}
    assert (reader.cloud_topic, reader.odom_topic, reader.frame_count) == ("/points", "/odom", 10)
    T_bl = T_BASE_MOUNT @ T_MOUNT_LIDAR
    np.testing.assert_allclose(reader.T_base_lidar, T_bl, atol=1e-12)
    assert reader.T_base_lidar_source == "/tf_static"
    assert (reader.base_frame, reader.lidar_frame) == ("base_link", "lidar")
    frames = list(reader.frames())
    assert len(frames) == 10 and reader.stats == {"clouds": 10, "frames": 10, "skipped_no_pose": 0}
    for k, f in enumerate(frames):
        t = k * 0.1 + 0.013
        assert f.stamp_ns == T0 + int(t * S) and f.frame_id == "lidar"
        np.testing.assert_array_equal(f.points, cloud_points(k))
        np.testing.assert_array_equal(f.fields["intensity"], np.full(200, k, np.float32))
        assert f.fields["ring"].dtype == np.uint16
        # The cloud stamp falls between 50 Hz odometry messages: linear + slerp between
        # them matches the smooth trajectory to the curvature error of one 20 ms step.
        np.testing.assert_allclose(f.T_world_sensor, odom_pose(t) @ T_bl, atol=2e-4)
    msgs = list(reader.messages("/tf_static"))
    assert len(msgs) == 1 and msgs[0][0] == T0 and len(msgs[0][1].transforms) == 2


def test_interpolation_is_exact_for_linear_motion(tmp_path):
    with BagWriter(tmp_path / "lin") as bag:
        for i in range(5):
            bag.write_odometry("/odom", T0 + i * S // 10, make_transform(rot_z(0.1 * i), (i, 0, 0)),
                               child_frame_id="velodyne")
        bag.write_cloud("/points", T0 + S // 4, "velodyne", {"xyz": cloud_points(0)})
    reader = BagReader(tmp_path / "lin")
    (frame,) = reader.frames()
    np.testing.assert_allclose(frame.T_world_sensor, make_transform(rot_z(0.25), (2.5, 0, 0)),
                               atol=1e-12)
    assert reader.T_base_lidar_source == "identity (same frame)"


def test_single_file_mcap_output_and_bare_storage_file(tmp_path):
    single = write_synthetic(tmp_path / "one.mcap", n_clouds=3)
    assert single.is_file() and sorted(p.name for p in tmp_path.iterdir()) == ["one.mcap"]
    assert len(list(BagReader(single).frames())) == 3
    folder = write_synthetic(tmp_path / "folder", n_clouds=3)
    bare = BagReader(folder / "folder.mcap")  # the storage file alone, no metadata.yaml
    assert bare.frame_count == 3 and len(list(bare.frames())) == 3
    (folder / "metadata.yaml").unlink()  # now a folder holding one bag file: it still reads
    assert len(list(BagReader(folder).frames())) == 3


def test_paths_resolve_to_bags_one_way(tmp_path, capsys):
    """A bag file or rosbag2 folder is one bag; any other folder is a folder of bags."""
    import json

    from occ_forecast_ros.io.bags import resolve_bags
    from occ_forecast_ros.cli import main

    drives = tmp_path / "drives"
    b = write_synthetic(drives / "b.mcap", n_clouds=1)
    a = write_synthetic(drives / "a", n_clouds=1)  # a rosbag2 folder inside
    (drives / "notes.txt").write_text("not a bag")
    (drives / "empty").mkdir()  # a folder without metadata.yaml inside is not a bag
    assert resolve_bags(drives) == [a, b]
    assert resolve_bags([b, a]) == [b, a]
    assert resolve_bags(a) == [a]
    with pytest.raises(BagError, match=r"empty: folder holds no bags"):
        resolve_bags(drives / "empty")
    with pytest.raises(BagError, match=r"2 rosbag2 bags .*: a reader opens one at a time"):
        BagReader(drives)
    capsys.readouterr()
    assert main(["info", str(drives), "--json"]) == 0  # info reports each bag of the folder
    assert [info["bag"] for info in json.loads(capsys.readouterr().out)] == [str(a), str(b)]


def _write_with_storage(path: Path, plugin) -> None:
    """Write a small bag directly with rosbags in the given storage (e.g. sqlite3)."""
    ts = jazzy_typestore()
    types = ts.types
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        c_odom = writer.add_connection("/odom", "nav_msgs/msg/Odometry", typestore=ts)
        c_pts = writer.add_connection("/points", "sensor_msgs/msg/PointCloud2", typestore=ts)
        for i in range(4):
            stamp = T0 + i * S // 10
            T = odom_pose(i * 0.1)
            odom = odometry_message(types, rosbags_header(stamp, "odom"), "lidar", T)
            writer.write(c_odom, stamp, ts.serialize_cdr(odom, "nav_msgs/msg/Odometry"))
            cloud = to_rosbags_cloud(stamp, "lidar", {"xyz": cloud_points(i)})
            writer.write(c_pts, stamp, ts.serialize_cdr(cloud, "sensor_msgs/msg/PointCloud2"))


def test_sqlite3_folder_and_bare_db3_file(tmp_path):
    _write_with_storage(tmp_path / "sq", StoragePlugin.SQLITE3)
    for path in (tmp_path / "sq", tmp_path / "sq" / "sq.db3"):
        reader = BagReader(path)
        frames = list(reader.frames())
        assert len(frames) == 4
        for i, f in enumerate(frames):
            np.testing.assert_array_equal(f.points, cloud_points(i))
            np.testing.assert_allclose(f.T_world_sensor, odom_pose(i * 0.1), atol=1e-12)


def test_ros1_bags(tmp_path):
    """ROS1 .bag files (here two, split in time) read like rosbag2."""
    ts = get_typestore(Stores.ROS1_NOETIC)  # has no tf2_msgs: register TFMessage
    ts.register(get_types_from_msg("geometry_msgs/TransformStamped[] transforms",
                                   "tf2_msgs/msg/TFMessage"))
    types = ts.types

    def header(stamp, frame):
        sec, nsec = divmod(stamp, S)
        return types["std_msgs/msg/Header"](seq=0,
                                            stamp=types["builtin_interfaces/msg/Time"](sec, nsec),
                                            frame_id=frame)

    paths = []
    for part in range(2):
        path = tmp_path / f"part{part}.bag"
        paths.append(path)
        with Ros1Writer(path) as writer:
            c_odom = writer.add_connection("/odom", "nav_msgs/msg/Odometry", typestore=ts)
            c_pts = writer.add_connection("/velodyne_points", "sensor_msgs/msg/PointCloud2",
                                          typestore=ts)
            c_tf = writer.add_connection("/tf_static", "tf2_msgs/msg/TFMessage", typestore=ts)
            q = matrix_to_quat(T_BASE_MOUNT[:3, :3])
            tf = types["tf2_msgs/msg/TFMessage"](transforms=[
                types["geometry_msgs/msg/TransformStamped"](
                    header=header(T0, "base_link"), child_frame_id="velodyne",
                    transform=types["geometry_msgs/msg/Transform"](
                        translation=types["geometry_msgs/msg/Vector3"](*T_BASE_MOUNT[:3, 3]),
                        rotation=types["geometry_msgs/msg/Quaternion"](*q)))])
            writer.write(c_tf, T0, ts.serialize_ros1(tf, "tf2_msgs/msg/TFMessage"))
            for i in range(part * 3, part * 3 + 3):
                stamp = T0 + i * S // 10
                T = odom_pose(i * 0.1)
                odom = odometry_message(types, header(stamp, "odom"), "base_link", T)
                writer.write(c_odom, stamp, ts.serialize_ros1(odom, "nav_msgs/msg/Odometry"))
                fields, step, data = pack_points({"xyz": cloud_points(i)})
                cloud = types["sensor_msgs/msg/PointCloud2"](
                    header=header(stamp, "velodyne"), height=1, width=len(data) // step,
                    fields=[types["sensor_msgs/msg/PointField"](
                        name=n, offset=o, datatype=d, count=c) for n, o, d, c in fields],
                    is_bigendian=False, point_step=step, row_step=len(data),
                    data=np.frombuffer(data, np.uint8), is_dense=True)
                writer.write(c_pts, stamp, ts.serialize_ros1(cloud, "sensor_msgs/msg/PointCloud2"))
    reader = BagReader(paths)
    assert reader.cloud_topic == "/velodyne_points" and reader.frame_count == 6
    np.testing.assert_allclose(reader.T_base_lidar, T_BASE_MOUNT, atol=1e-12)
    frames = list(reader.frames())
    assert [f.stamp_ns for f in frames] == [T0 + i * S // 10 for i in range(6)]
    for i, f in enumerate(frames):
        np.testing.assert_array_equal(f.points, cloud_points(i))
        np.testing.assert_allclose(f.T_world_sensor, odom_pose(i * 0.1) @ T_BASE_MOUNT, atol=1e-12)
    with pytest.raises(BagError, match=r"cannot mix ROS1 .bag files with rosbag2 bags"):
        BagReader([paths[0], write_synthetic(tmp_path / "r2", n_clouds=1)])


def test_topic_detection_lists_candidates_and_names_the_option(tmp_path):
    bag = write_synthetic(tmp_path / "two", n_clouds=2,
                          cloud_topics=("/front/points", "/rear/points"),
                          odom_topics=("/odom", "/odom_filtered"))
    with pytest.raises(BagError, match=r"two: several sensor_msgs/msg/PointCloud2 topics: "
                                       r"/front/points, /rear/points; choose one with "
                                       r"cloud_topic= \(command line: --cloud-topic\)"):
        BagReader(bag)
    with pytest.raises(BagError, match=r"several nav_msgs/msg/Odometry topics: "
                                       r"/odom, /odom_filtered; choose one with "
                                       r"odom_topic= \(command line: --odom-topic\)"):
        BagReader(bag, cloud_topic="/rear/points")
    reader = BagReader(bag, cloud_topic="/rear/points", odom_topic="/odom_filtered")
    assert len(list(reader.frames())) == 2
    with pytest.raises(BagError, match=r"no topic '/top/points'; "
                                       r"sensor_msgs/msg/PointCloud2 topics: "
                                       r"/front/points, /rear/points"):
        BagReader(bag, cloud_topic="/top/points")
    with pytest.raises(BagError, match=r"topic '/odom' is nav_msgs/msg/Odometry, "
                                       r"not sensor_msgs/msg/PointCloud2"):
        BagReader(bag, cloud_topic="/odom")
    no_odom = write_synthetic(tmp_path / "noodom", n_clouds=1, odom_topics=())
    with pytest.raises(BagError, match=r"noodom: no poses: no nav_msgs/msg/Odometry topic "
                                       r"and no /tf \(topics: /points, /tf_static\); add them "
                                       r"with LiDAR odometry: occ-forecast odometry .*noodom "
                                       r"--out BAG_WITH_POSES"):
        BagReader(no_odom)


def test_extrinsics_from_argument_or_error(tmp_path, caplog):
    bag = write_synthetic(tmp_path / "notf", n_clouds=2, tf=False)
    with pytest.raises(BagError, match=r"notf: no transform from the odometry child frame "
                                       r"'base_link' to the cloud frame 'lidar'"
                                       r".*pass T_base_lidar"):
        list(BagReader(bag).frames())
    T = make_transform(rot_z(0.5), (1, 2, 3))
    reader = BagReader(bag, T_base_lidar=T)
    np.testing.assert_allclose(reader.T_base_lidar, T)
    assert reader.T_base_lidar_source == "argument"
    f = next(reader.frames())
    np.testing.assert_allclose(f.T_world_sensor, odom_pose(0.013) @ T, atol=2e-4)
    # /tf_static wins over the argument, with a warning.
    tf_bag = write_synthetic(tmp_path / "tf", n_clouds=1)
    with caplog.at_level(logging.WARNING, logger="occ_forecast_ros.io.bags"):
        reader = BagReader(tf_bag, T_base_lidar=T)
        np.testing.assert_allclose(reader.T_base_lidar, T_BASE_MOUNT @ T_MOUNT_LIDAR, atol=1e-12)
    assert "the T_base_lidar argument, which differs, is not used" in caplog.text
    # Same frame ids and nothing known: identity, with a warning.
    caplog.clear()
    same = write_synthetic(tmp_path / "same", n_clouds=1, tf=False, lidar_frame="base_link")
    with caplog.at_level(logging.WARNING, logger="occ_forecast_ros.io.bags"):
        np.testing.assert_array_equal(BagReader(same).T_base_lidar, np.eye(4))
    assert "using identity" in caplog.text


def test_tf_chain_through_a_common_ancestor(tmp_path):
    """base_link and the lidar both hang off base_footprint."""
    T_fp_base = make_transform(t=(0, 0, 0.3))
    T_fp_lidar = make_transform(rot_z(0.2), (1.0, 0.0, 1.9))
    with BagWriter(tmp_path / "anc") as bag:
        bag.write_tf_static(T0, [("base_footprint", "base_link", T_fp_base),
                                 ("base_footprint", "lidar", T_fp_lidar)])
        bag.write_odometry("/odom", T0, np.eye(4))
        bag.write_cloud("/points", T0, "lidar", {"xyz": cloud_points(0)})
    np.testing.assert_allclose(BagReader(tmp_path / "anc").T_base_lidar,
                               invert(T_fp_base) @ T_fp_lidar, atol=1e-12)


def test_clouds_outside_the_odometry_are_skipped_or_raise(tmp_path):
    # Odometry stops half a second before the last cloud.
    bag = write_synthetic(tmp_path / "short", n_clouds=10, extra_odom_s=-0.5)
    reader = BagReader(bag, max_extrapolation_s=0.1)
    frames = list(reader.frames())
    # The last odometry is at 0.4 s: the cloud at 0.413 s is extrapolated, those at
    # 0.513 .. 0.913 s lie more than 0.1 s beyond it.
    assert len(frames) == 5 and reader.stats["skipped_no_pose"] == 5
    wider = BagReader(bag, max_extrapolation_s=0.6)
    assert len(list(wider.frames())) == 10
    strict = BagReader(bag, pose_errors="error")
    with pytest.raises(BagError, match=r"short: no pose for the cloud at \d+ ns: "
                                       r"stamp .* after the last pose"):
        list(strict.frames())
    with pytest.raises(ValueError, match=r"pose_errors = 'ignore' is not one of skip, error"):
        BagReader(bag, pose_errors="ignore")


def test_bad_clouds_and_frame_changes_name_the_bag(tmp_path):
    with BagWriter(tmp_path / "badcloud") as bag:
        bag.write_odometry("/odom", T0, np.eye(4), child_frame_id="lidar")
        bag.write_odometry("/odom", T0 + S, np.eye(4), child_frame_id="lidar")
        msg = to_rosbags_cloud(T0, "lidar", {"xyz": cloud_points(0)})
        msg.fields = [f for f in msg.fields if f.name != "z"]
        bag.write("/points", "sensor_msgs/msg/PointCloud2", msg, T0)
    with pytest.raises(BagError, match=r"badcloud: cloud at 50000000000 ns on '/points': "
                                       r"cloud has no z field"):
        list(BagReader(tmp_path / "badcloud").frames())
    with BagWriter(tmp_path / "frames") as bag:
        bag.write_odometry("/odom", T0, np.eye(4), child_frame_id="lidar")
        bag.write_odometry("/odom", T0 + S, np.eye(4), child_frame_id="lidar")
        bag.write_cloud("/points", T0, "lidar", {"xyz": cloud_points(0)})
        bag.write_cloud("/points", T0 + S // 2, "other", {"xyz": cloud_points(1)})
    with pytest.raises(BagError, match=r"frames: cloud at 50500000000 ns on '/points' "
                                       r"is in frame 'other', earlier clouds in 'lidar'"):
        list(BagReader(tmp_path / "frames").frames())


def test_paths_that_are_not_bags(tmp_path):
    with pytest.raises(BagError, match=r"missing.mcap: no such bag file or folder"):
        BagReader(tmp_path / "missing.mcap")
    (tmp_path / "x.txt").write_text("hello")
    with pytest.raises(BagError, match=r"x.txt: unknown bag format '.txt'"):
        BagReader(tmp_path / "x.txt")
    (tmp_path / "empty").mkdir()
    with pytest.raises(BagError, match=r"empty: folder holds no bags"):
        BagReader(tmp_path / "empty")
    with pytest.raises(BagError, match="no bag path given"):
        BagReader([])


@pytest.mark.parametrize("name", ["garbage.mcap", "garbage.db3", "garbage.bag"])
def test_garbage_files_give_bag_error_naming_the_file(tmp_path, name):
    path = tmp_path / name
    path.write_bytes(np.random.default_rng(0).bytes(5000))
    with pytest.raises(BagError, match=rf"{name}: not a readable bag"):
        BagReader(path)


@pytest.mark.parametrize("keep", [0.5, 0.9, 0.999])
def test_truncated_bags_give_their_whole_chunks(tmp_path, keep):
    # io/bag_recovery reads what survives; test/test_bag_recovery.py has the details.
    bag = write_synthetic(tmp_path / "cut.mcap", n_clouds=20, n_points=20000)
    whole = [f.stamp_ns for f in BagReader(bag).frames(points=False)]
    data = bag.read_bytes()
    bag.write_bytes(data[: int(len(data) * keep)])
    reader = BagReader(bag)
    stamps = [f.stamp_ns for f in reader.frames(points=False)]
    assert reader.damage is not None and reader.damage.truncated
    assert reader.damage.describe().startswith(f"{bag}: damaged mcap bag")
    assert 0 < len(stamps) < len(whole) and stamps == whole[:len(stamps)]


def test_truncated_folder_bag(tmp_path):
    bag = write_synthetic(tmp_path / "cutdir", n_clouds=5, n_points=20000)
    storage = bag / "cutdir.mcap"
    storage.write_bytes(storage.read_bytes()[:100_000])  # inside the first chunk: nothing whole
    with pytest.raises(BagError, match=r"cutdir: no sensor_msgs/msg/PointCloud2 topic "
                                       r"\(topics: none; damaged mcap bag, .*truncated at byte "
                                       r"43 of 100000 .*0 messages recovered\)"):
        list(BagReader(bag).frames())


def _digest(path: Path) -> dict[str, str]:
    files = sorted(path.rglob("*")) if path.is_dir() else [path]
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in files if p.is_file()}


def test_compressed_bags_are_deterministic_and_read_back(tmp_path):
    paths = []
    for name in ("a/bag.mcap", "b/bag.mcap"):
        with BagWriter(tmp_path / name, compress=True) as bag:
            bag.write_odometry("/odom", T0, np.eye(4), child_frame_id="lidar")
            bag.write_odometry("/odom", T0 + S, np.eye(4), child_frame_id="lidar")
            for k in range(5):
                pts = np.round(cloud_points(k, 20000), 2)  # compressible, like real ranges
                bag.write_cloud("/points", T0 + k * S // 10, "lidar", {"xyz": pts})
        paths.append(tmp_path / name)
    assert paths[0].read_bytes() == paths[1].read_bytes()
    with BagWriter(tmp_path / "plain.mcap") as bag:
        for k in range(5):
            bag.write_cloud("/points", T0 + k * S // 10, "lidar",
                            {"xyz": np.round(cloud_points(k, 20000), 2)})
    assert paths[0].stat().st_size < 0.8 * (tmp_path / "plain.mcap").stat().st_size
    frames = list(BagReader(paths[0]).frames())
    assert len(frames) == 5
    np.testing.assert_array_equal(frames[3].points, np.round(cloud_points(3, 20000), 2))


def test_writer_output_is_deterministic(tmp_path):
    a = _digest(write_synthetic(tmp_path / "a" / "bag", n_clouds=4))
    b1 = _digest(write_synthetic(tmp_path / "a" / "one.mcap", n_clouds=4))
    time.sleep(1.1)  # a wall-clock second later: nothing time-dependent may change
    b = _digest(write_synthetic(tmp_path / "b" / "bag", n_clouds=4))
    b2 = _digest(write_synthetic(tmp_path / "b" / "one.mcap", n_clouds=4))
    assert a == b and set(a) == {"bag.mcap", "metadata.yaml"}
    assert b1 == b2
    year = time.strftime("%Y").encode()
    for path in (tmp_path / "a" / "bag" / "bag.mcap", tmp_path / "a" / "bag" / "metadata.yaml",
                 tmp_path / "a" / "one.mcap"):
        assert year not in path.read_bytes()


def test_writer_refuses_to_overwrite_and_writes_any_message(tmp_path):
    path = write_synthetic(tmp_path / "w", n_clouds=1)
    with pytest.raises(BagError, match=r"w: exists already \(not overwriting\)"):
        with BagWriter(path):
            pass
    types = jazzy_typestore().types
    with BagWriter(path, overwrite=True) as bag:
        marker = types["visualization_msgs/msg/MarkerArray"](markers=[])
        bag.write("/markers", "visualization_msgs/msg/MarkerArray", marker, T0)
        with pytest.raises(BagError, match=r"topic '/markers' already holds "
                                           r"visualization_msgs/msg/MarkerArray"):
            bag.write_odometry("/markers", T0, np.eye(4))
    # BagReader wants clouds; this bag has only markers
    with AnyReader([path], default_typestore=jazzy_typestore()) as r:
        assert {c.topic for c in r.connections} == {"/markers"}
    (tmp_path / "notabag").mkdir()
    (tmp_path / "notabag" / "keep.txt").write_text("x")
    with pytest.raises(BagError, match=r"notabag: exists and is not a bag; not removing it"):
        with BagWriter(tmp_path / "notabag", overwrite=True):
            pass
    assert (tmp_path / "notabag" / "keep.txt").exists()


def test_writing_outside_the_context_manager_is_refused(tmp_path):
    writer = BagWriter(tmp_path / "closed")
    with pytest.raises(BagError, match=r"closed: bag is not open "
                                       r"\(use BagWriter as a context manager\)"):
        writer.write_odometry("/odom", T0, np.eye(4))
    with writer:
        writer.write_odometry("/odom", T0, np.eye(4))
    with pytest.raises(BagError, match=r"bag is not open"):
        writer.write_odometry("/odom", T0 + 1, np.eye(4))


def test_a_failed_write_leaves_no_half_bag(tmp_path):
    with pytest.raises(RuntimeError, match="boom"):
        with BagWriter(tmp_path / "half.mcap") as bag:
            bag.write_odometry("/odom", T0, np.eye(4))
            raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def test_frames_stream_without_loading_the_bag(tmp_path):
    bag = write_synthetic(tmp_path / "big.mcap", n_clouds=40, n_points=60_000)
    size = bag.stat().st_size
    assert size > 30e6
    reader = BagReader(bag)
    tracemalloc.start()
    count = 0
    for frame in reader.frames():
        count += len(frame.points) > 0
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert count == 40
    assert peak < size / 4, f"peak {peak / 1e6:.1f} MB while streaming a {size / 1e6:.1f} MB bag"


def test_truncated_sqlite3_bag(tmp_path):
    _write_with_storage(tmp_path / "sq", StoragePlugin.SQLITE3)
    db = tmp_path / "sq" / "sq.db3"
    db.write_bytes(db.read_bytes()[: db.stat().st_size // 2])
    reader = BagReader(db)  # rosbags calls it malformed; the rows that read are kept
    assert reader.damage is not None and reader.damage.storage == "sqlite3"
    assert "sq.db3: damaged sqlite3 bag" in reader.damage.describe()


def test_info_command(tmp_path, capsys):
    bag = write_synthetic(tmp_path / "info.mcap", n_clouds=10)
    preset = tmp_path / "h.yaml"
    Config(name="two-two", horizon=HorizonConfig(2, 2, 0.1, 0.1, 0.03)).save_yaml(preset)
    assert main(["info", str(bag), "--preset", str(preset)]) == 0
    out = capsys.readouterr().out
    lines = [line.split() for line in out.splitlines()]
    assert ["/points", "10", "sensor_msgs/msg/PointCloud2"] in lines
    assert ["/odom", "56", "nav_msgs/msg/Odometry"] in lines
    assert ["/tf_static", "1", "tf2_msgs/msg/TFMessage"] in lines
    assert "cloud topic: /points (frame 'lidar')" in out
    assert "odometry topic: /odom (child frame 'base_link')" in out
    assert "T_base_lidar (/tf_static):" in out
    assert "frames: 10 of 10 clouds have a pose (0 skipped" in out
    assert "samples (two-two): 7 built from 10 windows; 3 skipped for missing frames" in out
    assert main(["info", str(bag), "--preset", "kitti-1s", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    # kitti-1s spans 1.8 s (5 in / 5 out at 0.2 s): 0.9 s of clouds give no sample.
    assert info["samples"]["built"] == 0 and info["samples"]["skipped_missing_frames"] == 10
    np.testing.assert_allclose(info["T_base_lidar"], T_BASE_MOUNT @ T_MOUNT_LIDAR, atol=1e-6)

    two = write_synthetic(tmp_path / "two", n_clouds=1, cloud_topics=("/a", "/b"))
    assert main(["info", str(two)]) == 2
    assert "choose one with cloud_topic= (command line: --cloud-topic)" in capsys.readouterr().err
    assert main(["info", str(two), "--cloud-topic", "/b"]) == 0
    capsys.readouterr()
    notf = write_synthetic(tmp_path / "notf", n_clouds=1, tf=False)
    assert main(["info", str(notf), "--T-base-lidar", "1,2"]) == 2
    assert ("--T-base-lidar '1,2': expected x,y,z,qx,qy,qz,qw (7 numbers), got 2"
            in capsys.readouterr().err)
    assert main(["info", str(notf), "--T-base-lidar", "0,0,1.5,0,0,0,1", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["T_base_lidar_source"] == "argument" and info["T_base_lidar"][2][3] == 1.5
    assert main(["info", str(bag), "--preset", "nope"]) == 2
    assert "unknown preset 'nope'" in capsys.readouterr().err


def test_topics_without_messages_and_changing_odometry_frames(tmp_path):
    ts = jazzy_typestore()
    for name, odom_count, cloud_count in (("noclouds", 2, 0), ("noodommsgs", 0, 1)):
        with Writer(tmp_path / name, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
            c_odom = writer.add_connection("/odom", "nav_msgs/msg/Odometry", typestore=ts)
            c_pts = writer.add_connection("/points", "sensor_msgs/msg/PointCloud2", typestore=ts)
            for i in range(odom_count):
                odom = odometry_msg(T0 + i, np.eye(4), child_frame_id="lidar")
                writer.write(c_odom, T0 + i, ts.serialize_cdr(odom, "nav_msgs/msg/Odometry"))
            for i in range(cloud_count):
                cloud = to_rosbags_cloud(T0, "lidar", {"xyz": cloud_points(0)})
                writer.write(c_pts, T0, ts.serialize_cdr(cloud, "sensor_msgs/msg/PointCloud2"))
    with pytest.raises(BagError, match=r"noclouds: cloud topic '/points' has no messages"):
        list(BagReader(tmp_path / "noclouds").frames())
    with pytest.raises(BagError, match=r"noodommsgs: odometry topic '/odom' has no messages"):
        list(BagReader(tmp_path / "noodommsgs").frames())
    with BagWriter(tmp_path / "switch") as bag:
        bag.write_odometry("/odom", T0, np.eye(4), child_frame_id="base_link")
        bag.write_odometry("/odom", T0 + S, np.eye(4), child_frame_id="base_footprint")
        bag.write_cloud("/points", T0, "base_link", {"xyz": cloud_points(0)})
    with pytest.raises(BagError, match=r"switch: odometry on '/odom' changes child_frame_id "
                                       r"\(base_footprint, base_link\)"):
        list(BagReader(tmp_path / "switch").frames())


def test_poses_from_tf_when_the_bag_has_no_odometry(tmp_path, capsys):
    """A bag whose poses are only on /tf: the odom -> base_link chain, at each cloud stamp."""
    with_odom, tf_only = tmp_path / "odom", tmp_path / "tf_only"
    write_street_bag(with_odom, n_frames=6)
    write_street_bag(tf_only, n_frames=6, odom_topic=None)
    reader = BagReader(tf_only)
    assert reader.odom_topic is None and reader.pose_source == "/tf odom -> base_link"
    expected = list(BagReader(with_odom).frames())
    frames = list(reader.frames())
    assert [f.stamp_ns for f in frames] == [f.stamp_ns for f in expected]
    for f, e in zip(frames, expected):
        np.testing.assert_allclose(f.T_world_sensor, e.T_world_sensor, atol=1e-9)
    assert reader.T_base_lidar[2, 3] == pytest.approx(LIDAR_HEIGHT)
    assert main(["info", str(tf_only), "--preset", "cpu-1s"]) == 0
    assert "poses: /tf odom -> base_link" in capsys.readouterr().out
    # Frames named that the bag's /tf does not have: the error names the frames and the fix.
    with pytest.raises(BagError, match=r"no nav_msgs/msg/Odometry topic, and /tf has no chain "
                                       r"'map' -> 'base_link' \(frames on /tf: base_link, "
                                       r"lidar, odom\); name the frames \(command line: "
                                       r"--odom-frame, --base-frame\) or add poses with LiDAR "
                                       r"odometry: occ-forecast odometry"):
        list(BagReader(tf_only, odom_frame="map").frames())
    assert main(["info", str(tf_only), "--odom-frame", "map"]) == 2
    assert "--odom-frame, --base-frame" in capsys.readouterr().err


def test_info_train_evaluate_name_the_fix_for_a_bag_without_poses(tmp_path, capsys):
    bag = write_synthetic(tmp_path / "driver_only", n_clouds=2, odom_topics=())
    fix = f"add them with LiDAR odometry: occ-forecast odometry {bag} --out BAG_WITH_POSES"
    for command, args in (("info", []),
                          ("train", ["--preset", "cpu-1s", "--out", str(tmp_path / "t")]),
                          ("evaluate", ["--baseline-only", "--preset", "cpu-1s", "--out",
                                        str(tmp_path / "e"), "--no-progress"])):
        assert main([command, *args, str(bag)]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"occ-forecast {command}: error: {bag}: no poses: no "
                              "nav_msgs/msg/Odometry topic and no /tf"), err
        assert fix in err
