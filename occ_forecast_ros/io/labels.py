"""
What each LiDAR return hit, in the forecasting classes that ``evaluate --by-class`` scores.

Every source of labels is mapped here, and only here, onto one small set of per-point
class groups (``GROUP_NAMES``, uint8 codes):

    code  group             what
    0     unlabelled        no label, noise / outlier, the ego vehicle, a scan without labels
    1     pedestrian        people on foot (and in wheelchairs, strollers, on scooters)
    2     vehicle           cars, vans, trucks, buses, trailers, trains, bicycles, motorcycles
    3     other foreground  the rest of what moves or is moved: riders, animals, barriers,
                            cones, debris, pushable objects
    4     background        the static scene: road, sidewalk, terrain, buildings,
                            vegetation, poles, signs, fences, other structures

The classes scored (``CLASSES``) are unions of groups: pedestrians, vehicles, all
foreground (groups 1-3: the movable objects) and background; unlabelled rays are counted
apart. The maps, with their sources:

* SemanticKITTI (Behley et al., ICCV 2019): the class ids of ``semantic-kitti.yaml``
  (``labels:``) in the semantic-kitti-api repository; a ``.label`` file holds one
  uint32 per point, the class in the low 16 bits and the instance id in the high 16.
  Its "human" category splits into person (pedestrian) and bicyclist / motorcyclist
  (other foreground); moving-* classes go with their static class.
* nuScenes-lidarseg (Fong et al., 2022): the 32 class indices of the lidarseg
  ``category.json`` (nuscenes-devkit ``lidarseg_name2idx_mapping``); a
  ``<sample_data_token>_lidarseg.bin`` file holds one uint8 per point.
  ``movable_object.*`` is foreground, ``static_object.bicycle_rack`` background,
  ``noise`` and ``vehicle.ego`` unlabelled.
* The simulator (sim/world.CLASS_NAMES, the ns of its ground-truth markers): pedestrian,
  car and parked_car (vehicle), cyclist (other foreground), the rest background.

A cloud may carry the groups as a per-point field ``CLASS_FIELD`` (uint8): the KITTI and
nuScenes converters write it when the labels are there.
"""
from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np

from ..errors import OccForecastError

__all__ = ["UNLABELLED", "PEDESTRIAN", "VEHICLE", "OTHER_FOREGROUND", "BACKGROUND",
           "GROUP_NAMES", "CLASSES", "CLASS_FIELD", "SEMANTIC_KITTI", "NUSCENES_LIDARSEG",
           "SIMULATOR", "LabelError", "groups_of", "class_mask", "read_semantic_kitti_label",
           "read_nuscenes_lidarseg"]

UNLABELLED, PEDESTRIAN, VEHICLE, OTHER_FOREGROUND, BACKGROUND = range(5)
GROUP_NAMES = ("unlabelled", "pedestrian", "vehicle", "other foreground", "background")
#: The per-point PointCloud2 field holding the group code (uint8).
CLASS_FIELD = "class_group"

#: The classes scored: name -> (the groups it unites, description). Order of the tables.
CLASSES: dict[str, tuple[tuple[int, ...], str]] = {
    "pedestrian": ((PEDESTRIAN,), "pedestrians"),
    "vehicle": ((VEHICLE,), "vehicles (parked and moving, cycles included)"),
    "foreground": ((PEDESTRIAN, VEHICLE, OTHER_FOREGROUND), "all movable foreground"),
    "background": ((BACKGROUND,), "background (the static scene)"),
    "unlabelled": ((UNLABELLED,), "rays without a label"),
}

_P, _V, _O, _B, _U = PEDESTRIAN, VEHICLE, OTHER_FOREGROUND, BACKGROUND, UNLABELLED

#: SemanticKITTI class id -> group (semantic-kitti.yaml, ``labels:``).
SEMANTIC_KITTI: dict[int, int] = {
    0: _U,  # unlabeled
    1: _U,  # outlier
    10: _V, 11: _V, 13: _V, 15: _V, 16: _V, 18: _V, 20: _V,  # car, bicycle, bus, motorcycle,
    #                                        on-rails, truck, other-vehicle
    30: _P,  # person
    31: _O, 32: _O,  # bicyclist, motorcyclist
    40: _B, 44: _B, 48: _B, 49: _B,  # road, parking, sidewalk, other-ground
    50: _B, 51: _B, 52: _B, 60: _B,  # building, fence, other-structure, lane-marking
    70: _B, 71: _B, 72: _B,  # vegetation, trunk, terrain
    80: _B, 81: _B, 99: _B,  # pole, traffic-sign, other-object
    252: _V, 256: _V, 257: _V, 258: _V, 259: _V,  # moving-car, -on-rails, -bus, -truck,
    #                                               -other-vehicle
    253: _O, 255: _O,  # moving-bicyclist, moving-motorcyclist
    254: _P,  # moving-person
}

#: nuScenes-lidarseg class index -> (name, group) (lidarseg category.json).
NUSCENES_LIDARSEG: dict[int, tuple[str, int]] = {
    0: ("noise", _U),
    1: ("animal", _O),
    2: ("human.pedestrian.adult", _P),
    3: ("human.pedestrian.child", _P),
    4: ("human.pedestrian.construction_worker", _P),
    5: ("human.pedestrian.personal_mobility", _P),
    6: ("human.pedestrian.police_officer", _P),
    7: ("human.pedestrian.stroller", _P),
    8: ("human.pedestrian.wheelchair", _P),
    9: ("movable_object.barrier", _O),
    10: ("movable_object.debris", _O),
    11: ("movable_object.pushable_pullable", _O),
    12: ("movable_object.trafficcone", _O),
    13: ("static_object.bicycle_rack", _B),
    14: ("vehicle.bicycle", _V),
    15: ("vehicle.bus.bendy", _V),
    16: ("vehicle.bus.rigid", _V),
    17: ("vehicle.car", _V),
    18: ("vehicle.construction", _V),
    19: ("vehicle.emergency.ambulance", _V),
    20: ("vehicle.emergency.police", _V),
    21: ("vehicle.motorcycle", _V),
    22: ("vehicle.trailer", _V),
    23: ("vehicle.truck", _V),
    24: ("flat.driveable_surface", _B),
    25: ("flat.other", _B),
    26: ("flat.sidewalk", _B),
    27: ("flat.terrain", _B),
    28: ("static.manmade", _B),
    29: ("static.other", _B),
    30: ("static.vegetation", _B),
    31: ("vehicle.ego", _U),
}

#: Simulator class name (ground-truth marker ns) -> group; any other name is background.
SIMULATOR: dict[str, int] = {"pedestrian": _P, "car": _V, "parked_car": _V, "cyclist": _O}


class LabelError(OccForecastError, ValueError):
    """A label file that does not fit its scan or its dataset's classes; names the file."""


def groups_of(class_ids: np.ndarray, label_map: Mapping[int, int], source: str) -> np.ndarray:
    """
    Return the uint8 group of each class id through ``label_map`` (id -> group).

    An id the map does not know raises LabelError naming ``source`` and the ids: a file
    of another dataset's classes must not pass as background.
    """
    ids = np.asarray(class_ids).astype(np.int64).reshape(-1)
    table = np.full(max(max(label_map), int(ids.max(initial=0))) + 1, 255, np.uint8)
    table[list(label_map)] = list(label_map.values())
    out = table[ids] if len(ids) else np.zeros(0, np.uint8)
    unknown = np.unique(ids[out == 255]) if len(ids) else ids
    if len(unknown):
        raise LabelError(f"{source}: class id(s) {', '.join(map(str, unknown[:10].tolist()))} "
                         f"are not in the label map ({len(label_map)} known ids)")
    return out


def class_mask(groups: np.ndarray, name: str) -> np.ndarray:
    """Bool: the points of ``groups`` in class ``name`` (a key of ``CLASSES``)."""
    if name not in CLASSES:
        raise ValueError(f"class {name!r} is not one of {', '.join(CLASSES)}")
    return np.isin(np.asarray(groups), CLASSES[name][0])


def read_semantic_kitti_label(path: str | Path, n_points: int) -> np.ndarray:
    """Return the groups of a SemanticKITTI ``.label`` file of a scan of ``n_points``."""
    path = Path(path)
    size = path.stat().st_size
    if size != 4 * n_points:
        raise LabelError(f"{path}: {size} bytes, but its scan has {n_points} points "
                         f"(one uint32 each: {4 * n_points} bytes)")
    raw = np.fromfile(path, dtype="<u4")
    return groups_of(raw & 0xFFFF, SEMANTIC_KITTI, str(path))


def read_nuscenes_lidarseg(path: str | Path, n_points: int) -> np.ndarray:
    """Return the groups of a nuScenes-lidarseg ``_lidarseg.bin`` of a sweep of ``n_points``."""
    path = Path(path)
    size = path.stat().st_size
    if size != n_points:
        raise LabelError(f"{path}: {size} bytes, but its sweep has {n_points} points "
                         f"(one uint8 each)")
    raw = np.fromfile(path, dtype=np.uint8)
    return groups_of(raw, {k: g for k, (_, g) in NUSCENES_LIDARSEG.items()}, str(path))
