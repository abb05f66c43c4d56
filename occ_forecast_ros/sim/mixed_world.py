"""
The mixed world: the street grid's blocks given varied land uses.

With them, open space, porous vegetation and water are as common as facades.

Each block draws its land use (buildings with irregular setbacks, gaps and heights; an
open field with hedges and lone trees; a car park with rows of parked cars and a ramp; a
park of porous canopies; an empty plaza; a hill of sloped embankments); a river may run
along the ego's first street, and some intersections are widened by clearing the corners.
Every block carries curb stones along its road edges. Drawn from the seed alone (each
block from its own stream, like the street world), distributions in docs/simulator.md.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .scene import (BLOCK, BUILDING, CANOPY, CURB, CURB_STONE, HEDGE, PARKED_CAR, PARKING_OFFSET,
                    POLE, SIDEWALK, SLOPE, Primitives)

LAND_USES = ("buildings", "field", "car_park", "park", "plaza", "hill", "pond")
LAND_USE_WEIGHTS = np.array([0.34, 0.16, 0.14, 0.14, 0.08, 0.08, 0.06])
P_RIVER = 0.5  # a river along the right of the ego's first street (the block row y in [-BLOCK, 0])
P_WIDE_INTERSECTION = 0.3
CURB_STONE_SIZE = (0.3, 0.15)  # width, height (m)
BANK = SIDEWALK + 0.5  # ground between the road edge and the water: the sidewalk and a verge (m)


@dataclass
class MixedScene:
    static: Primitives
    water: np.ndarray  # (W, 4) x0, y0, x1, y1
    ground_tiles: np.ndarray  # (T, 4) x0, y0, x1, y1
    land_use: dict  # block -> land use name
    wide_intersections: list  # grid nodes whose corners were cleared
    traffic_density: float  # multiplier of the street world's traffic counts
    parking_occupancy: float  # share of the street parking lanes taken


class _Builder:
    """Accumulates primitives in the Primitives layout."""

    def __init__(self):
        self.boxes, self.bcls, self.cyls, self.ccls, self.slopes, self.scls = [], [], [], [], [], []

    def box(self, cx, cy, z0, length, width, height, yaw, cls):
        self.boxes.append([cx, cy, z0 + height / 2, length, width, height, yaw])
        self.bcls.append(cls)

    def tree(self, rng, x, y, max_radius=4.0):
        """
        Add a trunk and a porous canopy.

        The crown starts above 2.2 m, over every agent's head.
        """
        h = float(rng.uniform(2.2, 3.5))
        self.cyls.append([x, y, 0.0, h, float(rng.uniform(0.12, 0.3))])
        self.ccls.append(POLE)
        self.cyls.append([x, y, h, h + float(rng.uniform(2.5, 7.0)),
                          float(rng.uniform(1.5, max_radius))])
        self.ccls.append(CANOPY)

    def hedge(self, rng, a, b):
        """Add a porous hedge from a to b (xy), with a gap somewhere along it."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        length = float(np.linalg.norm(b - a))
        u = rng.uniform(0.2, 0.8)
        gap = float(rng.uniform(2.0, 6.0))
        yaw = float(np.arctan2(*(b - a)[::-1]))
        height, width = float(rng.uniform(0.8, 2.2)), float(rng.uniform(0.7, 1.5))
        for lo, hi in ((0.0, u * length - gap / 2), (u * length + gap / 2, length)):
            if hi - lo > 1.0:
                c = a + (b - a) / length * (lo + hi) / 2
                self.box(c[0], c[1], 0.0, hi - lo, width, height, yaw, HEDGE)

    def slope(self, cx, cy, length, width, rise, yaw):
        """
        Add a wedge-like slope.

        The slope is a thin box tilted so its top rises by `rise` over `length`, sunk into
        the ground at the low end.
        """
        pitch = -float(np.arctan2(rise, length))  # negative pitch lifts the +x end
        thick = 1.0
        run = float(np.hypot(length, rise))
        # Centre so that the top face's low edge touches z = 0 at the -x end.
        cz = rise / 2 - thick / 2 * np.cos(pitch)
        self.slopes.append([cx, cy, cz, run, width, thick, yaw, pitch])
        self.scls.append(SLOPE)

    def primitives(self, first_id: int) -> Primitives:
        boxes = np.array(self.boxes, np.float64).reshape(-1, 7)
        cyls = np.array(self.cyls, np.float64).reshape(-1, 5)
        slopes = np.array(self.slopes, np.float64).reshape(-1, 8)
        nb, nc = len(boxes), len(cyls)
        return Primitives(boxes, np.array(self.bcls, np.int64), first_id + np.arange(nb),
                          cyls, np.array(self.ccls, np.int64), first_id + nb + np.arange(nc),
                          slopes, np.array(self.scls, np.int64),
                          first_id + nb + nc + np.arange(len(slopes)))


def mixed_scene(seed: int, blocks: list[tuple[int, int]],
                nodes: list[tuple[int, int]]) -> MixedScene:
    """
    Build the static primitives, water and ground tiles of the given blocks.

    nodes are the ego's intersections.
    """
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x313D]))
    river = rng.random() < P_RIVER
    traffic_density = float(np.exp(rng.uniform(np.log(0.15), np.log(2.0))))
    parking_occupancy = float(rng.uniform(0.0, 0.8))
    wide = {n for n in sorted(set(nodes)) if rng.random() < P_WIDE_INTERSECTION}
    b = _Builder()
    land_use, water, tiles = {}, [], []
    inner = CURB + SIDEWALK
    for bi, bj in blocks:
        brng = np.random.default_rng(
            np.random.SeedSequence([seed, 0x313E, bi + 10000, bj + 10000]))
        use = ("pond" if river and bj == -1
               else LAND_USES[int(brng.choice(len(LAND_USES), p=LAND_USE_WEIGHTS))])
        land_use[(bi, bj)] = use
        x0, y0 = bi * BLOCK, bj * BLOCK
        if use == "pond":  # water up to a bank along the road: no facade, no return
            w = (x0 + CURB + BANK, y0 + CURB + BANK,
                 x0 + BLOCK - CURB - BANK, y0 + BLOCK - CURB - BANK)
            water.append(w)
            tiles.extend([(x0, y0, x0 + BLOCK, w[1]), (x0, w[3], x0 + BLOCK, y0 + BLOCK),
                          (x0, w[1], w[0], w[3]), (w[2], w[1], x0 + BLOCK, w[3])])
        else:
            tiles.append((x0, y0, x0 + BLOCK, y0 + BLOCK))
            _fill_block(b, brng, use, x0, y0, inner)
        _curbs_and_parking(b, brng, x0, y0, parking_occupancy)
    # Bare ground two blocks beyond the furnished ones, so that far ground returns of the
    # longest-range sensors (245 m) still lie in a ground tile.
    bi, bj = np.array(blocks).T
    for i in range(bi.min() - 2, bi.max() + 3):
        for j in range(bj.min() - 2, bj.max() + 3):
            if (i, j) not in land_use:
                tiles.append((i * BLOCK, j * BLOCK, (i + 1) * BLOCK, (j + 1) * BLOCK))
    static = b.primitives(0)
    static = _clear_corners(static, wide)
    return MixedScene(static, np.array(water, np.float64).reshape(-1, 4),
                      np.array(tiles, np.float64).reshape(-1, 4), land_use, sorted(wide),
                      traffic_density, parking_occupancy)


def _fill_block(b: _Builder, rng: np.random.Generator, use: str, x0: float, y0: float,
                inner: float) -> None:
    lo = np.array([x0 + inner, y0 + inner])
    hi = np.array([x0 + BLOCK - inner, y0 + BLOCK - inner])
    size = hi - lo
    if use == "buildings":
        _irregular_buildings(b, rng, lo, hi)
    elif use == "field":
        for _ in range(int(rng.integers(0, 3))):  # hedges along field edges
            if rng.random() < 0.5:
                y = float(rng.uniform(lo[1], hi[1]))
                b.hedge(rng, (lo[0], y), (hi[0], y))
            else:
                x = float(rng.uniform(lo[0], hi[0]))
                b.hedge(rng, (x, lo[1]), (x, hi[1]))
        for _ in range(int(rng.integers(0, 4))):  # lone trees
            b.tree(rng, *(lo + 4 + rng.random(2) * (size - 8)))
    elif use == "car_park":
        occupancy = float(rng.uniform(0.3, 0.95))
        along_x = rng.random() < 0.5
        yaw = 0.0 if along_x else np.pi / 2
        # With p 0.5 a ramp up to a deck along the block's low edge; no spaces under it.
        ramp = rng.random() < 0.5
        ramp_lo, ramp_hi = np.array([hi[0] - 20.0, lo[1]]), np.array([hi[0], lo[1] + 8.0])
        if ramp:
            b.slope(hi[0] - 10.0, lo[1] + 4.0, 16.0, 4.0, float(rng.uniform(1.0, 2.5)),
                    float(rng.choice([0, np.pi])))
        n_rows = int(size[1 if along_x else 0] // 7.0)
        for r in range(n_rows):
            row = (lo if along_x else lo[::-1])[1] + 3.0 + 7.0 * r
            u = (lo if along_x else lo[::-1])[0] + 1.5
            end = (hi if along_x else hi[::-1])[0] - 1.5
            while u < end - 2.5:
                p = np.array((u + 1.25, row) if along_x else (row, u + 1.25))
                under_ramp = ramp and np.all((p >= ramp_lo) & (p <= ramp_hi))
                if rng.random() < occupancy and not under_ramp:
                    # Nose-in spaces: the car's long axis across the row.
                    length, width, height = (rng.uniform(3.9, 5.0), rng.uniform(1.7, 2.0),
                                             rng.uniform(1.4, 1.9))
                    b.box(p[0], p[1], 0.0, length, width, height,
                          yaw + np.pi / 2 + rng.normal(0, 0.04), PARKED_CAR)
                u += 2.6
    elif use == "park":
        for _ in range(int(rng.integers(6, 18))):
            b.tree(rng, *(lo + 3 + rng.random(2) * (size - 6)))
        for _ in range(int(rng.integers(1, 4))):
            a = lo + rng.random(2) * size
            b.hedge(rng, a, np.clip(a + rng.normal(0, 12, 2), lo, hi))
    elif use == "plaza":
        for _ in range(int(rng.integers(0, 5))):
            p = lo + rng.random(2) * size
            b.cyls.append([p[0], p[1], 0.0, float(rng.uniform(3, 8)),
                           float(rng.uniform(0.1, 0.2))])
            b.ccls.append(POLE)
    elif use == "hill":  # embankments: sloped faces rising away from the road
        for _ in range(int(rng.integers(1, 4))):
            c = lo + 8 + rng.random(2) * (size - 16)
            b.slope(c[0], c[1], float(rng.uniform(8, 20)), float(rng.uniform(6, 20)),
                    float(rng.uniform(0.8, 4.0)), float(rng.uniform(-np.pi, np.pi)))
        if rng.random() < 0.5:
            b.tree(rng, *(lo + 4 + rng.random(2) * (size - 8)))


def _irregular_buildings(b: _Builder, rng: np.random.Generator, lo: np.ndarray,
                         hi: np.ndarray) -> None:
    """
    Add buildings along the four sides of a block; the courtyard stays open.

    The buildings have gaps, setbacks of 0-12 m, heights of 3-40 m and a slight misalignment.
    """
    sides = [(lo, (1, 0), (0, -1)), (hi, (-1, 0), (0, 1)), ((lo[0], hi[1]), (0, -1), (-1, 0)),
             ((hi[0], lo[1]), (0, 1), (1, 0))]
    side_len = float(hi[0] - lo[0])
    p_gap = float(rng.uniform(0.1, 0.5))
    for corner, along, out in sides:
        along, out = np.array(along, float), np.array(out, float)
        corner = np.asarray(corner, float)
        u = float(rng.uniform(0, 6))
        while u < side_len - 4:
            width = float(min(rng.uniform(6, 30), side_len - u))
            if rng.random() < p_gap:
                u += width * rng.uniform(0.3, 1.0)
                continue
            depth = float(rng.uniform(6, 20))
            height = float(np.clip(rng.lognormal(np.log(10.0), 0.6), 3.0, 40.0))
            setback = (float(rng.exponential(3.0)) if rng.random() < 0.7
                       else float(rng.uniform(4, 12)))
            setback = min(setback, 12.0)
            centre = corner + along * (u + width / 2) - out * (setback + depth / 2)
            yaw = float(np.arctan2(along[1], along[0]) + rng.normal(0, np.radians(3)))
            b.box(centre[0], centre[1], 0.0, width, depth, height, yaw, BUILDING)
            u += width + float(rng.uniform(0, 4))
        u = float(rng.uniform(2, 12))
        while u < side_len:  # street trees with porous crowns
            p = corner + along * u + out * (SIDEWALK - 1.0)
            b.tree(rng, p[0], p[1], max_radius=2.5)  # clear of the driving lane
            u += float(rng.uniform(10, 30))


def _curbs_and_parking(b: _Builder, rng: np.random.Generator, x0: float, y0: float,
                       occupancy: float) -> None:
    """
    Add curb stones and parked cars to a block.

    The curb stones run along its four road edges (with driveway gaps); the parked cars stand
    in its parking lanes.
    """
    width, height = CURB_STONE_SIZE
    edge = CURB + width / 2
    span = BLOCK - 2 * CURB
    for axis in (0, 1):
        for side in (0, 1):
            # The road edge of this side: constant coordinate c along the other axis.
            c = (x0, y0)[1 - axis] + (edge if side == 0 else BLOCK - edge)
            start = (x0, y0)[axis] + CURB
            cuts = np.sort(rng.uniform(0, span, int(rng.integers(0, 3))))
            # Stone pieces between the 4 m driveway cuts: (start, end) along the edge.
            bounds = np.repeat(cuts, 2) + np.tile([-2.0, 2.0], len(cuts))
            pieces = np.concatenate([[0.0], bounds, [span]]).reshape(-1, 2)
            for a, e in pieces:
                if e - a > 0.5:
                    m = start + (a + e) / 2
                    cx, cy = (m, c) if axis == 0 else (c, m)
                    b.box(cx, cy, 0.0, e - a if axis == 0 else width,
                          width if axis == 0 else e - a, height, 0.0, CURB_STONE)
            # Parked cars in the lane just inside the curb.
            lane = (x0, y0)[1 - axis] + (PARKING_OFFSET if side == 0 else BLOCK - PARKING_OFFSET)
            u = float(rng.uniform(0, 6))
            while u < span - 5:
                if rng.random() < occupancy:
                    length = float(rng.uniform(3.9, 5.0))
                    m = start + u + length / 2
                    cx, cy = (m, lane) if axis == 0 else (lane, m)
                    b.box(cx, cy, 0.0, length, float(rng.uniform(1.7, 2.0)),
                          float(rng.uniform(1.4, 1.9)),
                          (0.0 if axis == 0 else np.pi / 2) + rng.normal(0, 0.03), PARKED_CAR)
                    u += length + float(rng.uniform(0.8, 2.5))
                else:
                    u += float(rng.uniform(3, 8))


WIDE_INTERSECTION_RADIUS = 20.0  # metres from the crossing's centre kept clear


def _clear_corners(static: Primitives, wide: set) -> Primitives:
    """Remove buildings, hedges, trees, poles and slopes near a widened intersection's centre."""
    if not wide:
        return static
    centres = np.array(sorted(wide), np.float64) * BLOCK
    radius = WIDE_INTERSECTION_RADIUS

    def far(xy, cls, keep_cls=(PARKED_CAR, CURB_STONE)):
        d = (np.min(np.linalg.norm(xy[:, None, :] - centres[None], axis=2), axis=1) if len(xy)
             else np.zeros(0))
        return (d > radius) | np.isin(cls, keep_cls)

    kb = far(static.boxes[:, :2], static.box_class)
    kc = far(static.cylinders[:, :2], static.cyl_class)
    ks = far(static.slopes[:, :2], static.slope_class)
    return Primitives(static.boxes[kb], static.box_class[kb], static.box_id[kb],
                      static.cylinders[kc], static.cyl_class[kc], static.cyl_id[kc],
                      static.slopes[ks], static.slope_class[ks], static.slope_id[ks])
