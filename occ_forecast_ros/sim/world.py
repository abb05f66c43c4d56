"""
The procedural street world, and the ego vehicle's drive through it.

The world is a Manhattan grid of streets lined with buildings, poles, parked cars, traffic
and pedestrians.

Everything is solid primitives in the world (odometry) frame, z up, ground at z = 0:
oriented boxes (buildings, vehicles, pedestrians) and vertical cylinders (poles, trees).
The world is a pure function of the seed: `World.generate(seed, duration_s, rate_hz)`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from .mixed_world import mixed_scene
from .paths import Route, arc_length_at_times, lane_route, random_walk, speed_profile
from .scene import (  # noqa: F401 (the names the other modules take from here)
    BLOCK, BUILDING, CANOPY, CAR, CLASS_NAMES, CURB, CURB_STONE, CYCLIST,
    CYCLIST_OFFSET, EGO_BASE_TO_CENTRE, EGO_SIZE, EXTINCTION, GROUND, HEDGE,
    LANE_OFFSET, LEAD_GAP_MAX, LEAD_GAP_MIN, PARKED_CAR, PARKING_OFFSET,
    PEDESTRIAN, POLE, Primitives, RADIUS_LEFT, RADIUS_RIGHT, REFLECTIVITY,
    SIDEWALK, SLOPE, T_BASE_LIDAR, WORLD_LAYOUTS, slope_rotations)


@dataclass
class Agent:
    """A moving object: box size (3,), class, and its trajectory at the frame times."""

    size: np.ndarray
    cls: int
    xy: np.ndarray  # (T, 2)
    yaw: np.ndarray  # (T,)
    obj_id: int = 0


@dataclass
class World:
    """Static primitives, moving agents and the ego trajectory sampled at the frame times."""

    seed: int
    times_s: np.ndarray
    static: Primitives
    agents: list[Agent]
    ego_xy: np.ndarray
    ego_yaw: np.ndarray
    ego_speed: np.ndarray
    info: dict = field(default_factory=dict)
    # Where the ground gives no return (x0, y0, x1, y1), and the ground's solid tiles as
    # boxes (None: one slab under the whole drive, the street world).
    water: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    ground_tiles: np.ndarray | None = None
    # The ground's height as a sum of waves (kx, ky, phase, amplitude; raycast.cast_rays);
    # none: the plane z = 0.
    relief: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))

    @property
    def n_frames(self) -> int:
        return len(self.times_s)

    def T_odom_base(self, k: int) -> np.ndarray:
        """Ego pose at frame k: base_link in the odometry frame (planar motion on the ground)."""
        c, s = np.cos(self.ego_yaw[k]), np.sin(self.ego_yaw[k])
        T = np.eye(4)
        T[:2, :2] = [[c, -s], [s, c]]
        T[:2, 3] = self.ego_xy[k]
        return T

    def primitives_at(self, k: int) -> Primitives:
        """Return the static and moving primitives at frame k (without the ego vehicle itself)."""
        if not self.agents:
            return self.static
        boxes = np.array([[a.xy[k, 0], a.xy[k, 1], a.size[2] / 2, a.size[0], a.size[1], a.size[2],
                           a.yaw[k]]
                          for a in self.agents])
        moving = Primitives(boxes, np.array([a.cls for a in self.agents]),
                            np.array([a.obj_id for a in self.agents]),
                            np.zeros((0, 5)), np.zeros(0, np.int64), np.zeros(0, np.int64))
        return Primitives.concatenate([self.static, moving])

    @classmethod
    def generate(cls, seed: int, duration_s: float, rate_hz: float, *, n_cars: int | None = None,
                 n_pedestrians: int | None = None, layout: str = "street",
                 ground_relief_m: float = 0.0) -> "World":
        """
        Generate the world of a seed: a drive of duration_s seconds sampled at rate_hz.

        layout: "street" (facades along every street, the bundled bags' world) or "mixed"
        (sim/mixed_world.py: open areas, vegetation, water, slopes; cyclists; traffic from
        sparse to dense). ground_relief_m: the standard deviation of the ground's height
        (ground_relief; 0: the plane z = 0, and the same bytes as without it).
        """
        if layout not in WORLD_LAYOUTS:
            raise ValueError(
                f"unknown world layout {layout!r} (known: {', '.join(WORLD_LAYOUTS)})")
        rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x51D]))
        n = int(round(duration_s * rate_hz))
        times = np.arange(n) / rate_hz

        # Ego: a walk over the grid starting mid-block on the street y = 0 heading +x.
        ego_cruise = float(rng.uniform(7.0, 10.0))
        n_nodes = int(np.ceil(duration_s * ego_cruise / BLOCK)) + 2
        nodes, dirs = random_walk(rng, (0, 0), 0, n_nodes, p_turn=0.6)
        start = np.array([-BLOCK / 2, -LANE_OFFSET])
        ego_route = lane_route(start, 0, nodes, dirs, BLOCK, LANE_OFFSET, RADIUS_RIGHT, RADIUS_LEFT)
        # Stops (stop line or red light) before some intersections that the ego goes straight
        # over.
        stops, dwell = _stop_lines(rng, ego_route, nodes, dirs)
        ego_v = speed_profile(ego_route, ego_cruise, start_speed=ego_cruise, stops=stops)
        ego_s = arc_length_at_times(ego_route, ego_v, times, dwell)
        ego_xy, ego_yaw = ego_route.at(ego_s)
        ego_speed = np.gradient(ego_s, times) if len(times) > 1 else np.full(len(times), ego_cruise)

        # Blocks the ego may see (a VLP-class range reaches about 1.5 blocks down a street):
        # every block within two blocks of one the ego drives through.
        visited = {(int(np.floor(x / BLOCK)), int(np.floor(y / BLOCK))) for x, y in ego_xy[::5]}
        blocks = sorted({(i + di, j + dj) for i, j in visited
                         for di in range(-2, 3) for dj in range(-2, 3)})
        density, n_cyclists, water, ground_tiles = 1.0, 0, np.zeros((0, 4)), None
        if layout == "mixed":
            scene = mixed_scene(int(seed), blocks, nodes)
            static, water = scene.static, scene.water
            ground_tiles, density = scene.ground_tiles, scene.traffic_density
            n_cyclists = int(round(density * max(4, 2 * len(visited))))
        else:
            static = _static_scene(int(seed), blocks)

        # Traffic and pedestrians near the ego's path.
        n_cars = int(n_cars if n_cars is not None
                     else round(density * max(40, 12 * len(visited))))
        # A car ahead of the ego in its lane and one behind, following its route with a gap
        # that breathes (so the relative motion is not zero), then independent traffic.
        # The lead car mirrors the ego's stops: the two queue at the same light.
        agents = [_follower(rng, ego_route, ego_s, times, ahead=True),
                  _follower(rng, ego_route, ego_s, times, ahead=False)]
        obj = 100000
        for _ in range(n_cars):
            agents.append(_random_car(rng, times, ego_xy))
        n_peds = int(n_pedestrians if n_pedestrians is not None
                     else round(density * max(40, 10 * len(visited))))
        for _ in range(n_peds):
            agents.append(_random_pedestrian(rng, ego_xy, times))
        for _ in range(n_cyclists):  # at the road's edge, inside the parked cars' lane
            agents.append(_random_car(rng, times, ego_xy, lane_offset=CYCLIST_OFFSET,
                                      cruise=(3.0, 7.0), cls=CYCLIST))
        agents = _remove_collisions(agents, ego_xy, ego_yaw)
        for a in agents:
            a.obj_id = obj
            obj += 1
        static = _drop_overlapping_static(static, agents, ego_xy, ego_yaw)
        info = {"ego_cruise_m_s": ego_cruise, "n_cars": sum(a.cls == CAR for a in agents),
                "n_pedestrians": sum(a.cls == PEDESTRIAN for a in agents),
                "n_static": len(static.boxes) + len(static.cylinders) + len(static.slopes)}
        if layout == "mixed":
            info["n_cyclists"] = sum(a.cls == CYCLIST for a in agents)
            info["traffic_density"] = density
        relief = ground_relief(int(seed), ground_relief_m)
        if len(relief):
            info["ground_relief_m"] = float(ground_relief_m)
        return cls(int(seed), times, static, agents, ego_xy, ego_yaw, ego_speed, info, water,
                   ground_tiles, relief)


#: Waves in a drive's ground relief, and the range of their wavelengths (m): the grades,
#: crowns and dips of real roads over tens of metres, a few per cent of slope at most.
RELIEF_WAVES = 4
RELIEF_WAVELENGTH_M = (20.0, 100.0)
#: The largest standard deviation drawn: its slopes (at most 4.4 %) stay below what the
#: ray cast's Newton step from the plane resolves to the first crossing; at 0.1 m about 1 %
#: of the grazing rays would miss the ground or hit it late. Real roads spread by about
#: this much around their fitted plane (docs/simulator.md "Ground relief").
MAX_RELIEF_M = 0.05


def ground_relief(seed: int, std_m: float) -> np.ndarray:
    """
    Return the ground's relief of a seed: (RELIEF_WAVES, 4) kx, ky, phase, amplitude.

    Real roads are not the plane a ground fit gives: on the real KITTI drive 3-25 m from
    the car, 90 % of the returns within 0.4 m of the fitted road lie more than 2 cm off
    it (the simulated plane: 9-16 %; docs/simulator.md "Ground relief"). Waves of random
    direction and wavelength whose sum has the standard deviation ``std_m``, from their
    own stream of the seed (every other draw of the drive stays as it was); std_m 0: no
    waves.
    """
    if not 0.0 <= std_m <= MAX_RELIEF_M:
        raise ValueError(f"ground relief {std_m} m must be in [0, {MAX_RELIEF_M}]")
    if std_m == 0.0:
        return np.zeros((0, 4))
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x6E1]))
    wavelength = rng.uniform(*RELIEF_WAVELENGTH_M, RELIEF_WAVES)
    heading = rng.uniform(0.0, 2 * np.pi, RELIEF_WAVES)
    k = 2 * np.pi / wavelength
    amplitude = np.full(RELIEF_WAVES, std_m * np.sqrt(2.0 / RELIEF_WAVES))
    return np.stack([k * np.cos(heading), k * np.sin(heading),
                     rng.uniform(0.0, 2 * np.pi, RELIEF_WAVES), amplitude], axis=1)


def _static_scene(seed: int, blocks: list[tuple[int, int]]) -> Primitives:
    """
    Build the buildings, poles, trees and parked cars of the given blocks.

    Each block comes from its own seed.
    """
    boxes, bcls, cyls, ccls = [], [], [], []
    for bi, bj in blocks:
        # Each block from its own stream, so a block looks the same whatever the ego's route.
        brng = np.random.default_rng(
            np.random.SeedSequence([seed, 0xB10C, bi + 10000, bj + 10000]))
        x0, y0 = bi * BLOCK, bj * BLOCK
        inner = CURB + SIDEWALK
        # Four block sides: (start corner, along direction, outward normal to the street).
        sides = [((x0 + inner, y0 + inner), (1, 0), (0, -1)),
                 ((x0 + BLOCK - inner, y0 + BLOCK - inner), (-1, 0), (0, 1)),
                 ((x0 + inner, y0 + BLOCK - inner), (0, -1), (-1, 0)),
                 ((x0 + BLOCK - inner, y0 + inner), (0, 1), (1, 0))]
        side_len = BLOCK - 2 * inner
        for (cx, cy), along, out in sides:
            along, out = np.array(along, float), np.array(out, float)
            corner = np.array([cx, cy])
            u = float(brng.uniform(0, 3))
            while u < side_len - 4:
                width = float(min(brng.uniform(7, 20), side_len - u))
                if brng.random() < 0.2:  # a gap between buildings (driveway, courtyard)
                    u += width * 0.5
                    continue
                depth = float(brng.uniform(8, 16))
                height = float(brng.uniform(5, 22))
                setback = float(brng.uniform(0, 2.5))
                centre = corner + along * (u + width / 2) - out * (setback + depth / 2)
                yaw = np.arctan2(along[1], along[0])
                boxes.append([centre[0], centre[1], height / 2, width, depth, height, yaw])
                bcls.append(BUILDING)
                u += width + float(brng.uniform(0, 1.5))
            # Poles and trees on the sidewalk, 1 m from the curb.
            u = float(brng.uniform(2, 10))
            while u < side_len:
                p = corner + along * u + out * (SIDEWALK - 1.0)
                if brng.random() < 0.5:
                    cyls.append([p[0], p[1], 0.0, float(brng.uniform(4, 8)),
                                 float(brng.uniform(0.12, 0.2))])
                else:  # a tree: a trunk and a wide crown on top
                    h = float(brng.uniform(2.5, 3.5))
                    cyls.append([p[0], p[1], 0.0, h, 0.18])
                    cyls.append([p[0], p[1], h, h + float(brng.uniform(2, 4)),
                                 float(brng.uniform(1.2, 2.0))])
                    ccls.append(POLE)
                ccls.append(POLE)
                u += float(brng.uniform(12, 25))
            # Parked cars in the parking lane along this side.
            u = float(brng.uniform(0, 6))
            while u < side_len - 5:
                if brng.random() < 0.55:
                    length, width, height = (brng.uniform(3.9, 5.0), brng.uniform(1.7, 2.0),
                                             brng.uniform(1.4, 1.9))
                    p = (corner + along * (u + length / 2)
                         + out * (SIDEWALK + CURB - PARKING_OFFSET))
                    yaw = np.arctan2(along[1], along[0]) + brng.normal(0, 0.03)
                    boxes.append([p[0], p[1], height / 2, length, width, height, yaw])
                    bcls.append(PARKED_CAR)
                    u += length + brng.uniform(0.8, 2.5)
                else:
                    u += brng.uniform(3, 8)
    boxes_a = np.array(boxes, dtype=np.float64).reshape(-1, 7)
    cyls_a = np.array(cyls, dtype=np.float64).reshape(-1, 5)
    return Primitives(boxes_a, np.array(bcls, np.int64), np.arange(len(boxes_a)),
                      cyls_a, np.array(ccls, np.int64), 50000 + np.arange(len(cyls_a)))


def _stop_lines(rng: np.random.Generator, route: Route, nodes: list[tuple[int, int]],
                dirs: list[int], p_stop: float = 0.35) -> tuple[list[int], dict[int, float]]:
    """
    Route indices of stops before straight-through intersections, and their dwell times.

    The ego queues behind its lead car (14-26 m ahead, see _follower): it stops far enough
    back that the lead car, mirroring the stop, waits 3-15 m before the crossing street.
    """
    stops, dwell = [], {}
    for k in range(1, len(nodes)):
        if dirs[k] != dirs[k - 1] or rng.random() >= p_stop:
            continue
        centre = np.array(nodes[k], dtype=np.float64) * BLOCK
        i = int(np.argmin(np.linalg.norm(route.points - centre, axis=1)))
        i = int(np.searchsorted(route.s, route.s[i] - (CURB + 3.0 + LEAD_GAP_MAX)))
        if 0 < i < len(route.s) - 1:
            stops.append(i)
            dwell[i] = float(rng.uniform(1.5, 5.0))
    return stops, dwell


def _follower(rng: np.random.Generator, route: Route, ego_s: np.ndarray, times: np.ndarray,
              ahead: bool) -> Agent:
    """
    Place a car on the ego's own route, a varying 14-26 m ahead of (or behind) the ego.

    The gap is a function of the ego's travelled distance, so it freezes when the ego stops
    and the follower never reverses: its speed is the ego's times 1 +/- 6 * 2 pi / wavelength.
    """
    wavelength = float(rng.uniform(90.0, 160.0))
    phase = float(rng.uniform(0, 2 * np.pi))
    mean = 0.5 * (LEAD_GAP_MIN + LEAD_GAP_MAX)
    gap = mean + (LEAD_GAP_MAX - mean) * np.sin(2 * np.pi * ego_s / wavelength + phase)
    s = ego_s + (gap if ahead else -gap)
    xy, yaw = route.at(s)
    # Behind the start of the route the car is placed on the lane's backward extension.
    before = s < 0
    if before.any():
        xy[before] = route.points[0] + s[before, None] * np.array([np.cos(route.heading[0]),
                                                                   np.sin(route.heading[0])])
    size = np.array([rng.uniform(4.0, 5.2), rng.uniform(1.75, 2.05), rng.uniform(1.45, 1.95)])
    return Agent(size=size, cls=CAR, xy=xy, yaw=yaw)


def _random_car(rng: np.random.Generator, times: np.ndarray, ego_xy: np.ndarray,
                lane_offset: float = LANE_OFFSET, cruise: tuple[float, float] = (5.0, 13.0),
                cls: int = CAR) -> Agent:
    """
    Draw a car (or cyclist) driving its own walk over the grid from a start near the ego's path.

    Half the cars are already driving at t = 0. The other half wait at their start (as at
    a traffic light) and pull away shortly before the ego passes them, so that traffic
    stays around the ego for the whole drive.
    """
    k = int(rng.integers(len(ego_xy)))
    px, py = ego_xy[k] + rng.normal(0, 20, 2)
    if rng.random() < 0.5:  # street along x (y = j * BLOCK) or along y
        j = int(np.round(py / BLOCK))
        d = 0 if rng.random() < 0.5 else 2
        i = int(np.floor(px / BLOCK)) if d == 0 else int(np.ceil(px / BLOCK))
    else:
        i = int(np.round(px / BLOCK))
        d = 1 if rng.random() < 0.5 else 3
        j = int(np.floor(py / BLOCK)) if d == 1 else int(np.ceil(py / BLOCK))
    node = (i, j)
    dvec = np.array([[1, 0], [0, 1], [-1, 0], [0, -1]][d], float)
    right = np.array([dvec[1], -dvec[0]])
    start = np.array(node, float) * BLOCK + dvec * rng.uniform(8, BLOCK - 20) + right * lane_offset
    walk_nodes, dirs = random_walk(rng, node, d, int(times[-1] * 14 / BLOCK) + 3, p_turn=0.5)
    route = lane_route(start, d, walk_nodes, dirs, BLOCK, lane_offset, RADIUS_RIGHT, RADIUS_LEFT)
    cruise = float(rng.uniform(*cruise))
    waiting = rng.random() < 0.5
    t_depart = max(0.0, float(times[k] - rng.uniform(0.0, 4.0))) if waiting else 0.0
    v = speed_profile(route, cruise, start_speed=0.0 if waiting else cruise)
    s = arc_length_at_times(route, v, np.maximum(times - t_depart, 0.0))
    xy, yaw = route.at(s)
    if cls == CYCLIST:
        return Agent(size=np.array([rng.uniform(1.6, 1.9), rng.uniform(0.5, 0.7),
                                    rng.uniform(1.6, 1.9)]),
                     cls=CYCLIST, xy=xy, yaw=yaw)
    size = np.array([rng.uniform(4.0, 5.2), rng.uniform(1.75, 2.05), rng.uniform(1.45, 1.95)])
    if rng.random() < 0.1:  # a van or a small truck
        size = np.array([rng.uniform(6.0, 9.0), rng.uniform(2.2, 2.5), rng.uniform(2.5, 3.4)])
    return Agent(size=size, cls=CAR, xy=xy, yaw=yaw)


def _random_pedestrian(rng: np.random.Generator, ego_xy: np.ndarray, times: np.ndarray) -> Agent:
    """
    Draw a pedestrian walking along a sidewalk, passing near the ego's path at a random frame.

    Some cross the street on the way.
    """
    k = int(rng.integers(len(ego_xy)))
    px, py = ego_xy[k] + rng.normal(0, 15, 2)
    side = 1 if rng.random() < 0.5 else -1
    offset = side * (CURB + SIDEWALK * rng.uniform(0.5, 0.85))
    speed = float(rng.uniform(0.9, 1.7))
    if rng.random() < 0.5:  # along a street that runs along x
        heading = 0.0 if rng.random() < 0.5 else np.pi
        anchor = np.array([px, np.round(py / BLOCK) * BLOCK + offset])
    else:
        heading = np.pi / 2 if rng.random() < 0.5 else -np.pi / 2
        anchor = np.array([np.round(px / BLOCK) * BLOCK + offset, py])
    d = np.array([np.cos(heading), np.sin(heading)])
    rel = times - times[k]  # the walk passes the anchor at frame k
    if rng.random() < 0.3:  # crossing to the other sidewalk, starting near the anchor
        t_turn = float(rng.uniform(-3.0, 3.0))
        cross = _street_normal(heading, offset)
        t_end = t_turn + 2 * abs(offset) / speed
        seg1 = np.minimum(rel, t_turn)
        seg2 = np.clip(rel - t_turn, 0, t_end - t_turn)
        seg3 = np.maximum(rel - t_end, 0)
        xy = anchor + speed * (seg1[:, None] * d + seg2[:, None] * cross + seg3[:, None] * d)
        yaw = np.where((rel > t_turn) & (rel < t_end), np.arctan2(cross[1], cross[0]), heading)
    else:
        xy = anchor + speed * rel[:, None] * d
        yaw = np.full(len(times), heading)
    size = np.array([rng.uniform(0.45, 0.7), rng.uniform(0.5, 0.75), rng.uniform(1.55, 1.9)])
    return Agent(size=size, cls=PEDESTRIAN, xy=xy, yaw=np.asarray(yaw, float))


def _street_normal(heading: float, offset: float) -> np.ndarray:
    """
    Return the unit vector from a sidewalk towards the other side.

    The sidewalk lies at signed offset from the centre line.
    """
    along_x = abs(np.cos(heading)) > 0.5
    return np.array([0.0, -np.sign(offset)]) if along_x else np.array([-np.sign(offset), 0.0])


def _corners(xy: np.ndarray, yaw: np.ndarray, size: np.ndarray, margin: float) -> np.ndarray:
    """(T, 4, 2) footprint corners of a box trajectory, grown by margin."""
    hl, hw = size[0] / 2 + margin, size[1] / 2 + margin
    local = np.array([[hl, hw], [hl, -hw], [-hl, -hw], [-hl, hw]])
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    x = xy[:, None, 0] + c * local[None, :, 0] - s * local[None, :, 1]
    y = xy[:, None, 1] + s * local[None, :, 0] + c * local[None, :, 1]
    return np.stack([x, y], axis=-1)


def _overlap(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(T,) whether footprints a and b (T, 4, 2) overlap at each time (separating axis test)."""
    hit = np.ones(len(a), bool)
    for poly in (a, b):
        for e in range(2):
            edge = poly[:, e + 1] - poly[:, e]
            axis = np.stack([-edge[:, 1], edge[:, 0]], axis=1)
            pa = np.einsum("tkd,td->tk", a, axis)
            pb = np.einsum("tkd,td->tk", b, axis)
            hit &= (pa.max(1) >= pb.min(1)) & (pb.max(1) >= pa.min(1))
    return hit


def _ego_footprint(ego_xy: np.ndarray, ego_yaw: np.ndarray, margin: float) -> np.ndarray:
    centre = ego_xy + EGO_BASE_TO_CENTRE * np.stack([np.cos(ego_yaw), np.sin(ego_yaw)], axis=1)
    return _corners(centre, ego_yaw, EGO_SIZE, margin)


def _remove_collisions(agents: list[Agent], ego_xy: np.ndarray, ego_yaw: np.ndarray) -> list[Agent]:
    """
    Keep agents (greedily, in order) that never overlap the ego or an agent already kept.

    The traffic is not interactive (no car following), so agents whose independent paths
    would collide are dropped instead.
    """
    ego = _ego_footprint(ego_xy, ego_yaw, 0.5)
    kept: list[tuple[Agent, np.ndarray]] = []
    for a in agents:
        fp = _corners(a.xy, a.yaw, a.size, 0.3)
        if _overlap(fp, ego).any():
            continue
        if any(_overlap(fp, other).any() for _, other in kept):
            continue
        kept.append((a, fp))
    return [a for a, _ in kept]


def _drop_overlapping_static(static: Primitives, agents: list[Agent], ego_xy: np.ndarray,
                             ego_yaw: np.ndarray) -> Primitives:
    """Remove parked cars, poles and trunks that the ego or a moving agent would pass through."""
    paths = ([_ego_footprint(ego_xy, ego_yaw, 0.3)]
             + [_corners(a.xy, a.yaw, a.size, 0.2) for a in agents])
    fp = np.concatenate(paths)  # (P*T, 4, 2) every footprint at every frame
    centres = fp.mean(axis=1)
    reach = np.max(np.linalg.norm(fp - centres[:, None], axis=2))
    tree = cKDTree(centres)

    keep_b = np.ones(len(static.boxes), bool)
    for j, (b, c) in enumerate(zip(static.boxes, static.box_class)):
        if c != PARKED_CAR:
            continue
        near = tree.query_ball_point(b[:2], reach + 0.5 * np.hypot(b[3], b[4]))
        if near:
            box_fp = np.repeat(_corners(b[None, :2], b[None, 6], b[3:6], 0.0), len(near), axis=0)
            keep_b[j] = not _overlap(box_fp, fp[near]).any()
    # Tree crowns start above every agent's head; only trunks and poles can be walked into.
    keep_c = np.ones(len(static.cylinders), bool)
    for j, c in enumerate(static.cylinders):
        if c[2] > 2.0:
            continue
        near = tree.query_ball_point(c[:2], reach + c[4])
        if near:
            pole_fp = np.repeat(_corners(c[None, :2], np.zeros(1), np.full(3, 2 * c[4]), 0.0),
                                len(near), axis=0)
            keep_c[j] = not _overlap(pole_fp, fp[near]).any()
    return Primitives(static.boxes[keep_b], static.box_class[keep_b], static.box_id[keep_b],
                      static.cylinders[keep_c], static.cyl_class[keep_c], static.cyl_id[keep_c],
                      static.slopes, static.slope_class, static.slope_id)
