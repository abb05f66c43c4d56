"""Samples by time: window choice, skips, reference-frame geometry, ego box, memory bound."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from helpers.poses import rot_x, rot_z
from occ_forecast_ros.io.bags import BagReader
from occ_forecast_ros.config import Config, ConfigError, GridConfig, HorizonConfig, SampleConfig
from occ_forecast_ros.convert.kitti import (convert_kitti, lidar_poses, read_calib_tr, read_poses,
                                            read_scan)
from occ_forecast_ros.io.frames import Frame, Sample
from occ_forecast_ros.core.samples import SampleBuilder, make_sample, reference_pose, remove_ego
from occ_forecast_ros.io.transforms import invert, make_transform, transform_points
from occ_forecast_ros.core.voxelize import voxelize

S = 1_000_000_000
T0 = 100 * S


def pose(t):
    return make_transform(rot_z(0.3 * t), (8 * t, 1.5 * t * t, 0.1 * t))


LANDMARKS = np.random.default_rng(0).uniform(-40, 40, size=(300, 3))


def frame_at(t: float, landmarks=LANDMARKS) -> Frame:
    """Return a frame of a sensor at pose(t) seeing fixed world landmarks."""
    T = pose(t)
    pts = transform_points(invert(T), landmarks).astype(np.float32)
    return Frame(stamp_ns=T0 + int(round(t * S)), points=pts, T_world_sensor=T, frame_id="lidar")


def config(n_in=2, n_out=2, p_in=0.1, p_out=0.1, tol=0.03,
           ego=((-1.0, -1.0, -1.0), (1.0, 1.0, 1.0))):
    return Config(horizon=HorizonConfig(n_in, n_out, p_in, p_out, tol),
                  samples=SampleConfig(*ego))


def test_reference_frame_geometry_is_exact():
    cfg = config(3, 2, 0.2, 0.1)
    frames = [frame_at(0.1 * k) for k in range(8)]
    samples = list(SampleBuilder(cfg).build(frames))
    # t0 needs 0.4 s of history and 0.2 s of future: t0 = 0.4, 0.5 s (frames 4, 5).
    assert [s.stamp_ns for s in samples] == [T0 + 4 * S // 10, T0 + 5 * S // 10]
    s = samples[0]
    np.testing.assert_array_equal(s.input_stamps_ns, [T0, T0 + 2 * S // 10, T0 + 4 * S // 10])
    np.testing.assert_array_equal(s.output_stamps_ns, [T0 + 5 * S // 10, T0 + 6 * S // 10])
    T_world_ref = pose(0.4)
    np.testing.assert_allclose(s.T_world_ref, T_world_ref, atol=1e-12)
    expected = transform_points(invert(T_world_ref), LANDMARKS)
    assert s.input_points.shape == (900, 4) and s.input_points.dtype == np.float32
    for k in range(3):
        pts = s.input_points[s.input_points[:, 3] == k, :3]
        # float32 of points tens of metres away
        np.testing.assert_allclose(pts, expected, atol=1e-4)
        np.testing.assert_allclose(s.input_origins[k], (invert(T_world_ref) @ pose(0.2 * k))[:3, 3],
                                   atol=1e-6)
    np.testing.assert_allclose(s.input_origins[2], 0, atol=1e-12)
    for k in range(2):
        T_ref_out = invert(T_world_ref) @ pose(0.4 + 0.1 * (k + 1))
        np.testing.assert_allclose(s.T_ref_output[k], T_ref_out, atol=1e-12)
        np.testing.assert_allclose(s.output_origins[k], T_ref_out[:3, 3], atol=1e-6)
        np.testing.assert_allclose(s.output_points[s.output_points[:, 3] == k, :3], expected,
                                   atol=1e-4)
    origins, ends, t = s.output_rays()
    assert origins.shape == ends.shape == (600, 3) and set(t.tolist()) == {0, 1}
    assert s.n_input == 3 and s.n_output == 2 and s.frame_id == "lidar"


def test_missing_frames_skip_windows_and_are_counted():
    cfg = config(2, 2)
    times = [0.0, 0.1, 0.2, 0.3, 0.5, 0.6, 0.7, 0.8]  # 0.4 was dropped
    builder = SampleBuilder(cfg)
    samples = list(builder.build(frame_at(t) for t in times))
    # t0 = 0.1 (needs 0.0, 0.2, 0.3) and 0.5 (0.4 missing: skipped), 0.6 (0.5, 0.7, 0.8).
    assert [round((s.stamp_ns - T0) / S, 3) for s in samples] == [0.1, 0.6]
    assert builder.stats == {"frames": 8, "windows": 8, "built": 2, "skipped_missing_frames": 6,
                             "skipped_out_of_order": 0,
                             "max_buffered": builder.stats["max_buffered"]}


def test_nearest_frame_within_tolerance_is_chosen():
    cfg = config(2, 1, 0.1, 0.1, 0.03)
    times = [0.0, 0.08, 0.1, 0.125, 0.2, 0.215]
    samples = list(SampleBuilder(cfg).build(frame_at(t) for t in times))
    by_t0 = {round((s.stamp_ns - T0) / S, 3): s for s in samples}
    # t0 = 0.1: input 0.0; output wanted 0.2 -> 0.2 (not 0.215).
    np.testing.assert_array_equal(by_t0[0.1].output_stamps_ns, [T0 + 2 * S // 10])
    # t0 = 0.125: input wanted 0.025 -> 0.0 is 25 ms away (within 30 ms); output 0.225 -> 0.215.
    np.testing.assert_array_equal(by_t0[0.125].input_stamps_ns, [T0, T0 + 125 * S // 1000])
    np.testing.assert_array_equal(by_t0[0.125].output_stamps_ns, [T0 + 215 * S // 1000])
    # t0 = 0.08: input wanted -0.02 -> 0.0 (20 ms), output wanted 0.18 -> 0.2.
    assert 0.08 in by_t0 and 0.0 not in by_t0


def test_stride_and_out_of_order_frames():
    cfg = config(2, 2)
    frames = [frame_at(0.1 * k) for k in range(10)]
    b1 = SampleBuilder(cfg, stride=1)
    assert len(list(b1.build(frames))) == 7
    b3 = SampleBuilder(cfg, stride=3)
    samples = list(b3.build(frames))
    assert [round((s.stamp_ns - T0) / S, 3) for s in samples] == [0.3, 0.6]
    assert b3.stats["windows"] == 4 and b3.stats["skipped_missing_frames"] == 2
    jumbled = frames[:5] + [frames[3], frames[4]] + frames[5:]
    b = SampleBuilder(cfg)
    assert len(list(b.build(jumbled))) == 7 and b.stats["skipped_out_of_order"] == 2
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match=rf"stride = {bad!r} must be an integer >= 1"):
            SampleBuilder(cfg, stride=bad)


def test_memory_stays_bounded_on_a_long_stream():
    cfg = config(5, 5, 0.2, 0.2, 0.03)
    builder = SampleBuilder(cfg)
    few = np.zeros((1, 3), np.float32)
    stream = (Frame(T0 + k * S // 10, few, np.eye(4)) for k in range(3000))
    count = sum(1 for _ in builder.build(stream))
    assert count == 3000 - 8 - 10
    # A window spans 0.8 s of history and 1.0 s of future at 10 Hz: at most ~20 frames.
    assert builder.stats["max_buffered"] <= 21


def test_ego_box_removed_and_no_range_cut():
    box = SampleConfig((-2.0, -1.0, -0.5), (3.0, 1.0, 0.5))
    pts = np.array([[0, 0, 0], [2.9, 0.9, 0.4], [3.1, 0, 0], [0, 0, -0.6], [400.0, -300.0, 20.0]],
                   dtype=np.float32)
    np.testing.assert_array_equal(remove_ego(pts, box), [False, False, True, True, True])
    cfg = Config(horizon=HorizonConfig(1, 1, 0.1, 0.1, 0.03), samples=box)
    frames = [Frame(T0, pts, np.eye(4)), Frame(T0 + S // 10, pts, make_transform(t=(1, 0, 0)))]
    (s,) = SampleBuilder(cfg).build(frames)
    assert len(s.input_points) == 3 and len(s.output_points) == 3
    np.testing.assert_allclose(s.output_points[:, :3], pts[[2, 3, 4]] + [1, 0, 0])


def test_make_sample_online_with_and_without_future_poses():
    cfg = config(2, 3, 0.1, 0.1)
    inputs = [frame_at(0.0), frame_at(0.1)]
    future = np.stack([pose(0.1 + 0.1 * k) for k in (1, 2, 3)])
    s = make_sample(inputs, None, cfg, output_poses_world=future)
    assert s.output_points.shape == (0, 4)
    np.testing.assert_array_equal(s.output_stamps_ns,
                                  [T0 + 2 * S // 10, T0 + 3 * S // 10, T0 + 4 * S // 10])
    np.testing.assert_allclose(s.T_ref_output, invert(pose(0.1)) @ future, atol=1e-12)
    # Without poses: constant body twist from the last two inputs (a straight line here).
    straight = [Frame(T0, np.zeros((0, 3), np.float32), make_transform(t=(0, 0, 0))),
                Frame(T0 + S // 10, np.zeros((0, 3), np.float32), make_transform(t=(1, 0, 0)))]
    s2 = make_sample(straight, None, cfg)
    np.testing.assert_allclose(s2.output_origins, [[1, 0, 0], [2, 0, 0], [3, 0, 0]], atol=1e-9)
    assert s2.input_points.shape == (0, 4)
    with pytest.raises(ValueError, match=r"1 input frames given; horizon.n_input = 2"):
        make_sample(inputs[:1], None, cfg)
    with pytest.raises(ValueError, match=r"input frame stamps must increase"):
        make_sample(inputs[::-1], None, cfg)
    with pytest.raises(ValueError, match=r"2 output frames given; horizon.n_output = 3"):
        make_sample(inputs, inputs, cfg)
    with pytest.raises(ValueError,
                       match=r"output_poses_world has shape \(2, 4, 4\); expected \(3, 4, 4\)"):
        make_sample(inputs, None, cfg, output_poses_world=future[:2])


@pytest.fixture(scope="module")
def kitti_bag(kitti_dir, tmp_path_factory):
    path = tmp_path_factory.mktemp("kitti") / "seq00.mcap"
    assert convert_kitti(kitti_dir, path, progress=False) == 6
    return path


def test_kitti_samples_exact(kitti_bag, kitti_dir):
    """Six real scans, 2 in / 2 out at 0.1 s: t0 = scans 1, 2, 3 have every frame."""
    cfg = config(2, 2, 0.1, 0.1, 0.03, ego=((-2.5, -1.2, -2.0), (2.5, 1.2, 0.3)))
    builder = SampleBuilder(cfg)
    samples = list(builder.build(BagReader(kitti_bag).frames()))
    assert len(samples) == 3
    assert builder.stats["built"] == 3 and builder.stats["skipped_missing_frames"] == 3
    poses = lidar_poses(read_poses(kitti_dir / "poses.txt")[:6],
                        read_calib_tr(kitti_dir / "calib.txt"))
    scans = [read_scan(kitti_dir / "velodyne" / f"{i:06d}.bin")[:, :3] for i in range(6)]
    for s, t0 in zip(samples, (1, 2, 3)):
        np.testing.assert_allclose(s.T_world_ref, poses[t0], atol=1e-6)
        T_ref_world = np.linalg.inv(poses[t0])
        used_in, used_out = (t0 - 1, t0), (t0 + 1, t0 + 2)
        for k, i in enumerate(used_in):
            keep = remove_ego(scans[i], cfg.samples)
            pts = s.input_points[s.input_points[:, 3] == k, :3]
            assert len(pts) == keep.sum() < len(scans[i])
            np.testing.assert_allclose(
                pts, transform_points(T_ref_world @ poses[i], scans[i][keep]), atol=2e-4)
        for k, i in enumerate(used_out):
            np.testing.assert_allclose(s.T_ref_output[k], T_ref_world @ poses[i], atol=1e-6)
            keep = remove_ego(scans[i], cfg.samples)
            assert (s.output_points[:, 3] == k).sum() == keep.sum()
        # KITTI drives forward about 0.86 m per scan (the ground-truth step, data README).
        origins = np.concatenate([s.input_origins, s.output_origins])
        steps = np.linalg.norm(np.diff(origins, axis=0), axis=1)
        np.testing.assert_allclose(steps, 0.86, atol=0.03)


# --- the level reference frame ------------------------------------------------------

# World points around the LiDAR's height (1.8 m), at least 3 m from where it drives.
_xy = np.random.default_rng(1).uniform(-30, 30, size=(2000, 2))
STREET = np.c_[_xy, np.random.default_rng(2).uniform(-0.7, 2.8, 2000)][np.hypot(*_xy.T) > 3.0]


def mounted_frames(mount: np.ndarray, heading: float = 0.4) -> list[Frame]:
    """
    Return two frames of a vehicle driving at `heading`, the LiDAR on `mount`.

    Two frames of a vehicle driving at `heading` (base_link poses), the LiDAR on `mount`,
    seeing the fixed world points STREET.
    """
    frames = []
    for k, t in enumerate((0.0, 0.1)):
        T_world_base = make_transform(rot_z(heading), (5.0 * t, 2.0 * t, 0.0))
        T_world_sensor = T_world_base @ mount
        pts = transform_points(invert(T_world_sensor), STREET).astype(np.float32)
        frames.append(Frame(T0 + k * S // 10, pts, T_world_sensor, frame_id="lidar",
                            T_base_sensor=mount))
    return frames


def level_config() -> Config:
    return Config(grid=GridConfig((-40.0, 40.0), (-40.0, 40.0), (-3.2, 3.2), 0.4, frame="level"),
                  horizon=HorizonConfig(1, 1, 0.1, 0.1, 0.03),
                  samples=SampleConfig((-1.0, -1.0, -1.0), (1.0, 1.0, 1.0)))


def test_level_reference_frame_is_level_along_the_heading_at_the_sensor():
    mount = make_transform(rot_z(np.pi / 2) @ rot_x(0.2), (1.0, 0.3, 1.8))  # yawed and rolled
    frame = mounted_frames(mount, heading=0.4)[1]
    T = reference_pose(frame, "level")
    np.testing.assert_allclose(T[:3, :3], rot_z(0.4), atol=1e-12)  # base_link's heading, level
    np.testing.assert_allclose(T[:3, 3], frame.T_world_sensor[:3, 3], atol=1e-12)  # at the LiDAR
    np.testing.assert_allclose(reference_pose(frame, "sensor"), frame.T_world_sensor)
    base = reference_pose(frame, "level_base")  # the same axes, 1.8 m lower: base_link's plane
    np.testing.assert_allclose(base[:3, :3], T[:3, :3], atol=1e-12)
    np.testing.assert_allclose(base[:3, 3], T[:3, 3] - (0.0, 0.0, 1.8), atol=1e-12)
    with pytest.raises(ValueError, match="'tilted' is not one of sensor, level, level_base"):
        reference_pose(frame, "tilted")


def test_level_base_samples_do_not_depend_on_the_mounting_height():
    """
    In the level_base frame z is height above base_link.

    A LiDAR mounted 1.2 m or 2.2 m up on the same spot gives the same points and voxels,
    the road in the same layer; the level frame moves them by the 1 m difference.
    """
    low = make_transform(np.eye(3), (1.0, 0.0, 1.2))
    high = make_transform(rot_x(np.deg2rad(10)), (1.0, 0.0, 2.2))
    cfg = level_config()
    cfg = cfg.replace(grid=replace(cfg.grid, z_range=(-0.6, 4.2), frame="level_base"))
    a = make_sample(*[[f] for f in mounted_frames(low)], cfg)
    b = make_sample(*[[f] for f in mounted_frames(high)], cfg)
    np.testing.assert_allclose(a.input_points, b.input_points, atol=1e-4)
    np.testing.assert_allclose(a.output_points, b.output_points, atol=1e-4)
    np.testing.assert_allclose(a.input_origins[:, 2], 1.2, atol=1e-6)  # the LiDAR, in the grid
    np.testing.assert_allclose(b.input_origins[:, 2], 2.2, atol=1e-6)
    grid_a, grid_b = (voxelize([s.input_points], 1, cfg.grid) for s in (a, b))
    assert float(grid_a.sum()) > 1000 and bool((grid_a == grid_b).all())
    level = cfg.replace(grid=replace(cfg.grid, frame="level"))
    c = make_sample(*[[f] for f in mounted_frames(high)], level)
    np.testing.assert_allclose(c.input_points[:, 2], b.input_points[:, 2] - 2.2, atol=1e-4)


def test_level_samples_do_not_depend_on_the_mounting_rotation():
    """
    Level samples do not depend on how the LiDAR is mounted.

    The same world seen by a level LiDAR and by one yawed 90 deg and tilted 15 deg on the
    same spot: identical samples in the level frame, different ones in the sensor frame.
    """
    level = make_transform(np.eye(3), (1.0, 0.0, 1.8))
    turned = make_transform(rot_z(np.pi / 2) @ rot_x(np.deg2rad(15)), (1.0, 0.0, 1.8))
    cfg = level_config()
    a = make_sample(*[[f] for f in mounted_frames(level)], cfg)
    b = make_sample(*[[f] for f in mounted_frames(turned)], cfg)
    np.testing.assert_allclose(a.T_world_ref, b.T_world_ref, atol=1e-12)
    np.testing.assert_allclose(a.input_points, b.input_points, atol=1e-4)
    np.testing.assert_allclose(a.output_points, b.output_points, atol=1e-4)
    np.testing.assert_allclose(a.output_origins, b.output_origins, atol=1e-6)
    grid_a = voxelize([a.input_points], 1, cfg.grid)
    grid_b = voxelize([b.input_points], 1, cfg.grid)
    assert float(grid_a.sum()) > 1000 and bool((grid_a == grid_b).all())
    sensor_cfg = cfg.replace(grid=replace(cfg.grid, frame="sensor"))
    c = make_sample(*[[f] for f in mounted_frames(turned)], sensor_cfg)
    assert np.abs(c.input_points[:, :3] - a.input_points[:, :3]).max() > 1.0


def test_grid_frame_must_be_known():
    with pytest.raises(ConfigError, match="grid.frame = 'vehicle' is not one of sensor, level"):
        GridConfig(frame="vehicle")


def online_inputs(cfg: Config, frames: list[Frame]) -> dict[int, list[int] | None]:
    """
    Map each t0 to the input stamps the online Forecaster picks when t0 is the newest frame.

    t0 -> input stamps (None when it cannot forecast there).
    """
    import torch

    from occ_forecast_ros.online.forecaster import Forecaster, ForecastUnavailable

    fc = Forecaster(torch.nn.Identity(), cfg, max_history_frames=64)
    picked = {}
    for f in frames:
        fc.add_frame(f)
        try:
            picked[f.stamp_ns] = [g.stamp_ns for g in fc.select_inputs()]
        except ForecastUnavailable:
            picked[f.stamp_ns] = None
    return picked


@pytest.mark.parametrize("tol", [0.03, 0.05])
def test_online_and_offline_pick_the_same_frames_of_an_irregular_stream(tol):
    # Jitter, a late sweep and a burst; with tol = half the period a frame can be the
    # nearest to two wanted times across the gap, which both paths refuse.
    times = [0.0, 0.1, 0.21, 0.29, 0.4, 0.55, 0.7, 0.72, 0.81, 0.9, 1.0, 1.12, 1.2, 1.3, 1.4,
             1.5, 1.6]
    frames = [frame_at(t) for t in times]
    cfg = config(n_in=3, n_out=2, p_in=0.1, p_out=0.1, tol=tol)
    builder = SampleBuilder(cfg)
    offline = {s.stamp_ns: s.input_stamps_ns.tolist() for s in builder.build(frames)}
    online = online_inputs(cfg, frames)
    assert offline, "the stream should give some samples"
    for t0, stamps in offline.items():
        assert online[t0] == stamps, t0
    # Where the online path cannot pick (a gap, or a frame for two slots), there is no
    # training sample either.
    refused = [t0 for t0, stamps in online.items() if stamps is None]
    assert refused and not set(refused) & set(offline)
    if tol == 0.05:  # t0 = 0.7 s wants 0.5 and 0.6 s: 0.55 s is the nearest to both
        assert T0 + int(0.7 * S) in refused


def test_newest_returns_are_the_t0_sweeps_rows_in_any_order():
    o = np.zeros((3, 3), np.float32)
    rows = np.array([[0, 0, 0, 0], [1, 1, 1, 2], [2, 2, 2, 1], [3, 3, 3, 2]], np.float32)
    for order, want in (([0, 2, 1, 3], [[1, 1, 1], [3, 3, 3]]),   # make_sample's: the tail
                        ([1, 0, 2, 3], [[1, 1, 1], [3, 3, 3]]),   # rows apart
                        ([0, 2], np.zeros((0, 3)))):              # no t0 return
        s = Sample(stamp_ns=1, input_points=rows[order], input_origins=o,
                   output_points=np.zeros((0, 4), np.float32), output_origins=o[:1],
                   T_ref_output=np.eye(4)[None], T_world_ref=np.eye(4),
                   input_stamps_ns=np.arange(3), output_stamps_ns=np.array([3]))
        np.testing.assert_array_equal(s.newest_returns(),
                                      np.asarray(want, np.float32).reshape(-1, 3))
