"""Ground-truth occupancy: exact voxel/primitive overlap, and agreement with the simulated scans."""
from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from occ_forecast_ros.io.bags import BagReader, BagWriter
from occ_forecast_ros.config import GridConfig, preset
from occ_forecast_ros.evaluation.groundtruth import (CUBE, CYLINDER, GroundTruth, GroundTruthError,
                                                     GroundTruthMissing, Solid, occupancy_grid)
from occ_forecast_ros.core.samples import SampleBuilder
from occ_forecast_ros.sim.simulate import simulate

REPO = Path(__file__).resolve().parents[1]
GRIDS = {
    0.2: GridConfig((-25.0, 25.0), (-25.0, 25.0), (-3.2, 3.2), 0.2),
    0.4: GridConfig((-40.0, 40.0), (-40.0, 40.0), (-2.4, 2.4), 0.4),  # in the LiDAR frame
}


@pytest.fixture(scope="module")
def sim_bag(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("gt") / "sim.mcap"
    simulate(out, seed=5, duration_s=3.0, sensor="vlp32c", azimuth_count=900, progress=False)
    return out


def voxel_of(points: np.ndarray, grid: GridConfig) -> tuple[np.ndarray, np.ndarray]:
    """Voxel indices (x, y, z) of the points inside the grid, and which those are."""
    idx, inside = grid.index_of(points)
    return idx[inside], inside


@pytest.mark.parametrize("voxel", sorted(GRIDS))
def test_every_return_lies_in_an_occupied_voxel(sim_bag, voxel):
    grid = GRIDS[voxel]
    gt = GroundTruth.from_bag(sim_bag)
    checked = 0
    for k, frame in enumerate(BagReader(sim_bag).frames()):
        if k % 6:
            continue
        occ = gt.occupancy(frame.stamp_ns, frame.T_world_sensor, grid)
        idx, inside = voxel_of(frame.points.astype(np.float64), grid)
        assert inside.sum() > 0.5 * len(frame.points)
        hit = occ[idx[:, 2], idx[:, 1], idx[:, 0]]
        assert hit.all(), f"frame {k}: {int((~hit).sum())} returns in free voxels"
        # Not everything is occupied: the street in front of the sensor is free.
        assert 0.02 < occ.mean() < 0.6
        checked += 1
    assert checked == 5


def test_other_frames_do_not_explain_a_scan(sim_bag):
    """
    Moving objects matter.

    The ground truth of a later frame misses some of this frame's returns.
    """
    grid = GRIDS[0.2]
    gt = GroundTruth.from_bag(sim_bag)
    frames = list(BagReader(sim_bag).frames())
    first, last = frames[0], frames[-1]
    occ_late = gt.occupancy(last.stamp_ns, first.T_world_sensor, grid)
    idx, _ = voxel_of(first.points.astype(np.float64), grid)
    assert not occ_late[idx[:, 2], idx[:, 1], idx[:, 0]].all()


def test_bundled_bags_have_ground_truth_that_explains_their_scans():
    bag = REPO / "bags" / "sim_heldout.mcap"
    gt = GroundTruth.from_bag(bag)
    grid = GRIDS[0.4]
    for frame in itertools.islice(BagReader(bag).frames(), 0, 30, 10):
        occ = gt.occupancy(frame.stamp_ns, frame.T_world_sensor, grid)
        idx, _ = voxel_of(frame.points.astype(np.float64), grid)
        assert occ[idx[:, 2], idx[:, 1], idx[:, 0]].all()


def test_future_occupancy_of_a_sample_explains_its_future_returns(sim_bag):
    config = preset("cpu-1s")
    gt = GroundTruth.from_bag(sim_bag)
    sample = next(iter(SampleBuilder(config).build(BagReader(sim_bag).frames())))
    occ = gt.future_occupancy(sample, config.grid)
    assert occ.shape == (config.horizon.n_output,) + config.grid.shape_zyx and occ.dtype == bool
    idx, inside = voxel_of(sample.output_points[:, :3].astype(np.float64), config.grid)
    t = sample.output_points[inside, 3].astype(np.int64)
    assert occ[t, idx[:, 2], idx[:, 1], idx[:, 0]].all()


def brute_force(solid: Solid, T_world_ref: np.ndarray, grid: GridConfig, n: int = 9) -> np.ndarray:
    """Occupancy by dense sampling inside every voxel (a subset of the exact overlap)."""
    nz, ny, nx = grid.shape_zyx
    f = (np.arange(n) + 0.5) / n
    sub = np.stack(np.meshgrid(f, f, f, indexing="ij"), -1).reshape(-1, 3)
    iz, iy, ix = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    corner = np.stack([ix, iy, iz], -1).reshape(-1, 1, 3) * grid.voxel_size + np.asarray(grid.lower)
    pts = (corner + sub[None] * grid.voxel_size).reshape(-1, 3)
    T = np.linalg.inv(solid.T_world_solid) @ T_world_ref
    local = pts @ T[:3, :3].T + T[:3, 3]
    h = solid.size / 2
    if solid.kind == CUBE:
        inside = np.all(np.abs(local) <= h, axis=1)
    else:
        inside = (np.hypot(local[:, 0], local[:, 1]) <= h[0]) & (np.abs(local[:, 2]) <= h[2])
    return inside.reshape(nz * ny * nx, -1).any(axis=1).reshape(nz, ny, nx)


def pose(yaw=0.0, t=(0.0, 0.0, 0.0), roll=0.0) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    c, s = np.cos(roll), np.sin(roll)
    Rx = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    T = np.eye(4)
    T[:3, :3] = Rz @ Rx
    T[:3, 3] = t
    return T


SMALL = GridConfig((-2.0, 2.0), (-2.0, 2.0), (-1.0, 1.0), 0.25)


def test_axis_aligned_box_is_exact():
    solid = Solid(CUBE, pose(t=(0.1, -0.3, 0.0)), np.array([1.0, 0.5, 0.5]))
    occ = occupancy_grid([solid], np.eye(4), SMALL)
    # Voxels are half-open [lower, lower + 0.25) like the voxel index floor((x - min) / size):
    # x [-0.4, 0.6] -> 5 voxels from -0.5; y [-0.55, -0.05] -> 3 from -0.75; z [-0.25, 0.25]
    # -> 3 from -0.25 (the top face at 0.25 falls in the voxel above, as a return on it would).
    expected = np.zeros(SMALL.shape_zyx, bool)
    expected[3:6, 5:8, 6:11] = True
    np.testing.assert_array_equal(occ, expected)


@pytest.mark.parametrize("yaw,roll", [(0.4, 0.0), (1.1, 0.0), (0.3, 0.5)])
def test_rotated_boxes_and_cylinders_match_dense_sampling(yaw, roll):
    T_world_ref = pose(yaw=0.2, t=(0.5, -0.2, 0.1), roll=roll)
    for solid in (Solid(CUBE, pose(yaw, (0.6, 0.2, 0.1)), np.array([1.7, 0.6, 0.8])),
                  Solid(CYLINDER, pose(0.0, (-0.5, 0.4, 0.0)), np.array([0.9, 0.9, 1.2]))):
        exact = occupancy_grid([solid], T_world_ref, SMALL)
        sampled = brute_force(solid, T_world_ref, SMALL)
        assert (exact >= sampled).all()  # never misses a voxel that holds part of the solid
        if solid.kind == CUBE or roll == 0.0:
            # Exact: the only extra voxels are those that only touch (sampling cannot see them).
            extra = exact & ~sampled
            assert extra.sum() <= 0.35 * sampled.sum()


def test_errors_name_the_bag_and_the_stamp(sim_bag, tmp_path):
    gt = GroundTruth.from_bag(sim_bag)
    with pytest.raises(GroundTruthError, match="no ground truth within"):
        gt.occupancy(int(gt.stamps_ns[0]) - 10**9, np.eye(4), SMALL)

    plain = tmp_path / "plain.mcap"
    with BagWriter(plain) as bag:
        bag.write_odometry("/odom", 1, np.eye(4))
        bag.write_cloud("/points", 1, "lidar", {"x": np.zeros(1, np.float32),
                                                "y": np.zeros(1, np.float32),
                                                "z": np.zeros(1, np.float32)})
    with pytest.raises(GroundTruthMissing, match="plain.mcap: no /ground_truth/objects topic"):
        GroundTruth.from_bag(plain)
    from occ_forecast_ros.evaluation.groundtruth import ground_truth_of
    assert ground_truth_of(plain) is None  # evaluate then scores without occupancy
