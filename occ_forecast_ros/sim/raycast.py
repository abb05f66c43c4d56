"""
Analytic ray casting against the world's primitives (numba, parallel over rays).

Exact intersections: the ground plane z = 0 or its relief (except over water), oriented
boxes (slab test in the box frame), tilted boxes (slopes and ramps: yaw, then pitch) and
vertical capped cylinders. A ray that starts inside a solid reports no hit on it (the ego
vehicle is not a primitive, but agents may brush past the sensor).

Porous primitives (classes with a positive EXTINCTION, vegetation) are not solid: a ray
entering one stops inside it after an exponentially distributed optical depth, so it
passes a chord of length L with probability exp(-extinction * L). The depth is drawn from
a hash of the ray's seed and the primitive, so a sweep is deterministic from its seed.
"""
from __future__ import annotations

import numba
import numpy as np

from .world import EXTINCTION, GROUND, Primitives, slope_rotations

NO_HIT = -1
N_SECTORS = 720  # azimuth sectors of the ray/primitive culling
# |cos| of the incidence angle reported inside foliage: leaves face every way, so a
# canopy return is neither head-on nor grazing.
FOLIAGE_COS = 0.6


@numba.njit(cache=True)
def _unit_hash(key, j):
    """Return a uniform number in (0, 1) from the ray key and primitive index j (splitmix64)."""
    z = (key + np.uint64(j + 1) * np.uint64(0x9E3779B97F4A7C15)) & np.uint64(0xFFFFFFFFFFFFFFFF)
    z = ((z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)) & np.uint64(0xFFFFFFFFFFFFFFFF)
    z = ((z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)) & np.uint64(0xFFFFFFFFFFFFFFFF)
    z = z ^ (z >> np.uint64(31))
    return (np.float64(z >> np.uint64(11)) + 0.5) / 9007199254740992.0


@numba.njit(cache=True)
def _box_slabs(ox, oy, oz, dx, dy, dz, b):
    """
    Slab-test a ray against box b = (cx, cy, cz, lx, ly, lz, R row-major (9)).

    Returns the distances (t0, t1) where it enters and leaves the box's three slabs (a miss
    when t0 > t1) and the axis (0, 1, 2) of the face entered.
    """
    px, py, pz = ox - b[0], oy - b[1], oz - b[2]
    t0, t1 = -np.inf, np.inf
    axis = -1
    for k in range(3):
        # Box axis k is column k of R: the local coordinate is R[:, k] . p.
        ax, ay, az = b[6 + k], b[9 + k], b[12 + k]
        p = ax * px + ay * py + az * pz
        d = ax * dx + ay * dy + az * dz
        h = b[3 + k] * 0.5
        if abs(d) < 1e-12:
            if p < -h or p > h:
                return np.inf, -np.inf, -1
            continue
        ta = (-h - p) / d
        tb = (h - p) / d
        if ta > tb:
            ta, tb = tb, ta
        if ta > t0:
            t0 = ta
            axis = k
        if tb < t1:
            t1 = tb
        if t0 > t1:
            return np.inf, -np.inf, -1
    return t0, t1, axis


@numba.njit(cache=True)
def _box_hit(ox, oy, oz, dx, dy, dz, b):
    """
    Return the entry distance of a ray into box b and the |cos| of its incidence.

    The distance is inf if none or if the ray starts inside; the incidence is on the face
    entered.
    """
    t0, t1, axis = _box_slabs(ox, oy, oz, dx, dy, dz, b)
    if t0 > t1 or t0 <= 0.0:  # missed, or origin inside (or box behind)
        return np.inf, 0.0
    return t0, abs(b[6 + axis] * dx + b[9 + axis] * dy + b[12 + axis] * dz)


@numba.njit(cache=True)
def _cylinder_span(ox, oy, oz, dx, dy, dz, cyl):
    """
    Return the (entry, exit) distances of a ray through a vertical cylinder.

    Entry is clipped at 0; entry > exit if missed.
    """
    px, py = ox - cyl[0], oy - cyl[1]
    r = cyl[4]
    a = dx * dx + dy * dy
    t0, t1 = 0.0, np.inf
    if a > 1e-14:
        bq = px * dx + py * dy
        cq = px * px + py * py - r * r
        disc = bq * bq - a * cq
        if disc < 0.0:
            return 1.0, 0.0
        sq = np.sqrt(disc)
        t0 = max(t0, (-bq - sq) / a)
        t1 = min(t1, (-bq + sq) / a)
    elif px * px + py * py > r * r:
        return 1.0, 0.0
    if abs(dz) > 1e-12:
        ta = (cyl[2] - oz) / dz
        tb = (cyl[3] - oz) / dz
        if ta > tb:
            ta, tb = tb, ta
        t0 = max(t0, ta)
        t1 = min(t1, tb)
    elif oz < cyl[2] or oz > cyl[3]:
        return 1.0, 0.0
    return t0, t1


@numba.njit(cache=True)
def _cylinder_hit(ox, oy, oz, dx, dy, dz, cyl):
    """Entry distance into a vertical capped cylinder (cx, cy, z0, z1, r); inf if none. Cap flag."""
    px, py = ox - cyl[0], oy - cyl[1]
    r = cyl[4]
    a = dx * dx + dy * dy
    t_side0, t_side1 = -np.inf, np.inf
    if a > 1e-14:
        bq = px * dx + py * dy
        cq = px * px + py * py - r * r
        disc = bq * bq - a * cq
        if disc < 0.0:
            return np.inf, False
        sq = np.sqrt(disc)
        t_side0 = (-bq - sq) / a
        t_side1 = (-bq + sq) / a
    elif px * px + py * py > r * r:
        return np.inf, False
    if abs(dz) > 1e-12:
        ta = (cyl[2] - oz) / dz
        tb = (cyl[3] - oz) / dz
        if ta > tb:
            ta, tb = tb, ta
    else:
        if oz < cyl[2] or oz > cyl[3]:
            return np.inf, False
        ta, tb = -np.inf, np.inf
    t0 = max(t_side0, ta)
    t1 = min(t_side1, tb)
    if t0 > t1 or t0 <= 0.0:
        return np.inf, False
    return t0, ta > t_side0


@numba.njit(cache=True)
def _ground_hit(ox, oy, oz, dx, dy, dz, relief):
    """
    Where a descending ray meets the ground z = h(x, y), and |cos| of its incidence there.

    h is the sum of the relief's waves (kx, ky, phase, amplitude): amplitude *
    sin(kx x + ky y + phase); no waves: the plane z = 0. Newton's method from the plane's
    intersection; inf where it does not converge. world.MAX_RELIEF_M bounds the relief
    so that this finds the first crossing (test_sim_mixed checks it against a march).
    """
    t = -oz / dz
    if relief.shape[0] == 0:
        return t, -dz
    for _ in range(12):
        hx, hy = ox + t * dx, oy + t * dy
        h, gx, gy = 0.0, 0.0, 0.0
        for w in range(relief.shape[0]):
            phase = relief[w, 0] * hx + relief[w, 1] * hy + relief[w, 2]
            h += relief[w, 3] * np.sin(phase)
            c = relief[w, 3] * np.cos(phase)
            gx += c * relief[w, 0]
            gy += c * relief[w, 1]
        slope = dz - (gx * dx + gy * dy)  # d/dt of the ray's height above the ground
        if slope >= -1e-9:
            return np.inf, 0.0
        step = (oz + t * dz - h) / slope
        t -= step
        if abs(step) < 1e-6:
            return t, abs(dz - gx * dx - gy * dy) / np.sqrt(1.0 + gx * gx + gy * gy)
    return np.inf, 0.0


@numba.njit(parallel=True, cache=True)
def _cast(origins, dirs, boxes, cylinders, extinction, water, relief, keys, sector_start,
          sector_items, n_sectors, max_range, out_t, out_obj, out_cos):
    n = origins.shape[0]
    nb = boxes.shape[0]
    for i in numba.prange(n):
        ox, oy, oz = origins[i, 0], origins[i, 1], origins[i, 2]
        dx, dy, dz = dirs[i, 0], dirs[i, 1], dirs[i, 2]
        best = max_range
        obj = -1
        cosi = 0.0
        if dz < -1e-9:  # the ground: the plane z = 0, or its relief
            t, c_ground = _ground_hit(ox, oy, oz, dx, dy, dz, relief)
            if 0.0 < t < best:
                hx, hy = ox + t * dx, oy + t * dy
                wet = False
                for w in range(water.shape[0]):
                    if water[w, 0] <= hx <= water[w, 2] and water[w, 1] <= hy <= water[w, 3]:
                        wet = True
                        break
                if not wet:  # water gives no return: the ray goes on (it is open space)
                    best, obj, cosi = t, -2, c_ground
        az = np.arctan2(dy, dx)
        sec = int((az + np.pi) / (2 * np.pi) * n_sectors)
        if sec >= n_sectors:
            sec = n_sectors - 1
        for q in range(sector_start[sec], sector_start[sec + 1]):
            j = sector_items[q]
            if extinction[j] > 0.0:  # porous: stop after an exponential optical depth, if inside
                if j < nb:
                    ta, tb, _ = _box_slabs(ox, oy, oz, dx, dy, dz, boxes[j])
                    ta = max(ta, 0.0)
                else:
                    ta, tb = _cylinder_span(ox, oy, oz, dx, dy, dz, cylinders[j - nb])
                if ta < tb and ta < best:
                    t = ta - np.log(_unit_hash(keys[i], j)) / extinction[j]
                    if t < tb and t < best:
                        best, obj, cosi = t, j, FOLIAGE_COS
            elif j < nb:
                t, c_box = _box_hit(ox, oy, oz, dx, dy, dz, boxes[j])
                if t < best:
                    best, obj, cosi = t, j, c_box
            else:
                cj = j - nb
                t, cap = _cylinder_hit(ox, oy, oz, dx, dy, dz, cylinders[cj])
                if t < best:
                    best, obj = t, j
                    if cap:
                        cosi = abs(dz)
                    else:
                        hx = ox + t * dx - cylinders[cj, 0]
                        hy = oy + t * dy - cylinders[cj, 1]
                        hn = np.sqrt(hx * hx + hy * hy) + 1e-12
                        cosi = abs(hx * dx + hy * dy) / hn
        out_t[i] = best
        out_obj[i] = obj
        out_cos[i] = cosi


def _azimuth_sectors(centre_xy: np.ndarray, prim_xy: np.ndarray, prim_radius: np.ndarray,
                     n_sectors: int, origin_spread: float) -> tuple[np.ndarray, np.ndarray]:
    """
    Return CSR lists of the primitives each azimuth sector may touch.

    A sector (seen from centre) may touch a primitive's bounding circle.

    Rays are binned by the azimuth of their direction; the origins lie within origin_spread
    of centre, which widens every primitive's angular interval accordingly. This is what
    makes casting fast: a ray tests a dozen primitives instead of hundreds.
    """
    rel = prim_xy - centre_xy
    dist = np.hypot(rel[:, 0], rel[:, 1])
    reach = prim_radius + origin_spread
    ang = np.arctan2(rel[:, 1], rel[:, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        half = np.where(dist > reach,
                        np.arcsin(np.clip(reach / np.maximum(dist, 1e-9), 0, 1)), np.pi)
    width = 2 * np.pi / n_sectors
    lo = np.floor((ang - half + np.pi) / width).astype(np.int64)
    hi = np.floor((ang + half + np.pi) / width).astype(np.int64)
    full = half >= np.pi - 1e-9
    items, sectors = [], []
    for j in range(len(dist)):
        if full[j] or hi[j] - lo[j] + 1 >= n_sectors:
            secs = np.arange(n_sectors)
        else:
            secs = np.arange(lo[j], hi[j] + 1) % n_sectors
        sectors.append(secs)
        items.append(np.full(len(secs), j, np.int64))
    if items:
        sectors_a, items_a = np.concatenate(sectors), np.concatenate(items)
    else:
        sectors_a, items_a = np.zeros(0, np.int64), np.zeros(0, np.int64)
    order = np.argsort(sectors_a, kind="stable")
    start = np.zeros(n_sectors + 1, np.int64)
    np.add.at(start, sectors_a + 1, 1)
    return np.cumsum(start), items_a[order]


def cast_rays(origins: np.ndarray, dirs: np.ndarray, prims: Primitives, max_range: float,
              water: np.ndarray | None = None, ray_keys: np.ndarray | None = None,
              relief: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Return the first hit of every ray (world frame).

    The hit: distance (R,) (inf = none within max_range), class index (R,) (NO_HIT = none)
    and |cos| of the incidence angle (R,).

    water: (W, 4) rectangles x0, y0, x1, y1 where the ground gives no return.
    ray_keys: (R,) uint64 seeds of the rays' depths in porous primitives (needed only
    when prims holds some; zeros otherwise).
    relief: (K, 4) waves kx, ky (rad/m), phase, amplitude (m) whose sum is the ground's
    height (World.relief); None or none: the plane z = 0.
    """
    # Yawed boxes and tilted slopes alike as (centre, size, rotation row-major).
    yawed = np.concatenate([prims.boxes, np.zeros((len(prims.boxes), 1))], axis=1)
    solid_boxes = np.concatenate([yawed, np.asarray(prims.slopes, np.float64).reshape(-1, 8)])
    boxes = np.zeros((len(solid_boxes), 15))
    if len(boxes):
        boxes[:, :6] = solid_boxes[:, :6]
        boxes[:, 6:] = slope_rotations(solid_boxes).reshape(-1, 9)
    cyl = np.ascontiguousarray(prims.cylinders, dtype=np.float64).reshape(-1, 5)
    n = len(origins)
    t = np.empty(n)
    obj = np.empty(n, np.int64)
    cosi = np.empty(n)
    origins = np.ascontiguousarray(origins, np.float64)
    centre = origins[:, :2].mean(axis=0) if n else np.zeros(2)
    spread = float(np.max(np.hypot(*(origins[:, :2] - centre).T))) if n else 0.0
    # Bounding circles: half the footprint diagonal (a pitch only shortens the length).
    prim_xy = np.concatenate([boxes[:, :2], cyl[:, :2]])
    prim_r = np.concatenate([0.5 * np.hypot(boxes[:, 3], boxes[:, 4]), cyl[:, 4]])
    classes = np.concatenate([prims.box_class, prims.slope_class, prims.cyl_class]).astype(np.int64)
    extinction = EXTINCTION[classes] if len(classes) else np.zeros(0)
    if ray_keys is None:
        if np.any(extinction > 0):
            raise ValueError("cast_rays: porous primitives need ray_keys")
        ray_keys = np.zeros(n, np.uint64)
    water = (np.zeros((0, 4)) if water is None
             else np.ascontiguousarray(water, np.float64).reshape(-1, 4))
    relief = (np.zeros((0, 4)) if relief is None
              else np.ascontiguousarray(relief, np.float64).reshape(-1, 4))
    start, items = _azimuth_sectors(centre, prim_xy, prim_r, N_SECTORS, spread)
    _cast(origins, np.ascontiguousarray(dirs, np.float64), boxes, cyl,
          np.ascontiguousarray(extinction), water, relief,
          np.ascontiguousarray(ray_keys, np.uint64),
          start, items, N_SECTORS, float(max_range), t, obj, cosi)
    cls = np.full(n, NO_HIT, np.int64)
    hit_obj = obj >= 0
    cls[hit_obj] = classes[obj[hit_obj]]
    cls[obj == -2] = GROUND
    t[obj == -1] = np.inf
    return t, cls, cosi
