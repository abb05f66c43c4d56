"""KITTI odometry -> rosbag2 on the six real scans of sequence 00."""
from __future__ import annotations

import shutil

import numpy as np
import pytest

from helpers.bags import assert_tf_carries_odometry
from occ_forecast_ros.io.bags import BagReader
from occ_forecast_ros.cli import main as cli_main
from occ_forecast_ros.convert.kitti import (DEFAULT_START_STAMP_NS, T_BASE_VELODYNE, KittiError,
                                            convert_kitti, read_calib_tr, read_poses, read_scan,
                                            read_times)


def kitti_lidar_poses(kitti_dir):
    """inv(Tr) @ P @ Tr straight from the files (independently of the converter)."""
    rows = np.loadtxt(kitti_dir / "poses.txt")
    tr_line = next(line for line in (kitti_dir / "calib.txt").read_text().splitlines()
                   if line.startswith("Tr:"))
    Tr = np.eye(4)
    Tr[:3] = np.array(tr_line.split()[1:], dtype=float).reshape(3, 4)
    P = np.tile(np.eye(4), (len(rows), 1, 1))
    P[:, :3] = rows.reshape(-1, 3, 4)
    return np.linalg.inv(Tr) @ P @ Tr


def test_convert_and_read_back(kitti_dir, tmp_path):
    out = tmp_path / "seq00"
    assert convert_kitti(kitti_dir, out, progress=False) == 6
    reader = BagReader(out, extra_fields=("intensity",))
    assert reader.topics() == {"/points": ("sensor_msgs/msg/PointCloud2", 6),
                               "/odom": ("nav_msgs/msg/Odometry", 6),
                               "/tf": ("tf2_msgs/msg/TFMessage", 6),
                               "/tf_static": ("tf2_msgs/msg/TFMessage", 1)}
    assert_tf_carries_odometry(reader)
    np.testing.assert_allclose(reader.T_base_lidar, T_BASE_VELODYNE)
    assert (reader.base_frame, reader.lidar_frame) == ("base_link", "velodyne")
    frames = list(reader.frames())
    times = np.loadtxt(kitti_dir / "times.txt")
    expected_poses = kitti_lidar_poses(kitti_dir)
    for i, frame in enumerate(frames):
        raw = np.fromfile(kitti_dir / "velodyne" / f"{i:06d}.bin", dtype=np.float32).reshape(-1, 4)
        assert len(frame.points) == len(raw) > 120_000
        np.testing.assert_array_equal(frame.points, raw[:, :3])
        np.testing.assert_array_equal(frame.fields["intensity"], raw[:, 3])
        assert frame.stamp_ns == DEFAULT_START_STAMP_NS + round(times[i] * 1e9)
        # Exact up to the re-orthonormalisation of KITTI's 7-digit rotations (quaternion in
        # the odometry message): 1e-6 is float32 precision of a unit rotation.
        np.testing.assert_allclose(frame.T_world_sensor, expected_poses[i], atol=1e-6)
        assert frame.frame_id == "velodyne"
    assert [len(f.points) for f in frames] == [124668, 124605, 124478, 124167, 123969, 123924]
    # Scan 0 is the origin of the odom frame.
    np.testing.assert_allclose(frames[0].T_world_sensor, np.eye(4), atol=1e-6)
    # base_link sits on the ground 1.73 m below the Velodyne.
    (_, odom0), = [m for m in reader.messages("/odom")][:1]
    assert odom0.header.frame_id == "odom" and odom0.child_frame_id == "base_link"
    assert abs(odom0.pose.pose.position.z + 1.73) < 1e-6


def test_excerpt_keeps_the_sequence_stamps_and_poses(kitti_dir, tmp_path):
    out = tmp_path / "part.mcap"
    assert convert_kitti(kitti_dir, out, start=2, count=3, progress=False) == 3
    frames = list(BagReader(out).frames())
    times = np.loadtxt(kitti_dir / "times.txt")
    assert [f.stamp_ns for f in frames] == [DEFAULT_START_STAMP_NS + round(times[i] * 1e9)
                                            for i in (2, 3, 4)]
    np.testing.assert_allclose(frames[0].T_world_sensor, kitti_lidar_poses(kitti_dir)[2], atol=1e-6)
    assert out.is_file()


def test_progress_bar(kitti_dir, tmp_path, capsys):
    convert_kitti(kitti_dir, tmp_path / "p", count=2, progress=True)
    assert "KITTI kitti_odometry_seq00" in capsys.readouterr().err


def test_readers(kitti_dir):
    assert read_scan(kitti_dir / "velodyne" / "000000.bin").shape == (124668, 4)
    assert read_poses(kitti_dir / "poses.txt").shape == (4541, 4, 4)
    assert read_times(kitti_dir / "times.txt").shape == (4541,)
    assert read_calib_tr(kitti_dir / "calib.txt")[3, 3] == 1


@pytest.fixture
def kitti_copy(kitti_dir, tmp_path):
    seq = tmp_path / "seq"
    (seq / "velodyne").mkdir(parents=True)
    for name in ("calib.txt", "poses.txt", "times.txt"):
        shutil.copy(kitti_dir / name, seq / name)
    for i in range(2):
        shutil.copy(kitti_dir / "velodyne" / f"{i:06d}.bin", seq / "velodyne")
    for p in seq.rglob("*"):
        p.chmod(0o644 if p.is_file() else 0o755)
    return seq


@pytest.mark.parametrize("missing", ["calib.txt", "poses.txt", "times.txt"])
def test_missing_files_are_named(kitti_copy, tmp_path, missing):
    (kitti_copy / missing).unlink()
    with pytest.raises(KittiError, match=rf"KITTI sequence is missing {missing}: .*seq/{missing}"):
        convert_kitti(kitti_copy, tmp_path / "out", progress=False)
    assert not (tmp_path / "out").exists()


def test_malformed_inputs_are_named(kitti_copy, tmp_path):
    with pytest.raises(KittiError, match=r"KITTI sequence folder not found: .*nowhere"):
        convert_kitti(tmp_path / "nowhere", tmp_path / "o1", progress=False)
    (kitti_copy / "velodyne" / "000001.bin").write_bytes(b"\0" * 10)
    with pytest.raises(KittiError, match=r"000001.bin: 10 bytes is not a whole number "
                                         r"of 16-byte points"):
        convert_kitti(kitti_copy, tmp_path / "o2", progress=False)
    assert not (tmp_path / "o2").exists()  # no half-written bag is left behind
    (kitti_copy / "calib.txt").write_text("P0: 1 2 3\n")
    with pytest.raises(KittiError, match=r"calib.txt: no 'Tr:' line"):
        convert_kitti(kitti_copy, tmp_path / "o3", progress=False)
    (kitti_copy / "calib.txt").write_text("Tr: 1 2 3\n")
    with pytest.raises(KittiError, match=r"calib.txt: Tr has 3 values, expected 12"):
        convert_kitti(kitti_copy, tmp_path / "o4", progress=False)
    (kitti_copy / "calib.txt").write_text("Tr: 1 0 0 0 0 1 0 0 0 0 1 0\n")
    (kitti_copy / "poses.txt").write_text("1 0 0 0 0 1 0 0 0 0 1 0\n")
    with pytest.raises(KittiError, match=r"poses.txt: 1 poses, none for scan 1"):
        convert_kitti(kitti_copy, tmp_path / "o5", progress=False)
    with pytest.raises(KittiError, match=r"no scans from index 7 on \(scans 0..1\)"):
        convert_kitti(kitti_copy, tmp_path / "o6", start=7, progress=False)
    for i in range(2):
        (kitti_copy / "velodyne" / f"{i:06d}.bin").unlink()
    with pytest.raises(KittiError, match=r"velodyne: no .bin scans"):
        convert_kitti(kitti_copy, tmp_path / "o7", progress=False)
    shutil.rmtree(kitti_copy / "velodyne")
    with pytest.raises(KittiError, match=r"KITTI sequence is missing the velodyne/ folder"):
        convert_kitti(kitti_copy, tmp_path / "o8", progress=False)


def test_a_label_file_that_does_not_fit_its_scan_is_named(kitti_copy, tmp_path, capsys):
    (kitti_copy / "labels").mkdir()
    (kitti_copy / "labels" / "000001.label").write_bytes(b"\0" * 12)
    rc = cli_main(["convert", "kitti", str(kitti_copy), "--out", str(tmp_path / "o.mcap"),
                   "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2
    assert "occ-forecast convert: error: " in err
    assert "000001.label: 12 bytes, but its scan has 124605 points" in err
