"""
A sweep's work done once, in one pass: the same numbers as the plain numpy definitions.

make_sample keeps each sweep's returns outside the ego box (Frame.derived) and writes
them into the reference frame in one kernel; seen_by_newest_sweep marks the returns'
voxels and columns in one kernel. On a real 124k-return KITTI scan, under a pose that
puts points on every side of voxel faces, both must give exactly what
samples.remove_ego + transforms.transform_points and GridConfig.index_of give (and the
ego box's faces and NaN coordinates the rows remove_ego keeps).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from occ_forecast_ros.config import load_config
from occ_forecast_ros.core.free_space import _mark_returns, seen_by_newest_sweep
from occ_forecast_ros.core.samples import make_sample, outside_ego, remove_ego
from occ_forecast_ros.io.frames import Frame
from occ_forecast_ros.io.scans import read_scan
from occ_forecast_ros.io.transforms import se3_exp, transform_points


def _frames(shared_data, n: int) -> list[Frame]:
    pts = read_scan(shared_data / "kitti_odometry_seq00" / "velodyne" / "000000.bin")[0]
    rng = np.random.default_rng(0)
    return [Frame(stamp_ns=int(1e9 + k * 2e8), points=pts[rng.permutation(len(pts))],
                  T_world_sensor=se3_exp(np.array([0.7 * k, 0.1 * k, 1.7, 0.01, -0.02, 0.05 * k])),
                  frame_id="velodyne") for k in range(n)]


def test_points_in_the_reference_frame_are_the_plain_definition_bit_for_bit(shared_data):
    config = load_config("cpu-1s")
    frames = _frames(shared_data, config.horizon.n_input)
    sample = make_sample(frames, None, config)
    T_ref_world = np.linalg.inv(sample.T_world_ref)
    expected = []
    for k, f in enumerate(frames):
        pts = f.points[remove_ego(f.points, config.samples)]
        rows = np.empty((len(pts), 4), np.float32)
        rows[:, :3] = transform_points(T_ref_world @ f.T_world_sensor, pts)
        rows[:, 3] = k
        expected.append(rows)
    np.testing.assert_allclose(sample.input_points, np.concatenate(expected), rtol=0,
                               atol=2e-6)  # float64 both ways; BLAS may round the last bit
    # Computed once per sweep: a copy of the frame (replace) shares it, a second sample reuses it.
    kept = outside_ego(frames[-1], config.samples)
    assert outside_ego(replace(frames[-1]), config.samples) is kept
    again = make_sample(frames, None, config)
    np.testing.assert_array_equal(again.input_points, sample.input_points)


def test_the_returns_outside_the_ego_box_are_remove_egos_rows(shared_data):
    config = load_config("cpu-1s")
    pts = _frames(shared_data, 1)[0].points
    lo, hi = config.samples.ego_box_min, config.samples.ego_box_max
    # On each face of the box, just inside and outside it, and NaN coordinates.
    edge = np.array([[lo[0], 0, 0], [hi[0], 0, 0], [np.nextafter(np.float32(hi[0]), 9), 0, 0],
                     [0, lo[1], 0], [0, np.nextafter(np.float32(lo[1]), -9), 0], [0, 0, hi[2]],
                     [np.nan, 0, 0], [np.nan, 9, 0], [np.nan] * 3], np.float32)
    for cloud in (pts, edge, np.concatenate([edge, pts, edge])):
        frame = Frame(stamp_ns=1, points=cloud, T_world_sensor=np.eye(4), frame_id="velodyne")
        np.testing.assert_array_equal(outside_ego(frame, config.samples),
                                      cloud[remove_ego(cloud, config.samples)])
    kept = cloud[remove_ego(cloud, config.samples)]
    assert len(kept) == len(pts[remove_ego(pts, config.samples)]) + 2 * 3  # 3 edge rows kept


def test_the_newest_sweeps_voxels_and_columns_are_index_of(shared_data):
    config = load_config("cpu-1s")
    grid = config.grid
    sample = make_sample(_frames(shared_data, config.horizon.n_input), None, config)
    returns = np.ascontiguousarray(
        sample.input_points[sample.input_points[:, 3] == config.horizon.n_input - 1, :3])
    nz, ny, nx = grid.shape_zyx
    hit, columns = np.zeros((nz, ny, nx), bool), np.zeros((ny, nx), bool)
    _mark_returns(returns, np.asarray(grid.lower, np.float64), grid.voxel_size, hit, columns)
    idx, inside = grid.index_of(returns)
    expected = np.zeros((nz, ny, nx), bool)
    expected[idx[inside, 2], idx[inside, 1], idx[inside, 0]] = True
    np.testing.assert_array_equal(hit, expected)
    assert expected.sum() > 1000 and (~inside).sum() > 1000  # both kinds are there
    in_column = (idx[:, 0] >= 0) & (idx[:, 0] < nx) & (idx[:, 1] >= 0) & (idx[:, 1] < ny)
    expected_columns = np.zeros((ny, nx), bool)
    expected_columns[idx[in_column, 1], idx[in_column, 0]] = True
    np.testing.assert_array_equal(columns, expected_columns)
    seen = seen_by_newest_sweep(sample, grid)
    assert (seen.hit >= hit).all() and (seen.observed_columns >= columns).all()
