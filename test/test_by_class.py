"""`evaluate --by-class`: the ray metrics per class, on hand-built bags with known errors."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from helpers.bags import T_base_lidar
from helpers.configs import tiny_config
from occ_forecast_ros.cli import main as cli_main
from occ_forecast_ros.config import GridConfig
from occ_forecast_ros.convert.kitti import convert_kitti
from occ_forecast_ros.core.samples import samples_from_frames
from occ_forecast_ros.evaluation.classes import label_source, labels_from_solids
from occ_forecast_ros.evaluation.groundtruth import CUBE, GroundTruth, Solid
from occ_forecast_ros.io.bags import BagWriter
from occ_forecast_ros.io.labels import (BACKGROUND, CLASS_FIELD, PEDESTRIAN, SEMANTIC_KITTI,
                                        UNLABELLED, VEHICLE, LabelError, groups_of,
                                        read_semantic_kitti_label)
from occ_forecast_ros.io.transforms import make_transform
from occ_forecast_ros.sim.markers import (GROUND_TRUTH_TOPIC, MARKER_ARRAY_TYPE,
                                          primitives_to_markers)
from occ_forecast_ros.sim.world import CAR, PEDESTRIAN as SIM_PEDESTRIAN, Primitives

START_NS = 1_700_000_000_000_000_000
PERIOD_NS = 100_000_000
N_FRAMES = 4  # 2 in / 2 out at 0.1 s: one sample, t0 = frame 1
WALL_M = 10.0
# Two objects in fixed directions: in the past sweeps at PAST_M, in the future at FUTURE_M.
OBJECTS = {  # name: (azimuth range deg, past range, future range, group)
    "pedestrian": ((30.0, 36.0), 6.0, 5.5, PEDESTRIAN),
    "vehicle": ((-56.0, -44.0), 8.0, 7.0, VEHICLE),
}
ELEVATIONS_DEG = (-3.0, 0.0, 3.0)
AZIMUTHS_DEG = np.arange(0.0, 360.0, 1.0) - 180.0


def config():
    grid = GridConfig((-12.0, 12.0), (-12.0, 12.0), (-2.0, 2.0), 0.4)
    return tiny_config("by-class", grid=grid, n_in=2, n_out=2, period=0.1)


def scan(future: bool) -> tuple[np.ndarray, np.ndarray]:
    """Return (points in the LiDAR frame, group of each) of one sweep, past or future."""
    az, el = np.meshgrid(np.radians(AZIMUTHS_DEG), np.radians(ELEVATIONS_DEG), indexing="ij")
    az, el = az.reshape(-1), el.reshape(-1)
    rng = np.full(len(az), WALL_M)
    groups = np.full(len(az), BACKGROUND, np.uint8)
    for (lo, hi), past_m, future_m, group in OBJECTS.values():
        hit = (az >= np.radians(lo)) & (az < np.radians(hi))
        rng[hit] = future_m if future else past_m
        groups[hit] = group
    d = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=1)
    return (d * rng[:, None]).astype(np.float32), groups


def object_markers(stamp_ns: int, future: bool):
    """Return the two objects as simulator markers (odom frame: the LiDAR LIDAR_HEIGHT up)."""
    height = T_base_lidar()[2, 3]
    boxes, classes, ids = [], [], []
    for (lo, hi), past_m, future_m, group in OBJECTS.values():
        r = future_m if future else past_m
        yaw = math.radians((lo + hi) / 2)
        half = math.radians((hi - lo) / 2)
        # A box along the sector's mid direction holding the arc of returns at range r.
        inner = r * math.cos(half) - 0.05
        centre = (inner + r + 0.05) / 2
        width = 2 * r * math.sin(half) + 0.2
        boxes.append([centre * math.cos(yaw), centre * math.sin(yaw), height,
                      r + 0.05 - inner, width, 2.0, yaw])
        classes.append(SIM_PEDESTRIAN if group == PEDESTRIAN else CAR)
        ids.append(len(ids) + 1)
    prims = Primitives(np.array(boxes), np.array(classes), np.array(ids), np.zeros((0, 5)),
                       np.zeros(0, np.int64), np.zeros(0, np.int64))
    return primitives_to_markers(prims, stamp_ns, margin=0.0)


def write_bag(path: Path, labels: str) -> Path:
    """
    Write the scene: a still LiDAR, a static wall, two objects that come closer at t0.

    ``labels``: "markers" (simulator ground truth), "field" (a class_group column, with
    the upper beam's wall returns unlabelled) or "none".
    """
    with BagWriter(path, overwrite=True) as bag:
        bag.write_tf_static(START_NS, [("base_link", "lidar", T_base_lidar())])
        for k in range(N_FRAMES):
            stamp = START_NS + k * PERIOD_NS
            future = k >= 2  # every sample's future frames come after frame 1
            bag.write_pose("/odom", stamp, make_transform())
            pts, groups = scan(future)
            columns = {"x": pts[:, 0], "y": pts[:, 1], "z": pts[:, 2]}
            if labels == "field":
                upper = pts[:, 2] > 0.1
                columns[CLASS_FIELD] = np.where(upper & (groups == BACKGROUND), UNLABELLED,
                                                groups).astype(np.uint8)
            bag.write_cloud("/points", stamp, "lidar", columns)
            if labels == "markers":
                bag.write(GROUND_TRUTH_TOPIC, MARKER_ARRAY_TYPE, object_markers(stamp, future),
                          stamp)
    return path


def evaluate(tmp_path: Path, bag: Path, capsys) -> tuple[dict, str]:
    config().save_yaml(tmp_path / "cfg.yaml")
    out = tmp_path / f"eval_{bag.stem}"
    rc = cli_main(["evaluate", "--no-progress", "--plots", "0", "--baseline-only", "--by-class",
                   "--config", str(tmp_path / "cfg.yaml"), "--out", str(out), str(bag)])
    printed = capsys.readouterr().out
    assert rc == 0, printed
    return json.loads((out / "metrics.json").read_text()), (out / "metrics.md").read_text()


def rays_per_frame(future: bool = True) -> dict[str, int]:
    _, groups = scan(future)
    return {"pedestrian": int((groups == PEDESTRIAN).sum()),
            "vehicle": int((groups == VEHICLE).sum()), "all": len(groups)}


@pytest.mark.parametrize("labels", ["markers", "field"])
def test_foreground_rays_carry_the_known_error_and_background_none(tmp_path, capsys, labels):
    """
    The paper's ray tracing repeats the past: exact on the static wall, wrong on the objects.

    It is wrong by exactly how far each object came closer: 0.5 m for the pedestrian,
    1.0 m for the vehicle.
    """
    report, md = evaluate(tmp_path, write_bag(tmp_path / f"{labels}.mcap", labels), capsys)
    by_class = report["by_class"]
    n = rays_per_frame()
    frames = report["samples"] * 2
    assert report["samples"] == 1
    assert by_class["labels"][0]["labels"] == ("simulator ground truth (markers)"
                                               if labels == "markers" else "cloud field "
                                               f"'{CLASS_FIELD}'")
    rt = {name: by_class[name]["ray_tracing"]["mean"] for name in
          ("pedestrian", "vehicle", "foreground", "background", "unlabelled")}
    assert by_class["pedestrian"]["rays"] == n["pedestrian"] * frames
    assert by_class["vehicle"]["rays"] == n["vehicle"] * frames
    assert by_class["foreground"]["rays"] == (n["pedestrian"] + n["vehicle"]) * frames
    assert by_class["rays"] == n["all"] * frames == report["ray_tracing"]["mean"]["rays_total"]
    assert rt["pedestrian"]["l1"] == pytest.approx(0.5, abs=1e-4)
    assert rt["pedestrian"]["absrel"] == pytest.approx(0.5 / 5.5, abs=1e-5)
    assert rt["vehicle"]["l1"] == pytest.approx(1.0, abs=1e-4)
    fg = (0.5 * n["pedestrian"] + 1.0 * n["vehicle"]) / (n["pedestrian"] + n["vehicle"])
    assert rt["foreground"]["l1"] == pytest.approx(fg, abs=1e-4)
    assert rt["background"]["l1"] == pytest.approx(0.0, abs=1e-4)
    # The whole table mixes the two: the background's many rays hide the objects' error.
    whole = (0.5 * n["pedestrian"] + 1.0 * n["vehicle"]) / n["all"]
    assert report["ray_tracing"]["mean"]["l1"] == pytest.approx(whole, abs=1e-4)
    if labels == "field":  # the upper beam's wall rays: unlabelled, counted, error 0
        upper = n["all"] // len(ELEVATIONS_DEG) - n["pedestrian"] // 3 - n["vehicle"] // 3
        assert by_class["unlabelled"]["rays"] == upper * frames
        assert by_class["background"]["rays"] == (n["all"] - n["pedestrian"] - n["vehicle"]
                                                  - upper) * frames
        assert rt["unlabelled"]["l1"] == pytest.approx(0.0, abs=1e-4)
    else:
        assert by_class["unlabelled"]["rays"] == 0
        assert math.isnan(rt["unlabelled"]["l1"] if rt["unlabelled"]["l1"] is not None
                          else math.nan)
    # Every method has its table; Chamfer is not computed per class.
    assert set(by_class["vehicle"]) >= {"ray_tracing", "voxel_ray_tracing"}
    assert "chamfer" not in by_class["vehicle"]["ray_tracing"]["mean"]
    assert "| vehicles (parked and moving, cycles included) | " in md
    assert f"pedestrians ({n['pedestrian'] * frames} rays)" in md


def test_a_bag_without_labels_is_refused_naming_both_ways(tmp_path, capsys):
    bag = write_bag(tmp_path / "plain.mcap", "none")
    config().save_yaml(tmp_path / "cfg.yaml")
    rc = cli_main(["evaluate", "--no-progress", "--baseline-only", "--by-class", "--config",
                   str(tmp_path / "cfg.yaml"), "--out", str(tmp_path / "e"), str(bag)])
    err = capsys.readouterr().err
    assert rc == 2
    assert f"{bag}: --by-class needs labels" in err
    assert f"no '{CLASS_FIELD}' field" in err and "/ground_truth/objects" in err
    assert "SemanticKITTI" in err and "lidarseg" in err


def test_simulated_returns_on_an_object_are_its_own_except_at_its_foot():
    car = Solid(CUBE, make_transform(t=(5.0, 0.0, 0.75)), np.array([4.0, 2.0, 1.5]), "car", 7)
    ped = Solid(CUBE, make_transform(t=(0.0, 5.0, 0.9)), np.array([0.6, 0.6, 1.8]), "pedestrian")
    wall = Solid(CUBE, make_transform(t=(0.0, -5.0, 2.0)), np.array([9.0, 0.3, 4.0]), "building")
    points = np.array([[5.0, 0.9, 1.0],    # the car's side
                       [5.0, 1.2, 1.0],    # beside it
                       [5.0, 0.9, 0.02],   # the road at its foot, inside the grown box
                       [0.1, 5.0, 1.7],    # the pedestrian's head
                       [0.0, -5.0, 1.0]])  # the wall
    assert labels_from_solids(points, [car, ped, wall]).tolist() == [
        VEHICLE, BACKGROUND, BACKGROUND, PEDESTRIAN, BACKGROUND]
    truth = GroundTruth([wall, car], {}, name="t")
    assert labels_from_solids(points, truth.static).tolist()[:3] == [VEHICLE, BACKGROUND,
                                                                     BACKGROUND]


def test_semantic_kitti_labels_reach_the_samples(kitti_dir, tmp_path):
    """Scans 0-2 have labels: converted, read back through the frames and the samples."""
    bag = tmp_path / "kitti.mcap"
    assert convert_kitti(kitti_dir, bag, count=4, progress=False) == 4
    cfg = tiny_config("k", grid=GridConfig((-32.0, 32.0), (-32.0, 32.0), (-3.2, 3.2), 0.4),
                      n_in=1, n_out=3, period=0.1)
    sample = next(samples_from_frames(
        frames_from_bag_with_labels(bag, cfg.grid), cfg, 1, bag))
    t_index = sample.output_points[:, 3].astype(np.int64)
    labels = sample.output_labels
    assert labels is not None and len(labels) == len(sample.output_points)
    for k, i in enumerate((1, 2)):  # scans 1 and 2: their own labels, ego box removed
        raw = np.fromfile(kitti_dir / "labels" / f"{i:06d}.label", dtype=np.uint32) & 0xFFFF
        expected = groups_of(raw, SEMANTIC_KITTI, "x")
        got = labels[t_index == k]
        # The ego box removes only close returns: the road, nothing else, and a few.
        assert 0 < len(expected) - len(got) < 2000
        assert (got == VEHICLE).sum() == (expected == VEHICLE).sum()
    assert (labels[t_index == 2] == UNLABELLED).all()  # scan 3 has no label file
    assert (labels[t_index < 2] == VEHICLE).sum() > 1000  # parked cars line the street


def frames_from_bag_with_labels(bag, grid):
    source = label_source(bag, None, None, grid)
    assert source.kind == f"cloud field '{CLASS_FIELD}'"
    return source.frames


def test_label_files_that_do_not_fit_are_named(kitti_dir, tmp_path):
    bad = tmp_path / "000000.label"
    bad.write_bytes(np.zeros(10, np.uint32).tobytes())
    with pytest.raises(LabelError, match=rf"{bad}: 40 bytes, but its scan has 12 points"):
        read_semantic_kitti_label(bad, 12)
    bad.write_bytes(np.array([10, 40, 7, 65536 + 300], np.uint32).tobytes())
    with pytest.raises(LabelError, match=rf"{bad}: class id\(s\) 7, 300 are not in the label "
                                         r"map"):
        read_semantic_kitti_label(bad, 4)
