"""
The mixed world and the rig mixture, with ground truth that still explains every return.

Open space, porous vegetation, water, slopes, curbs, varied mounts and sensors, with
ground truth that still explains every return.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from occ_forecast_ros.io.bags import BagReader
from occ_forecast_ros.cli import main
from occ_forecast_ros.config import GridConfig
from occ_forecast_ros.evaluation.groundtruth import GroundTruth, occupancy_grid, solids_from_markers
from occ_forecast_ros.sensors import get_sensor
from occ_forecast_ros.sim.lidar import GROUND_TRUTH_MARGIN
from occ_forecast_ros.sim.markers import primitives_to_markers
from occ_forecast_ros.sim.mixed_world import LAND_USES, WIDE_INTERSECTION_RADIUS, mixed_scene
from occ_forecast_ros.sim.raycast import NO_HIT, cast_rays
from occ_forecast_ros.sim.rig import LidarMount, draw_rig, mixture_sensor_names
from occ_forecast_ros.sim.simulate import simulate
from occ_forecast_ros.sim.world import (BUILDING, CANOPY, CURB_STONE, EXTINCTION, GROUND, HEDGE,
                                        PARKED_CAR, SLOPE, Primitives, World, ground_relief,
                                        MAX_RELIEF_M)

GRIDS = {0.2: GridConfig((-25.0, 25.0), (-25.0, 25.0), (-3.2, 3.2), 0.2),
         0.4: GridConfig((-40.0, 40.0), (-40.0, 40.0), (-4.0, 4.0), 0.4)}


def voxel_hits(points: np.ndarray, occ: np.ndarray, grid: GridConfig) -> tuple[np.ndarray, int]:
    """Occupancy at every point inside the grid, and how many points were inside."""
    idx, inside = grid.index_of(points)
    idx = idx[inside]
    return occ[idx[:, 2], idx[:, 1], idx[:, 0]], int(inside.sum())


def empty_prims(**kw) -> Primitives:
    base = dict(boxes=np.zeros((0, 7)), box_class=np.zeros(0, np.int64),
                box_id=np.zeros(0, np.int64), cylinders=np.zeros((0, 5)),
                cyl_class=np.zeros(0, np.int64), cyl_id=np.zeros(0, np.int64))
    base.update(kw)
    return Primitives(**base)


def horizontal_fan(n: int, origin=(0.0, 0.0, 3.0),
                   elevation: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    az = np.linspace(-np.pi, np.pi, n, endpoint=False)
    dirs = np.stack([np.cos(az) * np.cos(elevation), np.sin(az) * np.cos(elevation),
                     np.full(n, np.sin(elevation))], axis=1)
    return np.tile(origin, (n, 1)), dirs


def test_canopy_lets_through_the_share_its_extinction_predicts():
    radius = 3.0
    canopy = empty_prims(cylinders=np.array([[10.0, 0.0, 1.0, 6.0, radius]]),
                         cyl_class=np.array([CANOPY]), cyl_id=np.array([7]))
    n = 20000
    origins = np.tile([0.0, 0.0, 3.0], (n, 1))
    dirs = np.tile([1.0, 0.0, 0.0], (n, 1))  # every ray through the centre: a 6 m chord
    keys = np.random.default_rng(0).integers(0, 2 ** 63, n, dtype=np.uint64)
    dist, cls, _ = cast_rays(origins, dirs, canopy, 100.0, ray_keys=keys)
    passed = np.mean(cls == NO_HIT)
    expected = np.exp(-EXTINCTION[CANOPY] * 2 * radius)
    assert abs(passed - expected) < 0.01, (passed, expected)
    stopped = dist[cls == CANOPY]
    assert stopped.min() >= 10.0 - radius and stopped.max() <= 10.0 + radius
    # Stopping depths are exponential from the entry, truncated at the chord: the median
    # solves (1 - exp(-mu x)) / (1 - exp(-mu L)) = 1/2.
    mu = EXTINCTION[CANOPY]
    median = -np.log(1 - 0.5 * (1 - expected)) / mu
    np.testing.assert_allclose(np.median(stopped - (10.0 - radius)), median, rtol=0.05)
    # Same keys, same depths; other keys, other depths.
    again, _, _ = cast_rays(origins, dirs, canopy, 100.0, ray_keys=keys)
    np.testing.assert_array_equal(dist, again)
    other, _, _ = cast_rays(origins, dirs, canopy, 100.0, ray_keys=keys + np.uint64(1))
    assert not np.array_equal(dist, other)


def test_water_gives_no_return_and_the_bank_does():
    n = 3600
    # Ground at 3 / tan(10 deg) = 17 m.
    origins, dirs = horizontal_fan(n, elevation=np.radians(-10.0))
    water = np.array([[0.0, -50.0, 50.0, 50.0]])  # everything ahead (x > 0) is water
    dist, cls, _ = cast_rays(origins, dirs, empty_prims(), 100.0, water=water)
    ahead = dirs[:, 0] > 0.01
    behind = dirs[:, 0] < -0.01
    assert np.all(cls[ahead] == NO_HIT)
    assert np.all(cls[behind] == GROUND)
    np.testing.assert_allclose(dist[behind], 3.0 / np.sin(np.radians(10.0)), rtol=1e-9)


def relief_height(relief: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Return the relief's height at xy (N, 2), summed by hand as ground_relief defines it."""
    phase = xy @ relief[:, :2].T + relief[:, 2]
    return np.sin(phase) @ relief[:, 3]


def test_ground_relief_returns_lie_on_its_surface_and_none_is_the_plane():
    relief = ground_relief(7, 0.05)
    assert relief.shape == (4, 4)
    # Drawn from its own stream: the rest of the drive is that of the plane.
    plane = World.generate(7, 2.0, 10.0)
    waved = World.generate(7, 2.0, 10.0, ground_relief_m=0.05)
    np.testing.assert_array_equal(plane.ego_xy, waved.ego_xy)
    np.testing.assert_array_equal(plane.static.boxes, waved.static.boxes)
    np.testing.assert_array_equal(waved.relief, relief)
    assert len(plane.relief) == 0
    sample = relief_height(relief, np.random.default_rng(0).uniform(-500, 500, (20000, 2)))
    assert 0.04 < sample.std() < 0.06  # the standard deviation asked for
    # Steep and grazing rays alike (2 to 60 deg down, 2 m up: 2-57 m away) end on it.
    for elevation in (-60.0, -10.0, -4.0, -2.0):
        origins, dirs = horizontal_fan(720, origin=(3.0, -4.0, 2.0),
                                       elevation=np.radians(elevation))
        dist, cls, cosi = cast_rays(origins, dirs, empty_prims(), 100.0, relief=relief)
        assert np.all(cls == GROUND)
        hits = origins + dist[:, None] * dirs
        np.testing.assert_allclose(hits[:, 2], relief_height(relief, hits[:, :2]), atol=1e-5)
        flat, _, flat_cos = cast_rays(origins, dirs, empty_prims(), 100.0)
        np.testing.assert_allclose(flat, 2.0 / np.sin(np.radians(-elevation)), rtol=1e-12)
        # The relief's slopes tilt the incidence a little, the plane's is the elevation's.
        np.testing.assert_allclose(flat_cos, np.sin(np.radians(-elevation)), rtol=1e-12)
        assert np.abs(cosi - flat_cos).max() < 0.05
    # The first crossing, not a later one, on the steepest relief allowed: against a march
    # of 1 cm steps along grazing rays (0.8-3 deg down from 1.85 m: 35-130 m away).
    for seed in range(5):
        steep = ground_relief(seed, MAX_RELIEF_M)
        fan_o, fan_d = horizontal_fan(360, origin=(0.0, 0.0, 1.85),
                                      elevation=np.radians(-0.8 - 2.2 * (seed / 4)))
        got, cls, _ = cast_rays(fan_o, fan_d, empty_prims(), 150.0, relief=steep)
        t = np.arange(0.0, 150.0, 0.01)
        pts = fan_o[:, None, :] + t[None, :, None] * fan_d[:, None, :]
        below = pts[..., 2] <= relief_height(steep, pts[..., :2].reshape(-1, 2)).reshape(
            pts.shape[:2])
        first = np.where(below.any(axis=1), t[np.argmax(below, axis=1)], np.inf)
        hit = np.isfinite(first)
        assert np.all(cls[hit] == GROUND) and np.all(np.abs(got[hit] - first[hit]) < 0.02)


def test_ground_relief_bad_values_name_the_flag(tmp_path, capsys):
    assert main(["simulate", "--out", str(tmp_path / "x.mcap"), "--ground-relief", "0.8",
                 "--duration", "1", "--quiet"]) == 2
    assert "--ground-relief 0.8 must be in [0, 0.05] m" in capsys.readouterr().err
    with pytest.raises(ValueError, match="ground relief -0.1 m must be in"):
        ground_relief(0, -0.1)


def test_every_return_on_new_primitives_lies_in_their_ground_truth():
    """
    Every return on slopes, canopies, hedges and curbs lies in their ground truth.

    Slopes (tilted boxes), canopies, hedges and curbs hit by a dense sensor, noise-free, lie
    in voxels that the marker ground truth marks occupied.
    """
    b = empty_prims(
        boxes=np.array([[6.0, 3.0, 0.075, 10.0, 0.3, 0.15, 0.3],  # curb
                        [-8.0, 2.0, 0.9, 12.0, 1.0, 1.8, 1.2]]),  # hedge
        box_class=np.array([CURB_STONE, HEDGE]), box_id=np.array([1, 2]),
        cylinders=np.array([[-4.0, -9.0, 2.5, 7.0, 3.0]]), cyl_class=np.array([CANOPY]),
        cyl_id=np.array([3]),
        slopes=np.array([[12.0, -8.0, 0.3, 16.0, 6.0, 1.0, 0.7, -0.15],
                         [-14.0, 10.0, 0.5, 10.0, 8.0, 1.0, -2.0, 0.2]]),
        slope_class=np.array([SLOPE, SLOPE]), slope_id=np.array([4, 5]))
    sensor = get_sensor("os1-128")
    T = LidarMount(height=1.2, yaw_deg=25.0, tilt_deg=8.0).T_base_lidar()
    origins, dirs, _ = sensor.ray_pattern(T)
    keys = np.random.default_rng(1).integers(0, 2 ** 63, len(dirs), dtype=np.uint64)
    dist, cls, _ = cast_rays(origins, dirs, b, 60.0, ray_keys=keys)
    hit = cls != NO_HIT
    for k in (CURB_STONE, HEDGE, CANOPY, SLOPE):
        assert np.sum(cls == k) > 50, f"class {k} is hit"
    points = origins[hit] + dirs[hit] * dist[hit, None]
    solids = solids_from_markers(
        primitives_to_markers(b, 0, GROUND_TRUTH_MARGIN, (-60, -60, 60, 60)))
    for grid in GRIDS.values():
        occ = occupancy_grid(solids, np.eye(4), grid)
        ok, inside = voxel_hits(points, occ, grid)
        assert inside > 0.5 * len(points)
        assert ok.all(), f"{int((~ok).sum())} returns in free voxels at {grid.voxel_size} m"
    # A slope's top rises above the flat ground: some returns on it are well above z = 0.
    assert points[cls[hit] == SLOPE, 2].max() > 1.0


@pytest.fixture(scope="module", params=[0.0, 0.05], ids=["plane", "relief"])
def mixed_bag(tmp_path_factory, request) -> Path:
    out = tmp_path_factory.mktemp("mixed") / "mixed.mcap"
    simulate(out, seed=11, duration_s=3.0, sensor="vlp32c", azimuth_count=900, progress=False,
             world="mixed", mount_height="random", mount_yaw_deg="random",
             mount_tilt_deg="random", ground_relief_m=request.param)
    return out


@pytest.mark.parametrize("voxel", sorted(GRIDS))
def test_every_return_of_a_mixed_drive_lies_in_an_occupied_voxel(mixed_bag, voxel):
    grid = GRIDS[voxel]
    gt = GroundTruth.from_bag(mixed_bag)
    for k, frame in enumerate(BagReader(mixed_bag).frames()):
        if k % 6:
            continue
        occ = gt.occupancy(frame.stamp_ns, frame.T_world_sensor, grid)
        ok, inside = voxel_hits(frame.points.astype(np.float64), occ, grid)
        assert inside > 0.3 * len(frame.points)
        assert ok.all(), f"frame {k}: {int((~ok).sum())} returns in free voxels"


def horizon_escape_and_facade_shares(layout: str, seeds=range(4)) -> tuple[float, float]:
    """
    Return the mean shares of a VLP-32C's rays at or above the horizon that escape or hit a facade.

    Mean share of a VLP-32C's rays at or above the horizon that escape (no return within
    200 m), and that end on a building, over a few frames of a few drives.
    """
    sensor = get_sensor("vlp32c")
    escaped, facade = [], []
    for seed in seeds:
        world = World.generate(seed, 20.0, 10.0, layout=layout)
        for k in range(0, world.n_frames, 50):
            T = world.T_odom_base(k) @ LidarMount().T_base_lidar()
            origins, dirs, _ = sensor.ray_pattern(T)
            keys = np.random.default_rng(k).integers(0, 2 ** 63, len(dirs), dtype=np.uint64)
            _, cls, _ = cast_rays(origins, dirs, world.primitives_at(k).near(T[:2, 3], 201.0),
                                  200.0, water=world.water, ray_keys=keys)
            up = dirs[:, 2] > -0.02
            escaped.append(np.mean(cls[up] == NO_HIT))
            facade.append(np.mean(cls[up] == BUILDING))
    return float(np.mean(escaped)), float(np.mean(facade))


def test_mixed_world_has_open_space_where_the_street_world_has_walls():
    street_escaped, street_facade = horizon_escape_and_facade_shares("street")
    mixed_escaped, mixed_facade = horizon_escape_and_facade_shares("mixed")
    # Measured: street 5 % escaped, 78 % on facades; mixed 38 % and 31 %.
    assert street_escaped < 0.12 and street_facade > 0.6
    assert mixed_escaped > 0.25 and mixed_facade < 0.45


def test_mixed_world_draws_every_kind_of_place_and_traffic():
    uses, densities, kinds, cyclists = [], [], set(), 0
    for seed in range(8):
        world = World.generate(seed, 20.0, 10.0, layout="mixed")
        blocks = sorted({(int(np.floor(x / 64.0)), int(np.floor(y / 64.0)))
                         for x, y in world.ego_xy[::5]})
        scene = mixed_scene(seed, blocks, [])
        uses += list(scene.land_use.values())
        densities.append(world.info["traffic_density"])
        cyclists += world.info["n_cyclists"]
        kinds |= (set(world.static.box_class) | set(world.static.cyl_class)
                  | set(world.static.slope_class))
        if len(world.water):
            # Water is open: no ground tile covers the middle of a pond.
            mid = world.water[:, :2] / 2 + world.water[:, 2:] / 2
            t = world.ground_tiles
            covered = ((t[None, :, 0] <= mid[:, None, 0]) & (mid[:, None, 0] <= t[None, :, 2])
                       & (t[None, :, 1] <= mid[:, None, 1]) & (mid[:, None, 1] <= t[None, :, 3]))
            assert not covered.any()
    assert set(uses) == set(LAND_USES)
    assert np.mean([u != "buildings" for u in uses]) > 0.4
    assert {CANOPY, HEDGE, CURB_STONE, SLOPE} <= kinds
    assert cyclists > 0
    assert min(densities) < 0.5 and max(densities) > 1.0  # sparse and dense traffic


def test_wide_intersections_are_clear_of_buildings_and_trees():
    nodes = [(i, j) for i in range(-2, 3) for j in range(-2, 3)]
    blocks = [(i, j) for i in range(-3, 3) for j in range(-3, 3)]
    scene = mixed_scene(4, blocks, nodes)
    assert 3 <= len(scene.wide_intersections) <= 15  # p = 0.3 of 25
    centres = np.array(scene.wide_intersections, float) * 64.0
    xy = np.concatenate([scene.static.boxes[:, :2], scene.static.cylinders[:, :2]])
    cls = np.concatenate([scene.static.box_class, scene.static.cyl_class])
    d_wide = np.min(np.linalg.norm(xy[:, None] - centres[None], axis=2), axis=1)
    near = d_wide <= WIDE_INTERSECTION_RADIUS
    assert near.any()  # curbs and parked cars stay at the crossing
    assert set(cls[near]) <= {CURB_STONE, PARKED_CAR}
    # Narrow crossings keep their corner buildings somewhere.
    narrow = np.array([n for n in nodes if n not in scene.wide_intersections], float) * 64.0
    d_narrow = np.min(np.linalg.norm(xy[:, None] - narrow[None], axis=2), axis=1)
    assert np.any((d_narrow <= WIDE_INTERSECTION_RADIUS) & ~np.isin(cls, [CURB_STONE, PARKED_CAR]))


def test_mount_yaw_tilt_and_height_go_on_tf_static(tmp_path):
    out = tmp_path / "mount.mcap"
    assert main(["simulate", "--out", str(out), "--duration", "1", "--sensor", "vlp16",
                 "--azimuth-count", "300", "--quiet", "--world", "mixed", "--mount-height", "0.7",
                 "--mount-yaw-deg", "90", "--mount-tilt-deg", "10"]) == 0
    T = BagReader(out).T_base_lidar
    np.testing.assert_allclose(T[:3, 3], [1.0, 0.0, 0.7], atol=1e-9)
    # Yaw 90 deg, then 10 deg nose down: the LiDAR's x axis points left and down.
    np.testing.assert_allclose(T[:3, 0], [0.0, np.cos(np.radians(10)), -np.sin(np.radians(10))],
                               atol=1e-9)
    np.testing.assert_allclose(T[:3, 1], [-1.0, 0.0, 0.0], atol=1e-9)
    # The ground under a level-mounted 0.7 m sensor: returns low in the LiDAR frame.
    frames = list(BagReader(out).frames())
    z_world = np.concatenate([(f.T_world_sensor[:3, :3] @ f.points.T.astype(np.float64)).T[:, 2]
                              + f.T_world_sensor[2, 3] for f in frames])
    assert np.percentile(z_world, 5) > -0.1  # nothing below the ground (water is open space)


def test_mount_option_refuses_words_other_than_random(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["simulate", "--out", str(tmp_path / "bad"), "--mount-yaw-deg", "left", "--quiet"])
    assert exit_info.value.code == 2
    assert "'left' is neither a number nor 'random'" in capsys.readouterr().err


def test_random_rig_draws_named_models_heights_and_angles():
    names = mixture_sensor_names()
    assert {get_sensor(n).n_beams for n in names} >= {16, 32, 64, 128}
    rigs = [draw_rig(seed, "random", "random", "random", "random") for seed in range(200)]
    beams = {m.n_beams for m, _ in rigs}
    assert beams >= {16, 32, 40, 64, 128}
    assert {m.name for m, _ in rigs} == set(names)
    heights = np.array([mt.height for _, mt in rigs])
    yaws = np.array([mt.yaw_deg for _, mt in rigs])
    tilts = np.array([mt.tilt_deg for _, mt in rigs])
    assert 0.5 <= heights.min() < 0.7 and 2.3 < heights.max() <= 2.5
    assert yaws.min() < -150 and yaws.max() > 150
    assert -15 <= tilts.min() < -12 and 12 < tilts.max() <= 15
    # A fixed entry stays fixed, and does not change the other draws.
    model, mount = draw_rig(3, "random", 1.0, "random", 0.0)
    ref_model, ref_mount = draw_rig(3, "random", "random", "random", "random")
    assert model.name == ref_model.name and mount.yaw_deg == ref_mount.yaw_deg
    assert mount.height == 1.0 and mount.tilt_deg == 0.0


def test_random_sensor_on_the_command_line_writes_its_rings(tmp_path):
    seed = next(s for s in range(50) if draw_rig(s, "random", 1.85, 0.0, 0.0)[0].n_beams != 32)
    model = draw_rig(seed, "random", 1.85, 0.0, 0.0)[0]
    out = tmp_path / "rings.mcap"
    assert main(["simulate", "--out", str(out), "--duration", "0.5", "--sensor", "random",
                 "--seed", str(seed), "--azimuth-count", "200", "--quiet", "--world", "mixed"]) == 0
    frames = BagReader(out, extra_fields=("ring",)).frames()
    rings = np.concatenate([f.fields["ring"] for f in frames])
    assert rings.max() + 1 == model.n_beams


def test_mixed_same_seed_same_bytes_other_seed_other_bytes(tmp_path):
    args = ["--duration", "1", "--sensor", "random", "--azimuth-count", "300", "--quiet",
            "--world", "mixed", "--mount-height", "random", "--mount-yaw-deg", "random",
            "--mount-tilt-deg", "random"]
    paths = []
    for name, seed in (("a", 5), ("b", 5), ("c", 6)):
        (tmp_path / name).mkdir()
        paths.append(tmp_path / name / "sim.mcap")
        assert main(["simulate", "--out", str(paths[-1]), "--seed", str(seed), *args]) == 0
    assert paths[0].read_bytes() == paths[1].read_bytes()
    assert paths[0].read_bytes() != paths[2].read_bytes()


def test_mixed_world_simulation_is_fast(tmp_path):
    summary = simulate(tmp_path / "fast.mcap", seed=2, duration_s=2.0, sensor="vlp32c",
                       progress=False, world="mixed")
    assert summary["frames"] == 20
    assert summary["seconds_per_frame"] < 1.0  # a 40 s drive at 10 Hz in well under 7 minutes


def test_far_ground_returns_of_a_long_range_sensor_lie_in_ground_tiles():
    """
    Far ground returns of a long-range sensor lie on the mixed world's ground tiles.

    The mixed world's ground is tiles, not a slab: a VLS-128 (245 m) tilted nose up at
    2.5 m meets the ground far out, and every such point is on a tile (water excepted).
    """
    world = World.generate(1, 20.0, 10.0, layout="mixed")
    sensor = get_sensor("vls128")
    far = 0
    for k in (0, world.n_frames - 1):
        T = world.T_odom_base(k) @ LidarMount(2.5, 0.0, -5.0).T_base_lidar()
        origins, dirs, _ = sensor.ray_pattern(T)
        keys = np.random.default_rng(k).integers(0, 2 ** 63, len(dirs), dtype=np.uint64)
        dist, cls, _ = cast_rays(origins, dirs, world.primitives_at(k).near(T[:2, 3], 246.0), 245.0,
                                 water=world.water, ray_keys=keys)
        ground = cls == GROUND
        p = origins[ground] + dirs[ground] * dist[ground, None]
        t = world.ground_tiles
        on_tile = ((t[None, :, 0] <= p[:, None, 0]) & (p[:, None, 0] <= t[None, :, 2])
                   & (t[None, :, 1] <= p[:, None, 1])
                   & (p[:, None, 1] <= t[None, :, 3])).any(axis=1)
        assert on_tile.all(), f"frame {k}: {int((~on_tile).sum())} ground returns off the tiles"
        far += int(np.sum(dist[ground] > 150.0))
    assert far > 100
