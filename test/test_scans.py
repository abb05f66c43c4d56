"""Folders of scans: PCD and KITTI .bin sweeps, pose files, and `convert pcd` to a bag."""
from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest
from pypcd4 import Encoding, PointCloud

from helpers.bags import assert_tf_carries_odometry
from helpers.processes import PYTHON, REPO
from occ_forecast_ros.convert.scans import (DEFAULT_START_STAMP_NS, POSES_FROM_FILE,
                                            ConvertError, convert_scans)
from occ_forecast_ros.io.bags import BagReader
from occ_forecast_ros.io.pose_files import PoseFileError, read_pose_file
from occ_forecast_ros.io.scans import ScanError, read_scan, scan_files
from occ_forecast_ros.io.transforms import make_transform, matrix_to_quat, rotation_exp


@pytest.fixture(scope="session")
def drive_dir(shared_data):
    """Return the real KITTI raw drive: 100 binary PCD sweeps (FIELDS x y z intensity)."""
    return shared_data / "kitti_raw_drive_pcd"


@pytest.fixture(scope="session")
def drive_scan(drive_dir):
    """Return the first 3000 points of sweep 0 as (N, 4) float32 x, y, z, intensity."""
    xyz, fields = read_scan(drive_dir / "0000000000.pcd")
    return np.column_stack([xyz, fields["intensity"]])[:3000]


def header_points(path) -> int:
    """POINTS from a PCD header, read as text (independently of the reader)."""
    with open(path, "rb") as fp:
        for line in fp:
            if line.startswith(b"POINTS"):
                return int(line.split()[1])
    raise AssertionError(f"{path}: no POINTS line")


def save_pcd(path, points, encoding, fields=("x", "y", "z", "intensity")):
    PointCloud.from_points(points, fields, (np.float32,) * len(fields)).save(
        str(path), encoding=encoding)
    with open(path, "rb") as fp:
        assert f"DATA {encoding.value}\n".encode() in fp.read(400)  # no silent fallback
    return path


def occ_forecast(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([PYTHON, "-m", "occ_forecast_ros.cli", *args], capture_output=True,
                          text=True, timeout=120, cwd=REPO)


# --- reading sweeps ---------------------------------------------------------------------

def test_real_drive_sweeps(drive_dir):
    files = scan_files(drive_dir)
    assert [p.name for p in files[:2]] == ["0000000000.pcd", "0000000001.pcd"]
    assert len(files) == 100 and files[-1].name == "0000000099.pcd"
    for path in (files[0], files[50], files[99]):
        xyz, fields = read_scan(path)
        assert xyz.dtype == np.float32 and xyz.shape == (header_points(path), 3)
        assert len(xyz) > 100_000 and list(fields) == ["intensity"]
        assert fields["intensity"].shape == (len(xyz),)
        assert 0.0 <= fields["intensity"].min() and fields["intensity"].max() <= 1.0
        r = np.linalg.norm(xyz[:, :2], axis=1)
        assert r.max() < 130.0 and np.median(r) < 30.0  # an HDL-64E in a street
        # The road is about 1.73 m below the sensor: most returns lie above -2.5 m.
        assert np.quantile(xyz[:, 2], 0.01) > -2.5 and xyz[:, 2].max() < 10.0


@pytest.mark.parametrize("encoding", [Encoding.ASCII, Encoding.BINARY,
                                      Encoding.BINARY_COMPRESSED])
def test_pcd_encodings_read_back_equal(tmp_path, drive_scan, encoding):
    path = save_pcd(tmp_path / f"{encoding.value}.pcd", drive_scan, encoding)
    xyz, fields = read_scan(path)
    np.testing.assert_array_equal(xyz, drive_scan[:, :3])
    np.testing.assert_array_equal(fields["intensity"], drive_scan[:, 3])


def test_organised_cloud_drops_nan_points_and_keeps_fields_aligned(tmp_path):
    xyz = np.arange(24, dtype=np.float32).reshape(8, 3)
    xyz[[1, 6], 0] = np.nan
    xyz[4, 2] = np.inf
    ring = np.arange(8, dtype=np.uint16)
    t = np.linspace(0, 0.1, 8).astype(np.float32)
    cloud = PointCloud.from_points([xyz[:, 0], xyz[:, 1], xyz[:, 2], ring, t],
                                   ("x", "y", "z", "ring", "t"),
                                   (np.float32, np.float32, np.float32, np.uint16, np.float32))
    cloud.metadata = cloud.metadata.derive(width=4, height=2)  # an organised 4x2 cloud
    cloud.save(str(tmp_path / "organised.pcd"), encoding=Encoding.BINARY)
    points, fields = read_scan(tmp_path / "organised.pcd")
    keep = [0, 2, 3, 5, 7]
    np.testing.assert_array_equal(points, xyz[keep])
    assert fields["ring"].dtype == np.uint16
    np.testing.assert_array_equal(fields["ring"], keep)
    np.testing.assert_array_equal(fields["t"], t[keep])


def test_pcd_field_counts_and_padding(tmp_path):
    (tmp_path / "c.pcd").write_text(
        "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z _ normal\nSIZE 4 4 4 1 4\nTYPE F F F U F\n"
        "COUNT 1 1 1 1 3\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n"
        "1 2 3 9 0 0 1\n4 5 6 9 0 1 0\n")
    xyz, fields = read_scan(tmp_path / "c.pcd")
    np.testing.assert_array_equal(xyz, [[1, 2, 3], [4, 5, 6]])
    assert list(fields) == ["normal"]
    np.testing.assert_array_equal(fields["normal"], [[0, 0, 1], [0, 1, 0]])


def test_kitti_bin(tmp_path, kitti_dir, drive_scan):
    drive_scan.astype("<f4").tofile(tmp_path / "000000.bin")
    xyz, fields = read_scan(tmp_path / "000000.bin")
    np.testing.assert_array_equal(xyz, drive_scan[:, :3])
    np.testing.assert_array_equal(fields["intensity"], drive_scan[:, 3])
    xyz, fields = read_scan(kitti_dir / "velodyne" / "000000.bin")
    assert xyz.shape == (124668, 3) and fields["intensity"].shape == (124668,)


def test_scan_files_natural_order_and_one_kind(tmp_path):
    for name in ("10.pcd", "2.pcd", "1.pcd", "scan_b.pcd", "scan_a.pcd", "notes.txt",
                 ".hidden.pcd"):
        (tmp_path / name).write_text("")
    (tmp_path / "sub.pcd").mkdir()
    assert [p.name for p in scan_files(tmp_path)] == ["1.pcd", "2.pcd", "10.pcd",
                                                      "scan_a.pcd", "scan_b.pcd"]
    (tmp_path / "3.bin").write_bytes(b"")
    with pytest.raises(ScanError, match=rf"^{tmp_path}: holds both .pcd and .bin sweeps "
                                        r"\(5 .pcd and 1 .bin files\); keep one kind"):
        scan_files(tmp_path)


def test_bad_folders_are_named(tmp_path):
    with pytest.raises(ScanError, match=rf"^{tmp_path / 'nowhere'}: no such folder$"):
        scan_files(tmp_path / "nowhere")
    (tmp_path / "empty").mkdir()
    (tmp_path / "empty" / "readme.txt").write_text("no sweeps")
    with pytest.raises(ScanError, match=rf"^{tmp_path / 'empty'}: holds no .pcd or .bin sweeps"):
        scan_files(tmp_path / "empty")
    with pytest.raises(ScanError, match=r"readme.txt: not a folder"):
        scan_files(tmp_path / "empty" / "readme.txt")


HEADER = ("VERSION 0.7\nFIELDS {fields}\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH {n}\n"
          "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA {data}\n")


def test_bad_scans_are_named(tmp_path, drive_scan):
    def fails(name: str, content: bytes, message: str) -> None:
        path = tmp_path / name
        path.write_bytes(content)
        with pytest.raises(ScanError, match=rf"^{path}: {message}"):
            read_scan(path)

    fails("a.bin", b"\0" * 40, r"truncated: 40 bytes is not a whole number of 16-byte points")
    fails("e.bin", b"", r"empty file \(0 bytes\)")
    fails("e.pcd", b"", r"empty file \(0 bytes\)")
    with pytest.raises(ScanError, match=r"missing.pcd: no such file"):
        read_scan(tmp_path / "missing.pcd")
    with pytest.raises(ScanError, match=r"scan.txt: not a .pcd or .bin scan"):
        read_scan(tmp_path / "scan.txt")

    binary = save_pcd(tmp_path / "b.pcd", drive_scan, Encoding.BINARY).read_bytes()
    fails("cut_mid_point.pcd", binary[:-40],
          r"truncated: the header says POINTS 3000 \(48000 bytes of binary data\), the file "
          r"holds 47960 bytes after the header")
    fails("cut_whole_points.pcd", binary[:-160], r"truncated: .* holds 47840 bytes")
    compressed = save_pcd(tmp_path / "c.pcd", drive_scan,
                          Encoding.BINARY_COMPRESSED).read_bytes()
    header_end = compressed.index(b"binary_compressed\n") + len(b"binary_compressed\n")
    fails("cut_compressed.pcd", compressed[:-100],
          r"truncated: \d+ bytes of compressed data announced, the file holds \d+")
    fails("cut_size_header.pcd", compressed[:header_end + 5],
          r"truncated: binary_compressed data ends inside its 8-byte size header")
    ascii_ = save_pcd(tmp_path / "a.pcd", drive_scan, Encoding.ASCII).read_bytes()
    fails("cut_ascii_row.pcd", ascii_[:-20], r"truncated or corrupt ascii PCD data: the dtype "
                                             r"passed requires 4 columns but \d were found")
    fails("cut_ascii_rows.pcd", b"\n".join(ascii_.split(b"\n")[:-3]) + b"\n",
          r"truncated: the header says POINTS 3000, the data holds 2998 points")
    fails("ascii_words.pcd", HEADER.format(fields="x y z", n=1, data="ascii").encode()
          + b"1 2 q\n", r"truncated or corrupt ascii PCD data: could not convert string 'q'")

    fails("no_z.pcd", HEADER.format(fields="x y intensity", n=1, data="ascii").encode()
          + b"1 2 3\n", r"no z field \(FIELDS x y intensity\)")
    fails("no_xyz.pcd", HEADER.format(fields="a b c", n=1, data="ascii").encode()
          + b"1 2 3\n", r"no x, y, z fields \(FIELDS a b c\)")
    fails("text.pcd", b"hello\nworld\n", r"unreadable PCD header: no DATA line")
    fails("junk.pcd", bytes(range(256)) * 8, r"unreadable PCD header: line \d+ is not text")
    fails("no_fields.pcd", HEADER.replace("FIELDS {fields}\n", "").format(n=1, data="ascii")
          .encode() + b"1 2 3\n", r"unreadable PCD header: FIELDS: Field required")
    fails("bad_data.pcd", HEADER.format(fields="x y z", n=1, data="lzma").encode(),
          r"unreadable PCD header: DATA: Input should be 'ascii', 'binary'")
    fails("bad_size.pcd", HEADER.replace("SIZE 4 4 4", "SIZE 4 4 3")
          .format(fields="x y z", n=1, data="ascii").encode() + b"1 2 3\n",
          r"unreadable PCD header: no such TYPE/SIZE: z F3")


def test_cli_reports_a_bad_scan(tmp_path):
    sweeps = tmp_path / "sweeps"
    sweeps.mkdir()
    (sweeps / "0.bin").write_bytes(b"\0" * 32)
    (sweeps / "1.bin").write_bytes(b"\0" * 33)
    proc = occ_forecast("convert", "pcd", str(sweeps), "--out", str(tmp_path / "o.mcap"),
                        "--rate", "10", "--mount-height", "1.7", "--quiet", "--poses",
                        str(write_kitti_poses(tmp_path / "p.txt", poses_along_a_curve(2))))
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr == (f"occ-forecast convert: error: {sweeps / '1.bin'}: truncated: 33 "
                           "bytes is not a whole number of 16-byte points (KITTI .bin: "
                           "float32 x, y, z, reflectance)\n")
    assert not (tmp_path / "o.mcap").exists()


# --- pose files -------------------------------------------------------------------------

def poses_along_a_curve(n: int) -> np.ndarray:
    """T_odom_lidar of a LiDAR driving 0.4 m a sweep on a left curve, slightly pitched."""
    return np.stack([make_transform(rotation_exp([0.0, 0.01, 0.03 * k]),
                                    (0.4 * k, 0.02 * k * k, 0.005 * k)) for k in range(n)])


def write_kitti_poses(path, poses):
    path.write_text("".join(" ".join(f"{v:.9e}" for v in T[:3].reshape(-1)) + "\n"
                            for T in poses))
    return path


def write_tum_poses(path, poses, stamps):
    lines = ["# timestamp tx ty tz qx qy qz qw"]
    for t, T in zip(stamps, poses):
        lines.append(f"{t:.6f} " + " ".join(f"{v:.9f}" for v in (*T[:3, 3],
                                                                 *matrix_to_quat(T[:3, :3]))))
    path.write_text("\n".join(lines) + "\n\n")
    return path


def test_kitti_and_tum_pose_files(tmp_path, kitti_dir):
    poses = poses_along_a_curve(5)
    read, stamps = read_pose_file(write_kitti_poses(tmp_path / "k.txt", poses), n_expected=5)
    assert stamps is None
    np.testing.assert_allclose(read, poses, atol=1e-8)
    times = 1_300_000_000.0 + 0.1 * np.arange(5)
    read, stamps = read_pose_file(write_tum_poses(tmp_path / "t.txt", poses, times))
    np.testing.assert_allclose(read, poses, atol=1e-8)
    np.testing.assert_allclose(stamps, times, atol=1e-6)
    # A KITTI odometry poses.txt reads too (camera 0's poses: only the format is checked).
    assert read_pose_file(kitti_dir / "poses.txt")[0].shape == (4541, 4, 4)


def test_bad_pose_files_are_named(tmp_path):
    def fails(text: str, message: str, n_expected=None) -> None:
        path = tmp_path / "poses.txt"
        path.write_text(text)
        with pytest.raises(PoseFileError, match=rf"^{path}{message}"):
            read_pose_file(path, n_expected)

    eye = "1 0 0 0 0 1 0 0 0 0 1 0\n"
    tum = "0.1 0 0 0 0 0 0 1\n"
    fails("# nothing\n\n", r": no poses \(only blank or '#' lines\)")
    fails("# header\n1 2 3\n", r":2: 3 columns; a KITTI pose file has 12 \(a 3x4 matrix row "
                               r"by row\), a TUM file 8 \(timestamp tx ty tz qx qy qz qw\)")
    fails(eye + "1 0 0 0 0 1 0 0 0 0 1\n", r":2: 11 columns, expected 12 like the first pose "
                                           r"line \(KITTI format\)")
    fails(eye + "1 0 0 0 0 1 0 0 0 0 one 0\n", r":2: not a number: 'one'")
    fails(eye + "1 0 0 0 0 1 0 0 0 0 nan 0\n", r":2: not finite")
    fails("2 0 0 0 0 1 0 0 0 0 1 0\n", r":1: not a rotation \(\|R\^T R - I\| = 3")
    fails("-1 0 0 0 0 1 0 0 0 0 1 0\n", r":1: not a rotation .*det R = -1")
    fails(tum + "0.2 0 0 0 0 0 0 2\n", r":2: not a rotation: quaternion \(qx qy qz qw\) has "
                                       r"norm 2, not 1")
    fails(tum + tum, r":2: timestamp 0.1 is not after the previous line's 0.1")
    fails(eye * 3, r": 3 poses for 4 sweeps \(one pose per sweep, in the sweeps' order\)",
          n_expected=4)
    with pytest.raises(PoseFileError, match=r"missing.txt: no such pose file"):
        read_pose_file(tmp_path / "missing.txt")


# --- convert pcd ------------------------------------------------------------------------

@pytest.fixture
def six_sweeps(drive_dir, tmp_path):
    """Copy sweeps 0-5 of the real drive into a folder (the converter reads one)."""
    folder = tmp_path / "drive"
    folder.mkdir()
    for i in range(6):
        shutil.copy(drive_dir / f"{i:010d}.pcd", folder)
    return folder


def test_convert_with_a_pose_file(six_sweeps, tmp_path, capsys):
    poses = poses_along_a_curve(6)
    pose_file = write_kitti_poses(tmp_path / "poses.txt", poses)
    out = tmp_path / "drive.mcap"
    summary = convert_scans(six_sweeps, out, 10.0, poses=pose_file, mount_height_m=1.73,
                            progress=True)
    assert "writing drive" in capsys.readouterr().err
    assert summary == {
        "sweeps": 6, "rate_hz": 10.0, "stamps": "rate", "duration_s": 0.5,
        "pose_source": POSES_FROM_FILE, "mount_height_m": 1.73, "mount_height_source": "given",
        "path_length_m": pytest.approx(np.linalg.norm(np.diff(poses[:, :3, 3], axis=0),
                                                      axis=1).sum()),
        "frame_id": "lidar", "out": str(out)}
    reader = BagReader(out, extra_fields=("intensity",))
    assert reader.topics() == {"/points": ("sensor_msgs/msg/PointCloud2", 6),
                               "/odom": ("nav_msgs/msg/Odometry", 6),
                               "/tf": ("tf2_msgs/msg/TFMessage", 6),
                               "/tf_static": ("tf2_msgs/msg/TFMessage", 1)}
    assert_tf_carries_odometry(reader)
    frames = list(reader.frames())
    np.testing.assert_allclose(reader.T_base_lidar, make_transform(t=(0, 0, 1.73)), atol=1e-12)
    assert (reader.base_frame, reader.lidar_frame) == ("base_link", "lidar")
    assert [f.stamp_ns for f in frames] == [DEFAULT_START_STAMP_NS + k * 100_000_000
                                            for k in range(6)]
    for k, frame in enumerate(frames):
        xyz, fields = read_scan(six_sweeps / f"{k:010d}.pcd")
        np.testing.assert_array_equal(frame.points, xyz)
        np.testing.assert_array_equal(frame.fields["intensity"], fields["intensity"])
        np.testing.assert_allclose(frame.T_world_sensor, poses[k], atol=1e-6)
        assert frame.frame_id == "lidar"


def test_convert_with_tum_stamps_and_the_ground_estimate(six_sweeps, tmp_path):
    for p in sorted(six_sweeps.iterdir())[3:]:
        p.unlink()
    poses = poses_along_a_curve(3)
    times = np.array([0.0, 0.1, 0.21])  # relative: the start stamp is added
    pose_file = write_tum_poses(tmp_path / "poses.tum", poses, times)
    summary = convert_scans(six_sweeps, tmp_path / "tum", 10.0, poses=pose_file,
                            frame_id="velodyne", progress=False)
    # KITTI mounts the HDL-64E 1.73 m above the road.
    assert summary["mount_height_m"] == pytest.approx(1.73, abs=0.1)
    assert summary["mount_height_source"].startswith("ground estimate (3 of 3 sweeps")
    assert summary["stamps"] == "pose file (+ start stamp)"
    reader = BagReader(tmp_path / "tum")
    frames = list(reader.frames())
    assert [f.stamp_ns for f in frames] == [DEFAULT_START_STAMP_NS + s
                                            for s in (0, 100_000_000, 210_000_000)]
    assert reader.lidar_frame == "velodyne"
    np.testing.assert_allclose(reader.T_base_lidar[:3, 3], (0, 0, summary["mount_height_m"]))
    np.testing.assert_allclose([f.T_world_sensor for f in frames], poses, atol=1e-6)


def test_convert_refuses_bad_options_before_writing(six_sweeps, tmp_path):
    pose_file = write_kitti_poses(tmp_path / "p.txt", poses_along_a_curve(5))
    out = tmp_path / "o.mcap"
    with pytest.raises(PoseFileError, match=r"p.txt: 5 poses for 6 sweeps"):
        convert_scans(six_sweeps, out, 10, poses=pose_file, mount_height_m=1.7, progress=False)
    with pytest.raises(ConvertError, match=r"rate 0.0 Hz must be a positive number"):
        convert_scans(six_sweeps, out, 0, poses=pose_file, progress=False)
    with pytest.raises(ConvertError, match=r"frame id 'base_link' must be a name other than"):
        convert_scans(six_sweeps, out, 10, frame_id="base_link", progress=False)
    with pytest.raises(ConvertError, match=r"mount height -1.0 m must be a positive number"):
        convert_scans(six_sweeps, out, 10, mount_height_m=-1, progress=False)
    assert not out.exists()


def test_no_road_asks_for_the_mount_height(tmp_path):
    # Three sweeps of a wall 10 m ahead, nothing below the sensor: no road to fit.
    y, z = np.meshgrid(np.linspace(-5, 5, 40), np.linspace(0, 3, 20))
    wall = np.column_stack([np.full(y.size, 10.0), y.ravel(), z.ravel(), np.ones(y.size)])
    sweeps = tmp_path / "wall"
    sweeps.mkdir()
    for i in range(3):
        wall.astype("<f4").tofile(sweeps / f"{i:06d}.bin")
    pose_file = write_kitti_poses(tmp_path / "p.txt", np.tile(np.eye(4), (3, 1, 1)))
    with pytest.raises(ConvertError, match=r"wall: the sweeps show too little road to estimate "
                                           r"the LiDAR's height above it \(no ground estimate "
                                           r".*\); give it with --mount-height M"):
        convert_scans(sweeps, tmp_path / "o", 10, poses=pose_file, progress=False)
    assert not (tmp_path / "o").exists()


def test_convert_with_lidar_odometry(six_sweeps, tmp_path):
    pytest.importorskip("occ_forecast_ros.estimation.lidar_odometry")
    summary = convert_scans(six_sweeps, tmp_path / "odo.mcap", 10, mount_height_m=1.73,
                            progress=False)
    assert summary["pose_source"] == "lidar odometry"
    frames = list(BagReader(tmp_path / "odo.mcap").frames())
    np.testing.assert_allclose(frames[0].T_world_sensor, np.eye(4), atol=1e-6)
    steps = np.linalg.norm(np.diff([f.T_world_sensor[:3, 3] for f in frames], axis=0), axis=1)
    # The drive moves about 0.40 m a sweep (data/README.md).
    assert np.all(np.abs(steps - 0.40) < 0.1), steps
    assert summary["path_length_m"] == pytest.approx(steps.sum(), abs=1e-3)


def test_odometry_failure_names_the_sweep(tmp_path):
    pytest.importorskip("occ_forecast_ros.estimation.lidar_odometry")
    sweeps = tmp_path / "sparse"
    sweeps.mkdir()
    np.ones((50, 4), dtype="<f4").tofile(sweeps / "0.bin")  # too few points to register
    with pytest.raises(ConvertError, match=rf"^{sweeps / '0.bin'}: LiDAR odometry: sweep 0: "
                                           r"50 of its 50 finite points .* \(give the poses "
                                           r"with --poses FILE\)$"):
        convert_scans(sweeps, tmp_path / "o", 10, mount_height_m=1.7, progress=False)
    assert not (tmp_path / "o").exists()


def test_cli_prints_where_poses_and_height_come_from(six_sweeps, tmp_path):
    pose_file = write_kitti_poses(tmp_path / "poses.txt", poses_along_a_curve(6))
    proc = occ_forecast("convert", "pcd", str(six_sweeps), "--out", str(tmp_path / "c.mcap"),
                        "--rate", "10", "--poses", str(pose_file), "--mount-height", "1.73",
                        "--frame-id", "velodyne", "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines() == [
        f"{tmp_path / 'c.mcap'}: 6 sweeps over 0.50 s (10 Hz), frame velodyne",
        f"  poses: from {pose_file}, path 2.08 m",
        "  mount: LiDAR 1.730 m above base_link on the road, given (--mount-height)"]
    assert proc.stderr == ""
