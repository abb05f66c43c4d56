"""
nuScenes LIDAR_TOP of one scene -> rosbag2 (mcap): /points, /odom, /tf, /tf_static.

Input: a nuScenes data root with
  samples/LIDAR_TOP/*.pcd.bin and sweeps/LIDAR_TOP/*.pcd.bin   float32 x, y, z, intensity, ring
  <version>/sample_data.json, ego_pose.json, calibrated_sensor.json, scene.json  (v1.0-mini, ...)
The scene's LIDAR_TOP stream is followed through sample_data's `next` links from its first
keyframe to its last keyframe: keyframes (2 Hz) and sweeps (20 Hz) alike, or keyframes only.

Axes. nuScenes' LIDAR_TOP frame has x right, y forward, z up; ROS wants x forward, y left,
z up (REP 103). The converter rotates every cloud into ROS axes, p_ros = (y, -x, z), and
publishes it in the frame `lidar_top` whose mount is T_base_lidar = T_ego_lidarNu @ R,
R = [[0, -1, 0], [1, 0, 0], [0, 0, 1]] (the ROS-axes frame expressed in the nuScenes one),
so the points land on the same place in the ego and global frames. The ego frame
(x forward, y left, z up) is `base_link`; the odometry frame `odom` is nuScenes' global
(map) frame itself: /odom (and /tf) carry ego_pose exactly, at each sample_data timestamp.

Fields: x, y, z, intensity (float32, 0-255) and ring (uint16, 0 = lowest beam); where
<version>/lidarseg.json is there (nuScenes-lidarseg), also class_group (uint8, io/labels.py:
the lidarseg class of each point mapped to the forecasting classes that `evaluate
--by-class` scores; its keyframes are labelled, sweeps without a lidarseg file unlabelled).
Stamps: sample_data timestamp (microseconds) * 1000.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..io.bags import DEFAULT_CLOUD_TOPIC, DEFAULT_ODOM_TOPIC, BagWriter
from ..errors import OccForecastError
from ..io.labels import CLASS_FIELD, UNLABELLED, read_nuscenes_lidarseg
from ..io.transforms import make_transform, quat_to_matrix

CHANNEL = "LIDAR_TOP"
BASE_FRAME = "base_link"
LIDAR_FRAME = "lidar_top"
ODOM_FRAME = "odom"
# Columns of a ROS-axes point expressed in nuScenes LIDAR_TOP axes: p_nu = R_NU_ROS @ p_ros.
R_NU_ROS = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
TABLES = ("sample_data", "ego_pose", "calibrated_sensor", "scene")


class NuScenesError(OccForecastError, RuntimeError):
    """The nuScenes data root is incomplete or malformed; the message names the file or field."""


def nuscenes_pose(record: dict, where: str) -> np.ndarray:
    """4x4 from a nuScenes record with translation [x, y, z] and rotation [w, x, y, z]."""
    try:
        w, x, y, z = (float(v) for v in record["rotation"])
        t = [float(v) for v in record["translation"]]
    except (KeyError, TypeError, ValueError) as exc:
        raise NuScenesError(
            f"{where}: needs translation [x, y, z] and rotation [w, x, y, z] ({exc})") from None
    return make_transform(quat_to_matrix((x, y, z, w)), t)


def load_tables(dataroot: Path, version: str) -> dict[str, dict[str, dict]]:
    """Load the needed JSON tables, each as token -> record."""
    folder = dataroot / version
    if not folder.is_dir():
        found = sorted(p.name for p in dataroot.glob("v1.0-*")) if dataroot.is_dir() else []
        raise NuScenesError(f"nuScenes table folder not found: {folder}"
                            + (f" (found: {', '.join(found)})" if found else ""))
    tables = {}
    for name in TABLES:
        path = folder / f"{name}.json"
        if not path.exists():
            raise NuScenesError(f"nuScenes data root is missing the {name} table: {path}")
        try:
            rows = json.loads(path.read_text())
            tables[name] = {r["token"]: r for r in rows}
        except (json.JSONDecodeError, TypeError, KeyError) as exc:
            raise NuScenesError(f"{path}: not a nuScenes table "
                                f"(a JSON list of records with 'token'): {exc}") from None
    return tables


def find_scene(scenes: dict[str, dict], scene: str | None, path: Path) -> dict:
    """
    Find a scene by name or token.

    None = the only scene (an error lists them when there are several).
    """
    if scene is None:
        if len(scenes) == 1:
            return next(iter(scenes.values()))
        raise NuScenesError(f"{path}: {len(scenes)} scenes, choose one with --scene "
                            f"({', '.join(sorted(s['name'] for s in scenes.values()))})")
    for record in scenes.values():
        if scene in (record.get("name"), record["token"]):
            return record
    names = ', '.join(sorted(s['name'] for s in scenes.values()))
    raise NuScenesError(f"{path}: no scene {scene!r} (scenes: {names})")


def is_channel(sd: dict, channel: str) -> bool:
    """
    Whether a sample_data record belongs to the channel.

    Its file lies in samples|sweeps/<channel>/.
    """
    parts = Path(sd.get("filename", "")).parts
    return len(parts) >= 2 and parts[-2] == channel


def lidar_chain(tables: dict, scene: dict, channel: str, keyframes_only: bool,
                version_dir: Path) -> list[dict]:
    """
    Return the scene's sample_data records of the channel in time order.

    They run from the first to the last keyframe.
    """
    sd_table = tables["sample_data"]
    first = [sd for sd in sd_table.values()
             if sd.get("sample_token") == scene["first_sample_token"] and sd.get("is_key_frame")
             and is_channel(sd, channel)]
    if not first:
        raise NuScenesError(f"{version_dir / 'sample_data.json'}: no {channel} keyframe for the "
                            f"first sample {scene['first_sample_token']} "
                            f"of scene {scene.get('name', scene['token'])}")
    chain = [first[0]]
    while not (chain[-1].get("is_key_frame")
               and chain[-1].get("sample_token") == scene["last_sample_token"]):
        nxt = chain[-1].get("next", "")
        if not nxt:
            break
        if nxt not in sd_table:
            raise NuScenesError(f"{version_dir / 'sample_data.json'}: record {chain[-1]['token']} "
                                f"links to next = {nxt}, which is not in the table")
        chain.append(sd_table[nxt])
    if keyframes_only:
        chain = [sd for sd in chain if sd.get("is_key_frame")]
    return chain


def read_pcd_bin(path: Path) -> np.ndarray:
    """(N, 5) float32 x, y, z, intensity, ring of a nuScenes .pcd.bin."""
    if not path.exists():
        raise NuScenesError(f"nuScenes LiDAR file is missing: {path}")
    raw = np.fromfile(path, dtype=np.float32)
    if raw.size % 5:
        raise NuScenesError(f"{path}: {raw.size} floats is not a whole number of 5-float points")
    return raw.reshape(-1, 5)


def to_ros_axes(points_nu: np.ndarray) -> np.ndarray:
    """LIDAR_TOP axes (x right, y forward) -> ROS axes (x forward, y left): (y, -x, z)."""
    return np.stack([points_nu[:, 1], -points_nu[:, 0], points_nu[:, 2]], axis=1)


def convert_nuscenes(dataroot, out_path, scene: str | None = None, version: str = "v1.0-mini",
                     keyframes_only: bool = False, progress: bool = True, overwrite: bool = False,
                     channel: str = CHANNEL) -> int:
    """
    Convert the LIDAR_TOP stream of one scene to a rosbag2.

    The bag goes to out_path (a folder, or one file if it ends in .mcap). Returns the number
    of sweeps written.
    """
    root = Path(dataroot)
    if not root.is_dir():
        raise NuScenesError(f"nuScenes data root not found: {root}")
    tables = load_tables(root, version)
    version_dir = root / version
    scene_rec = find_scene(tables["scene"], scene, version_dir / "scene.json")
    chain = lidar_chain(tables, scene_rec, channel, keyframes_only, version_dir)

    def record(table: str, token: str, sd: dict) -> dict:
        if token not in tables[table]:
            raise NuScenesError(f"{version_dir / (table + '.json')}: no record {token} "
                                f"(referenced by sample_data {sd['token']})")
        return tables[table][token]

    calib_tokens = {sd["calibrated_sensor_token"] for sd in chain}
    mounts = {nuscenes_pose(record("calibrated_sensor", t, chain[0]),
                            f"calibrated_sensor {t}").tobytes()
              for t in calib_tokens}
    if len(mounts) != 1:
        raise NuScenesError(f"{version_dir / 'calibrated_sensor.json'}: the {channel} mount "
                            f"changes within scene {scene_rec.get('name')}; "
                            "convert one mount per bag")
    T_ego_lidar_nu = nuscenes_pose(
        record("calibrated_sensor", chain[0]["calibrated_sensor_token"], chain[0]),
        "calibrated_sensor")
    T_base_lidar = T_ego_lidar_nu @ make_transform(R_NU_ROS)

    stamps = [int(sd["timestamp"]) * 1000 for sd in chain]
    if any(b <= a for a, b in zip(stamps, stamps[1:])):
        raise NuScenesError(f"{version_dir / 'sample_data.json'}: {channel} timestamps of scene "
                            f"{scene_rec.get('name')} are not increasing")
    lidarseg = lidarseg_files(version_dir)
    with BagWriter(out_path, overwrite=overwrite) as bag:
        bag.write_tf_static(stamps[0], [(BASE_FRAME, LIDAR_FRAME, T_base_lidar)])
        for sd, stamp in zip(tqdm(chain, desc=f"nuScenes {scene_rec.get('name', '')}", unit="sweep",
                                  disable=not progress), stamps):
            pts = read_pcd_bin(root / sd["filename"])
            ego = nuscenes_pose(record("ego_pose", sd["ego_pose_token"], sd),
                                f"ego_pose {sd['ego_pose_token']}")
            bag.write_pose(DEFAULT_ODOM_TOPIC, stamp, ego, frame_id=ODOM_FRAME,
                           child_frame_id=BASE_FRAME)
            columns = {"xyz": to_ros_axes(pts[:, :3]).astype(np.float32),
                       "intensity": pts[:, 3].copy(), "ring": pts[:, 4].astype(np.uint16)}
            if lidarseg is not None:
                label = lidarseg.get(sd["token"])
                columns[CLASS_FIELD] = (np.full(len(pts), UNLABELLED, np.uint8) if label is None
                                        else read_nuscenes_lidarseg(root / label, len(pts)))
            bag.write_cloud(DEFAULT_CLOUD_TOPIC, stamp, LIDAR_FRAME, columns)
    return len(chain)


def lidarseg_files(version_dir: Path) -> dict[str, str] | None:
    """sample_data token -> lidarseg file (relative to the data root), or None without lidarseg."""
    path = version_dir / "lidarseg.json"
    if not path.is_file():
        return None
    try:
        return {r["sample_data_token"]: r["filename"] for r in json.loads(path.read_text())}
    except (ValueError, TypeError, KeyError) as exc:
        raise NuScenesError(f"{path}: not a JSON list of records with 'sample_data_token' and "
                            f"'filename' ({exc!r})") from None
