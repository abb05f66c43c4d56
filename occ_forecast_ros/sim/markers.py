"""
Ground truth as visualization_msgs/MarkerArray: the solid primitives of the world.

Two topics: GROUND_TRUTH_STATIC_TOPIC holds one MarkerArray (at the first frame stamp) with
every static primitive and the ground slab; GROUND_TRUTH_TOPIC holds, at every frame
stamp, the moving objects at that instant. Markers are CUBE (oriented box: pose = centre,
scale = size) and CYLINDER (vertical: pose = centre, scale = diameter, diameter, height),
in the `odom` frame, ns = class name, id = object id (stable over time). Each primitive is
grown by `margin` on every side (the range-noise bound plus the coordinate rounding,
sim.lidar.GROUND_TRUTH_MARGIN) so that every simulated
return lies inside the ground truth; the ground is the slab -GROUND_THICKNESS .. +margin.
"""
from __future__ import annotations

import numpy as np

from ..evaluation.groundtruth import CUBE, CYLINDER, GROUND_TRUTH_STATIC_TOPIC, GROUND_TRUTH_TOPIC
from ..io.pointcloud2 import jazzy_typestore, rosbags_header
from .world import CLASS_NAMES, GROUND, Primitives

MARKER_ARRAY_TYPE = "visualization_msgs/msg/MarkerArray"
GROUND_THICKNESS = 0.5
GROUND_ID = 0
COLORS = {  # RGBA per class, for RViz
    "ground": (0.4, 0.4, 0.4, 0.3), "building": (0.7, 0.65, 0.55, 0.8),
    "pole": (0.3, 0.6, 0.3, 0.9), "parked_car": (0.2, 0.4, 0.9, 0.9), "car": (0.9, 0.2, 0.2, 0.9),
    "pedestrian": (1.0, 0.8, 0.0, 0.9), "cyclist": (1.0, 0.4, 0.0, 0.9),
    "canopy": (0.1, 0.5, 0.1, 0.5), "hedge": (0.2, 0.45, 0.1, 0.6),
    "curb": (0.6, 0.6, 0.6, 0.9), "slope": (0.5, 0.45, 0.35, 0.6),
}


def _marker(types, stamp_ns: int, ns: str, obj_id: int, kind: int, centre, yaw: float, scale,
            pitch: float = 0.0):
    c, s = np.cos(yaw / 2), np.sin(yaw / 2)
    q = (0.0, 0.0, float(s), float(c))  # x, y, z, w: rotation about z
    if pitch:  # then about the box's own y axis: q = q_yaw * q_pitch
        cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
        q = (float(-s * sp), float(c * sp), float(s * cp), float(c * cp))
    vec, point, quat = (types["geometry_msgs/msg/Vector3"], types["geometry_msgs/msg/Point"],
                        types["geometry_msgs/msg/Quaternion"])
    return types["visualization_msgs/msg/Marker"](
        header=rosbags_header(stamp_ns, "odom"), ns=ns, id=int(obj_id), type=kind, action=0,
        pose=types["geometry_msgs/msg/Pose"](position=point(*map(float, centre)),
                                             orientation=quat(*q)),
        scale=vec(*map(float, scale)), color=types["std_msgs/msg/ColorRGBA"](*COLORS[ns]),
        lifetime=types["builtin_interfaces/msg/Duration"](sec=0, nanosec=0), frame_locked=False,
        points=[], colors=[], texture_resource="",
        texture=types["sensor_msgs/msg/CompressedImage"](header=rosbags_header(0, ""), format="",
                                                         data=np.zeros(0, np.uint8)),
        uv_coordinates=[], text="", mesh_resource="",
        mesh_file=types["visualization_msgs/msg/MeshFile"](filename="", data=np.zeros(0, np.uint8)),
        mesh_use_embedded_materials=False)


def primitives_to_markers(prims: Primitives, stamp_ns: int, margin: float,
                          ground_extent: tuple[float, float, float, float] | None = None,
                          ground_tiles: np.ndarray | None = None, ground_crest: float = 0.0):
    """
    Build a rosbags MarkerArray of the primitives grown by margin, and the ground.

    The ground is the slab under an (x_min, y_min, x_max, y_max) extent, or the (T, 4) tiles
    x0, y0, x1, y1 of a ground with holes (water), each grown by margin in x and y.
    ground_crest: the most the ground's relief rises or falls (World.relief); the slab
    reaches that far up and down, so that every ground return still lies inside.
    """
    types = jazzy_typestore().types
    cube, cylinder = CUBE, CYLINDER
    markers = []
    top, bottom = margin + ground_crest, -GROUND_THICKNESS - ground_crest
    if ground_extent is not None:
        x0, y0, x1, y1 = ground_extent
        markers.append(_marker(types, stamp_ns, CLASS_NAMES[GROUND], GROUND_ID, cube,
                               ((x0 + x1) / 2, (y0 + y1) / 2, (top + bottom) / 2), 0.0,
                               (x1 - x0, y1 - y0, top - bottom)))
    tiles = np.zeros((0, 4)) if ground_tiles is None else ground_tiles
    for i, (x0, y0, x1, y1) in enumerate(tiles):
        markers.append(_marker(types, stamp_ns, CLASS_NAMES[GROUND], GROUND_ID + i, cube,
                               ((x0 + x1) / 2, (y0 + y1) / 2, (top + bottom) / 2), 0.0,
                               (x1 - x0 + 2 * margin, y1 - y0 + 2 * margin, top - bottom)))
    for b, cls, obj in zip(prims.boxes, prims.box_class, prims.box_id):
        markers.append(_marker(types, stamp_ns, CLASS_NAMES[cls], obj, cube, b[:3], b[6],
                               b[3:6] + 2 * margin))
    for c, cls, obj in zip(prims.cylinders, prims.cyl_class, prims.cyl_id):
        markers.append(_marker(types, stamp_ns, CLASS_NAMES[cls], obj, cylinder,
                               (c[0], c[1], (c[2] + c[3]) / 2), 0.0,
                               (2 * (c[4] + margin), 2 * (c[4] + margin),
                                c[3] - c[2] + 2 * margin)))
    for b, cls, obj in zip(prims.slopes, prims.slope_class, prims.slope_id):
        markers.append(_marker(types, stamp_ns, CLASS_NAMES[cls], obj, cube, b[:3], b[6],
                               b[3:6] + 2 * margin, pitch=b[7]))
    return types[MARKER_ARRAY_TYPE](markers=markers)


__all__ = ["GROUND_TRUTH_TOPIC", "GROUND_TRUTH_STATIC_TOPIC", "MARKER_ARRAY_TYPE",
           "primitives_to_markers"]
