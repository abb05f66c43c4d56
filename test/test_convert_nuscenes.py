"""nuScenes -> rosbag2 on the real LIDAR_TOP sweep, wrapped in minimal JSON tables written here."""
from __future__ import annotations

import json
import pickle
import shutil
from pathlib import Path

import numpy as np
import pytest

from helpers.bags import assert_tf_carries_odometry
from occ_forecast_ros.io.bags import BagReader
from occ_forecast_ros.cli import main
from occ_forecast_ros.convert.nuscenes import R_NU_ROS, NuScenesError, convert_nuscenes
from occ_forecast_ros.io.labels import (CLASS_FIELD, NUSCENES_LIDARSEG, PEDESTRIAN, UNLABELLED,
                                        LabelError)
from occ_forecast_ros.io.transforms import (make_transform, matrix_to_quat, quat_to_matrix,
                                            transform_points)

STAMP_US = 1532402927647951


def wxyz(T: np.ndarray) -> list[float]:
    x, y, z, w = matrix_to_quat(np.asarray(T)[:3, :3])
    return [float(w), float(x), float(y), float(z)]


@pytest.fixture
def nuscenes_root(shared_data, tmp_path) -> tuple[Path, dict]:
    """
    Build a data root with the real sweep as keyframe 1.

    A copy of it serves as a sweep and as keyframe 2.
    """
    src = shared_data / "nuscenes_lidar_top_1frame"
    scan = next(src.glob("*.pcd.bin"))
    info = pickle.loads(next(src.glob("*.pkl")).read_bytes())["data_list"][0]
    lidar2ego = np.array(info["lidar_points"]["lidar2ego"])
    ego2global = np.array(info["ego2global"])
    root = tmp_path / "nuscenes"
    (root / "samples" / "LIDAR_TOP").mkdir(parents=True)
    (root / "sweeps" / "LIDAR_TOP").mkdir(parents=True)
    shutil.copy(scan, root / "samples" / "LIDAR_TOP" / scan.name)
    shutil.copy(scan, root / "sweeps" / "LIDAR_TOP" / "sweep_b.pcd.bin")
    shutil.copy(scan, root / "samples" / "LIDAR_TOP" / "key_c.pcd.bin")
    moved = ego2global.copy()
    moved[:3, 3] += [0.5, 0.2, 0.0]  # the later records drive 0.54 m
    ego_poses = [
        {"token": "ego_a", "timestamp": STAMP_US, "translation": ego2global[:3, 3].tolist(),
         "rotation": wxyz(ego2global)},
        {"token": "ego_b", "timestamp": STAMP_US + 50_000, "translation": moved[:3, 3].tolist(),
         "rotation": wxyz(moved)},
        {"token": "ego_c", "timestamp": STAMP_US + 100_000, "translation": moved[:3, 3].tolist(),
         "rotation": wxyz(moved)},
        {"token": "ego_cam", "timestamp": STAMP_US, "translation": [0, 0, 0],
         "rotation": [1, 0, 0, 0]},
    ]
    calib = [{"token": "cal_lidar", "sensor_token": "lidar_top",
              "translation": lidar2ego[:3, 3].tolist(), "rotation": wxyz(lidar2ego),
              "camera_intrinsic": []},
             {"token": "cal_cam", "sensor_token": "cam_front", "translation": [1.7, 0, 1.5],
              "rotation": [0.5, -0.5, 0.5, -0.5],
              "camera_intrinsic": [[1266.4, 0, 816.3], [0, 1266.4, 491.5], [0, 0, 1]]}]

    def sd(token, sample, ego, filename, ts, key, prev, nxt, cal="cal_lidar"):
        return {"token": token, "sample_token": sample, "ego_pose_token": ego,
                "calibrated_sensor_token": cal, "timestamp": ts, "fileformat": "pcd",
                "is_key_frame": key, "height": 0, "width": 0,
                "filename": filename, "prev": prev, "next": nxt}
    sample_data = [
        sd("sd_cam", "sample_1", "ego_cam", "samples/CAM_FRONT/cam.jpg", STAMP_US, True, "", "",
           cal="cal_cam"),
        sd("sd_a", "sample_1", "ego_a", f"samples/LIDAR_TOP/{scan.name}", STAMP_US, True, "",
           "sd_b"),
        sd("sd_b", "sample_2", "ego_b", "sweeps/LIDAR_TOP/sweep_b.pcd.bin", STAMP_US + 50_000,
           False, "sd_a", "sd_c"),
        sd("sd_c", "sample_2", "ego_c", "samples/LIDAR_TOP/key_c.pcd.bin", STAMP_US + 100_000,
           True, "sd_b", ""),
    ]
    scenes = [{"token": "scene_tok", "log_token": "log", "nbr_samples": 2,
               "first_sample_token": "sample_1", "last_sample_token": "sample_2",
               "name": "scene-0061", "description": "fixture"}]
    tables = root / "v1.0-mini"
    tables.mkdir()
    for name, rows in (("sample_data", sample_data), ("ego_pose", ego_poses),
                       ("calibrated_sensor", calib), ("scene", scenes)):
        (tables / f"{name}.json").write_text(json.dumps(rows))
    return root, {"scan": np.fromfile(scan, dtype=np.float32).reshape(-1, 5),
                  "lidar2ego": lidar2ego, "ego2global": ego2global, "moved": moved,
                  "ego_poses": ego_poses, "calib": calib[0]}


def test_converts_the_lidar_stream_exactly(nuscenes_root, tmp_path):
    root, src = nuscenes_root
    out = tmp_path / "nus.mcap"
    assert main(["convert", "nuscenes", str(root), "--out", str(out), "--quiet"]) == 0
    reader = BagReader(out, extra_fields=("intensity", "ring"))
    assert set(reader.topics()) == {"/points", "/odom", "/tf", "/tf_static"}
    assert_tf_carries_odometry(reader)
    frames = list(reader.frames())
    assert [f.stamp_ns for f in frames] == [STAMP_US * 1000, (STAMP_US + 50_000) * 1000,
                                            (STAMP_US + 100_000) * 1000]
    scan = src["scan"]
    for f in frames:
        assert f.frame_id == "lidar_top"
        assert len(f.points) == len(scan) == 34688
        # ROS axes: x forward = nuScenes y, y left = -nuScenes x.
        np.testing.assert_array_equal(f.points[:, 0], scan[:, 1])
        np.testing.assert_array_equal(f.points[:, 1], -scan[:, 0])
        np.testing.assert_array_equal(f.points[:, 2], scan[:, 2])
        np.testing.assert_array_equal(f.fields["intensity"], scan[:, 3])
        np.testing.assert_array_equal(f.fields["ring"], scan[:, 4].astype(np.uint16))
    # Extrinsics: the mount in ROS axes is calibrated_sensor @ R, exactly (and the pickle's
    # lidar2ego, which the fixture's quaternion was made from, to its float32 precision).
    cal = src["calib"]
    w, x, y, z = cal["rotation"]
    T_cal = make_transform(quat_to_matrix((x, y, z, w)), cal["translation"])
    R4 = make_transform(R_NU_ROS)
    np.testing.assert_allclose(reader.T_base_lidar, T_cal @ R4, atol=1e-12)
    np.testing.assert_allclose(reader.T_base_lidar, src["lidar2ego"] @ R4, atol=1e-6)
    # Poses: /odom is ego_pose exactly.
    odoms = [m for _, m in reader.messages("/odom")]
    for msg, rec in zip(odoms, src["ego_poses"]):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        np.testing.assert_allclose([p.x, p.y, p.z], rec["translation"], atol=1e-9)
        w, x, y, z = rec["rotation"]
        assert np.allclose([q.x, q.y, q.z, q.w], [x, y, z, w], atol=1e-9) or \
            np.allclose([q.x, q.y, q.z, q.w], [-x, -y, -z, -w], atol=1e-9)
    # The points land where nuScenes puts them: ego2global @ lidar2ego @ p_nu.
    expected = transform_points(src["ego2global"] @ src["lidar2ego"],
                                scan[:, :3].astype(np.float64))
    got = transform_points(frames[0].T_world_sensor, frames[0].points.astype(np.float64))
    np.testing.assert_allclose(got, expected, atol=2e-4)


def test_keyframes_only_and_scene_choice(nuscenes_root, tmp_path):
    root, _ = nuscenes_root
    n = convert_nuscenes(root, tmp_path / "key", scene="scene-0061", keyframes_only=True,
                         progress=False)
    assert n == 2
    with pytest.raises(NuScenesError, match="no scene 'scene-9999'.*scene-0061"):
        convert_nuscenes(root, tmp_path / "x", scene="scene-9999", progress=False)


@pytest.mark.parametrize("remove,message", [
    ("v1.0-mini/ego_pose.json", "missing the ego_pose table: .*v1.0-mini/ego_pose.json"),
    ("sweeps/LIDAR_TOP/sweep_b.pcd.bin", "LiDAR file is missing: .*sweep_b.pcd.bin"),
    ("v1.0-mini", "table folder not found: .*v1.0-mini"),
])
def test_missing_files_are_named(nuscenes_root, tmp_path, remove, message, capsys):
    root, _ = nuscenes_root
    target = root / remove
    shutil.rmtree(target) if target.is_dir() else target.unlink()
    with pytest.raises(NuScenesError, match=message):
        convert_nuscenes(root, tmp_path / "bad", progress=False)
    assert not (tmp_path / "bad").exists()  # no half-written bag left behind
    assert main(["convert", "nuscenes", str(root), "--out", str(tmp_path / "bad2"), "--quiet"]) == 2
    assert remove.split("/")[-1] in capsys.readouterr().err


def test_lidarseg_labels_become_class_groups(nuscenes_root, tmp_path):
    """A keyframe with nuScenes-lidarseg labels carries their class groups; the rest none."""
    root, src = nuscenes_root
    n = len(src["scan"])
    classes = (np.arange(n) % 32).astype(np.uint8)
    (root / "lidarseg" / "v1.0-mini").mkdir(parents=True)
    label = root / "lidarseg" / "v1.0-mini" / "sd_a_lidarseg.bin"
    classes.tofile(label)
    (root / "v1.0-mini" / "lidarseg.json").write_text(json.dumps(
        [{"token": "seg_a", "sample_data_token": "sd_a",
          "filename": "lidarseg/v1.0-mini/sd_a_lidarseg.bin"}]))
    out = tmp_path / "seg.mcap"
    assert convert_nuscenes(root, out, progress=False) == 3
    frames = list(BagReader(out, extra_fields=(CLASS_FIELD,)).frames())
    expected = np.array([group for _, group in NUSCENES_LIDARSEG.values()], np.uint8)[classes]
    np.testing.assert_array_equal(frames[0].fields[CLASS_FIELD], expected)
    assert (frames[0].fields[CLASS_FIELD] == PEDESTRIAN).sum() == (
        np.isin(classes, range(2, 9))).sum()
    for f in frames[1:]:  # the sweep and the unlabelled keyframe
        assert (f.fields[CLASS_FIELD] == UNLABELLED).all()
    classes[:7].tofile(label)
    with pytest.raises(LabelError, match=rf"{label}: 7 bytes, but its sweep has {n} points"):
        convert_nuscenes(root, tmp_path / "bad.mcap", progress=False)
