"""
Forecast -> ROS messages: occupancy voxels, BEV occupancy grids, rendered future scans.

All outputs are in `forecast_frame` (the world / odometry frame the poses are in) and
stamped with the input cloud's stamp (Forecast.stamp_ns).

- occupancy: sensor_msgs/PointCloud2, float32 fields x, y, z (voxel centre), t (seconds
  after the stamp), probability; voxels with probability above the threshold, all
  future times in one cloud.
- BEV: one nav_msgs/OccupancyGrid per future time: cell = round(100 * max over z of the
  column's probability), the column limited to the voxels whose centre lies in the
  height band `bev_height_range` above the base frame (so that the ground is not an
  obstacle), -1 where no ray of the t0 scan crossed or ended in the column.
  The grid is the model grid's x-y plane; its origin pose is the grid's lower corner
  under the reference frame's position and yaw (roll and pitch dropped, so a 2D planner
  reads it directly); row-major, row = y index, column = x index.
- horizon: one nav_msgs/OccupancyGrid per forecast on the same plane: cell = the maximum
  over the future times of the BEV cell probability, step k (1 = the first) weighted by
  horizon_discount ** (k - 1); -1 where unobserved. What a costmap layer consumes.
- future points: sensor_msgs/PointCloud2, float32 x, y, z, t: every future time's
  rendered scan in one cloud.
"""
from __future__ import annotations

import array

import numpy as np
from nav_msgs.msg import OccupancyGrid
from numba import njit

from ..config import GridConfig
from ..online.forecaster import (Forecast, bev_values, horizon_probability, probability_of,
                                 sigma_of)
from ..io.transforms import yaw_only
from . import conversions


@njit(cache=True, nogil=True)  # the inference worker runs on while it publishes
def _voxels_above(sigma, layers, cut, index_out, sigma_out):
    """
    Write (t, z, y, x) and sigma of the voxels of the marked layers with sigma above cut.

    sigma [T, Z, Y, X], layers (Z,) bool; in C order, as np.nonzero would list them.
    Returns how many were written. By hand as one pass: numpy takes a comparison, a
    flatnonzero and an unravel_index over the grid (three passes and four index arrays).
    """
    n = 0
    for t in range(sigma.shape[0]):
        for z in range(sigma.shape[1]):
            if not layers[z]:
                continue
            for y in range(sigma.shape[2]):
                for x in range(sigma.shape[3]):
                    s = sigma[t, z, y, x]
                    if s > cut:
                        index_out[n, 0] = t
                        index_out[n, 1] = z
                        index_out[n, 2] = y
                        index_out[n, 3] = x
                        sigma_out[n] = s
                        n += 1
    return n


def warm_up() -> None:
    """Compile (or load from numba's cache) the kernel of occupancy_columns."""
    _voxels_above(np.zeros((1, 1, 1, 1), np.float32), np.ones(1, bool), np.float32(0.0),
                  np.empty((1, 4), np.int32), np.empty(1, np.float32))


def occupancy_columns(fc: Forecast, grid: GridConfig, threshold: float, max_points: int,
                      z_mask: np.ndarray | None = None) -> tuple[dict[str, np.ndarray], bool]:
    """
    Return columns x, y, z, t, probability of the voxels above threshold (world frame).

    Also whether max_points truncated them (the most probable are kept).

    z_mask (Z,) bool limits the voxels to some layers (e.g. the obstacle band above the
    ground, as for the BEV grids); None = every layer.
    """
    sigma = np.ascontiguousarray(fc.sigma, dtype=np.float32)
    layers = (np.ones(sigma.shape[1], bool) if z_mask is None
              else np.ascontiguousarray(z_mask, dtype=bool))
    if sigma.ndim != 4 or layers.shape != sigma.shape[1:2]:
        raise ValueError(f"occupancy_columns: z_mask has shape {layers.shape} for a sigma of "
                         f"shape {sigma.shape}; expected ({sigma.shape[1]},)")
    # The probability is monotone in sigma: select on sigma (a hair below the threshold's
    # sigma, against rounding), convert only the selected voxels, then apply the
    # threshold itself to their probability. The buffers fit every voxel of the layers;
    # only the rows written are touched.
    size = sigma.shape[0] * int(layers.sum()) * sigma.shape[2] * sigma.shape[3]
    index, candidates = np.empty((size, 4), np.int32), np.empty(size, np.float32)
    n = _voxels_above(sigma, layers, np.float32(sigma_of(threshold) * (1.0 - 1e-6)), index,
                      candidates)
    index, p = index[:n], probability_of(candidates[:n])
    selected = p > threshold
    if not selected.all():  # a density within the margin below the threshold's (rare)
        index, p = index[selected], p[selected]
    truncated = len(p) > max_points
    if truncated:
        keep = np.argpartition(-p, max_points - 1)[:max_points]
        index, p = index[keep], p[keep]
    it, iz, iy, ix = index.T
    # Voxel index -> world point is one affine map: fold the voxel size, the grid corner
    # and T_world_ref into it and apply it in float32 (the message's type), axis by axis:
    # an (N, 3) @ (3, 3) product goes through BLAS with K = 3 and was 5x slower.
    T = np.asarray(fc.T_world_ref, dtype=np.float64)
    A = (T[:3, :3] * grid.voxel_size).astype(np.float32)
    b = (T[:3, :3] @ grid.voxel_centres(0, 0, 0) + T[:3, 3]).astype(np.float32)
    fx, fy, fz = (ix.astype(np.float32), iy.astype(np.float32), iz.astype(np.float32))
    x, y, z = (fx * A[a, 0] + fy * A[a, 1] + fz * A[a, 2] + b[a] for a in range(3))
    times = np.asarray(fc.times_s, dtype=np.float32)[it]
    return ({"x": x, "y": y, "z": z, "t": times,
             "probability": p.astype(np.float32, copy=False)}, truncated)


def future_point_columns(fc: Forecast) -> dict[str, np.ndarray]:
    """Columns x, y, z, t of the rendered future scans, world frame."""
    world = fc.future_points_world()
    pts = np.concatenate(world) if world else np.zeros((0, 3), np.float32)
    t = np.concatenate([np.full(len(p), fc.times_s[k], np.float32) for k, p in enumerate(world)]) \
        if world else np.zeros(0, np.float32)
    return {"x": pts[:, 0].astype(np.float32), "y": pts[:, 1].astype(np.float32),
            "z": pts[:, 2].astype(np.float32), "t": t.astype(np.float32)}


def bev_frame(T_world_ref: np.ndarray, grid: GridConfig) -> np.ndarray:
    """
    (4, 4) world pose of the frame the BEV grids lie in.

    A level grid's own frame (on the road, leaning with a leaning odometry frame); the
    sensor frame of the paper presets flattened to its yaw, as a planner's grid lies.
    """
    return np.asarray(T_world_ref, np.float64) if grid.frame != "sensor" else yaw_only(T_world_ref)


def bev_origin(fc: Forecast, grid: GridConfig) -> np.ndarray:
    """(4, 4) world pose of the BEV grid's cell (0, 0) corner."""
    corner = np.eye(4)
    corner[:2, 3] = grid.x_range[0], grid.y_range[0]
    return bev_frame(fc.T_world_ref, grid) @ corner


def occupancy_cloud_msg(fc: Forecast, grid: GridConfig, frame_id: str, threshold: float,
                        max_points: int, z_mask: np.ndarray | None = None):
    """(PointCloud2, truncated); z_mask as in occupancy_columns."""
    cols, truncated = occupancy_columns(fc, grid, threshold, max_points, z_mask)
    return conversions.to_ros_cloud(fc.stamp_ns, frame_id, cols), truncated


def future_points_msg(fc: Forecast, frame_id: str):
    return conversions.to_ros_cloud(fc.stamp_ns, frame_id, future_point_columns(fc))


def bev_layers(grid: GridConfig, lidar_height: float,
               height_range: tuple[float, float]) -> np.ndarray:
    """
    Return the grid layers whose centre is within height_range above the base frame.

    (Z,) bool, for a lidar mounted lidar_height above it (level, in a "sensor" grid).
    """
    base = grid.base_height_m(lidar_height)
    return grid.layers_between(base + height_range[0], base + height_range[1])


def _grid_msg(fc: Forecast, grid: GridConfig, frame_id: str, values_yx: np.ndarray,
              origin=None):
    """
    Build a nav_msgs/OccupancyGrid of int8 cell values [Y, X] on the forecast's BEV plane.

    origin: its geometry_msgs/Pose when already made for another grid of the forecast.
    """
    _, ny, nx = grid.shape_zyx
    stamp = conversions.ns_to_stamp(fc.stamp_ns)
    msg = OccupancyGrid()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.info.map_load_time = stamp
    msg.info.resolution = float(grid.voxel_size)
    msg.info.width = nx
    msg.info.height = ny
    msg.info.origin = origin or conversions.matrix_to_pose(bev_origin(fc, grid))
    # array('b') straight from the buffer: rclpy checks a plain sequence element-wise.
    msg.data = array.array("b", np.ascontiguousarray(values_yx, np.int8).tobytes())
    return msg


def bev_msgs(fc: Forecast, grid: GridConfig, frame_id: str, z_mask: np.ndarray | None = None,
             steps: list[int] | None = None) -> list:
    """
    Build one nav_msgs/OccupancyGrid per future time (columns limited to z_mask layers).

    Or only for the future steps given (0 = the first). The cell values of all steps are
    made in one pass and the grids share one origin pose.
    """
    steps = list(range(len(fc.times_s)) if steps is None else steps)
    if not steps:
        return []
    values = bev_values(fc.bev_probability(z_mask)[steps], fc.observed_columns)
    origin = conversions.matrix_to_pose(bev_origin(fc, grid))
    return [_grid_msg(fc, grid, frame_id, v, origin) for v in values]


def horizon_msg(fc: Forecast, grid: GridConfig, frame_id: str, z_mask: np.ndarray | None = None,
                discount: float = 1.0):
    """nav_msgs/OccupancyGrid over the whole horizon (see horizon_probability)."""
    return _grid_msg(fc, grid, frame_id,
                     bev_values(horizon_probability(fc, z_mask, discount), fc.observed_columns))
