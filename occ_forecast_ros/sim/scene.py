"""
The simulated worlds' vocabulary: street layout, primitive classes, solid primitives.

Both worlds build on it: the street world (sim/world.py) and the mixed world
(sim/mixed_world.py), which world.py's World.generate calls for its mixed layout.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# Street layout (metres).
BLOCK = 64.0  # distance between street centre lines
LANE_OFFSET = 1.9  # driving lane centre, right of the centre line
PARKING_OFFSET = 5.2  # parking lane centre
CURB = 6.5  # road half width
SIDEWALK = 3.5  # sidewalk width (building fronts at CURB + SIDEWALK + setback)
RADIUS_RIGHT = 6.0
RADIUS_LEFT = 9.5
# Distance of the lead (and following) car along the ego's route.
LEAD_GAP_MIN, LEAD_GAP_MAX = 14.0, 26.0
CYCLIST_OFFSET = 3.6  # cyclists ride between the traffic lane and the parked cars
WORLD_LAYOUTS = ("street", "mixed")

# Primitive classes (Marker ids are offset by class; intensities by reflectivity). The
# street world uses the first six; the mixed world (sim/mixed_world.py) all of them.
(GROUND, BUILDING, POLE, PARKED_CAR, CAR, PEDESTRIAN, CYCLIST, CANOPY, HEDGE, CURB_STONE,
 SLOPE) = range(11)
CLASS_NAMES = ("ground", "building", "pole", "parked_car", "car", "pedestrian", "cyclist",
               "canopy", "hedge", "curb", "slope")
REFLECTIVITY = np.array([0.25, 0.45, 0.6, 0.8, 0.8, 0.35, 0.5, 0.3, 0.3, 0.4, 0.25])
# Porous classes: probability per metre of stopping a ray (1/m). A 5 m wide canopy lets
# exp(-0.35 * 5) = 17 % of the rays through, a 1 m hedge 30 %. Zero = solid.
EXTINCTION = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.35, 1.2, 0.0, 0.0])

# Ego vehicle: base_link at the rear axle on the ground, LiDAR on the roof.
EGO_SIZE = np.array([4.7, 1.9, 1.6])
EGO_BASE_TO_CENTRE = 1.35  # box centre ahead of the rear axle
T_BASE_LIDAR = np.array([[1, 0, 0, 1.0], [0, 1, 0, 0.0], [0, 0, 1, 1.85], [0, 0, 0, 1.0]])


@dataclass
class Primitives:
    """
    Solid primitives at one instant, world frame.

    boxes: (B, 7) cx, cy, cz, length (x), width (y), height (z), yaw.
    box_class: (B,) class index; box_id: (B,) stable object id.
    cylinders: (C, 5) cx, cy, z_bottom, z_top, radius; cyl_class, cyl_id likewise.
    slopes: (S, 8) tilted boxes (ramps, embankments): cx, cy, cz, length, width, height,
    yaw, pitch (rotation R = Rz(yaw) Ry(pitch), see slope_rotations); slope_class, slope_id.
    """

    boxes: np.ndarray
    box_class: np.ndarray
    box_id: np.ndarray
    cylinders: np.ndarray
    cyl_class: np.ndarray
    cyl_id: np.ndarray
    slopes: np.ndarray = field(default_factory=lambda: np.zeros((0, 8)))
    slope_class: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    slope_id: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))

    def near(self, xy: np.ndarray, radius: float) -> "Primitives":
        """Return the primitives whose footprint comes within radius of xy (for fast ray casts)."""
        half_diag = 0.5 * np.hypot(self.boxes[:, 3], self.boxes[:, 4])
        bk = np.hypot(self.boxes[:, 0] - xy[0], self.boxes[:, 1] - xy[1]) < radius + half_diag
        ck = (np.hypot(self.cylinders[:, 0] - xy[0], self.cylinders[:, 1] - xy[1])
              < radius + self.cylinders[:, 4])
        reach = 0.5 * np.linalg.norm(self.slopes[:, 3:6], axis=1)
        sk = np.hypot(self.slopes[:, 0] - xy[0], self.slopes[:, 1] - xy[1]) < radius + reach
        return Primitives(self.boxes[bk], self.box_class[bk], self.box_id[bk],
                          self.cylinders[ck], self.cyl_class[ck], self.cyl_id[ck],
                          self.slopes[sk], self.slope_class[sk], self.slope_id[sk])

    @staticmethod
    def concatenate(parts: list["Primitives"]) -> "Primitives":
        return Primitives(*(np.concatenate([getattr(p, f) for p in parts]) for f in
                            ("boxes", "box_class", "box_id", "cylinders", "cyl_class", "cyl_id",
                             "slopes", "slope_class", "slope_id")))


def slope_rotations(slopes: np.ndarray) -> np.ndarray:
    """(S, 3, 3) rotations of tilted boxes: yaw about z, then pitch about the box's own y axis."""
    yaw, pitch = slopes[:, 6], slopes[:, 7]
    cz, sz, cy, sy = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
    zero = np.zeros_like(yaw)
    Rz = np.stack([cz, -sz, zero, sz, cz, zero, zero, zero, zero + 1], axis=1).reshape(-1, 3, 3)
    Ry = np.stack([cy, zero, sy, zero, zero + 1, zero, -sy, zero, cy], axis=1).reshape(-1, 3, 3)
    return Rz @ Ry
