"""The ROS-free online core: history by time, cadence, resets, forecasts, rendered scans."""
from __future__ import annotations

from dataclasses import replace
from functools import partial

import numpy as np
import pytest
import torch

from helpers import configs
from occ_forecast_ros import sensors
from occ_forecast_ros.io import transforms
from occ_forecast_ros.config import Config, GridConfig
from occ_forecast_ros.core import samples
from occ_forecast_ros.core.free_space import seen_by_newest_sweep
from occ_forecast_ros.online.forecaster import (Forecast, Forecaster, ForecastUnavailable,
                                                bev_values, resolve_precision)
from occ_forecast_ros.io.frames import Frame
from occ_forecast_ros.learning.model import OccupancyNet, prepare_for_inference
from occ_forecast_ros.ros.outputs import bev_origin, occupancy_columns
from occ_forecast_ros.online.self_check import SelfCheck
from occ_forecast_ros.io.transforms import make_transform, yaw_only

GRID = GridConfig((-8.0, 8.0), (-8.0, 8.0), (-2.0, 2.0), 0.5)  # 8 x 32 x 32


tiny_config = partial(configs.tiny_config, grid=GRID, period=0.1)


class WallModel(torch.nn.Module):
    """
    A stand-in network: an opaque wall at x in [x_wall, x_wall + voxel) for every time.

    Forecasters of it keep its density as it is (free_space="keep"): the test scans see
    through the wall, so carving would remove it.
    """

    def __init__(self, config: Config, x_wall: float):
        super().__init__()
        self.n_output = config.horizon.n_output
        z, y, x = config.grid.shape_zyx
        sigma = torch.zeros(1, self.n_output, z, y, x)
        ix = int((x_wall - config.grid.x_range[0]) / config.grid.voxel_size)
        sigma[..., ix] = 50.0
        self.register_buffer("sigma", sigma)

    def forward(self, occupancy: torch.Tensor) -> torch.Tensor:
        return self.sigma.expand(occupancy.shape[0], -1, -1, -1, -1)


def pose_x(x: float) -> np.ndarray:
    T = np.eye(4)
    T[0, 3] = x
    return T


def scan(n: int = 2000, seed: int = 0) -> np.ndarray:
    """Points on a cylinder of radius 6 m around the sensor, sensor frame."""
    rng = np.random.default_rng(seed)
    az = rng.uniform(-np.pi, np.pi, n)
    z = rng.uniform(-1.5, 1.5, n)
    return np.stack([6 * np.cos(az), 6 * np.sin(az), z], axis=1).astype(np.float32)


def frame(stamp_s: float, x: float = 0.0, points: np.ndarray | None = None) -> Frame:
    return Frame(stamp_ns=int(round(stamp_s * 1e9)), points=scan() if points is None else points,
                 T_world_sensor=pose_x(x), frame_id="lidar")


@pytest.fixture
def config() -> Config:
    return tiny_config()


@pytest.fixture
def net(config) -> OccupancyNet:
    torch.manual_seed(0)
    return OccupancyNet(config)


def test_waits_for_history_then_forecasts(config, net):
    fc = Forecaster(net, config, sensor="vlp16", max_rays=2000)
    fc.add_frame(frame(1.0))
    fc.add_frame(frame(1.1))
    with pytest.raises(ForecastUnavailable, match="waiting for history"):
        fc.forecast()
    fc.add_frame(frame(1.2))
    out = fc.forecast()
    z, y, x = GRID.shape_zyx
    assert out.stamp_ns == 1_200_000_000
    assert out.sigma.shape == out.probability.shape == (2, z, y, x)
    assert np.all(out.sigma >= 0)
    np.testing.assert_allclose(out.probability, 1 - np.exp(-out.sigma), atol=1e-5)
    assert out.input_stamps_ns.tolist() == [1_000_000_000, 1_100_000_000, 1_200_000_000]
    assert out.times_s == pytest.approx((0.1, 0.2))
    assert out.observed_columns.shape == (y, x) and out.observed_columns.any()


def test_carving_in_place_leaves_the_network_s_own_density_untouched(config):
    """The forecast is carved in place; a network handing back its buffer keeps it intact."""
    model = WallModel(config, x_wall=3.0)
    before = model.sigma.clone()
    fc = Forecaster(model, config, sensor="vlp16", max_rays=500, free_space="carve")
    for k in range(3):
        fc.add_frame(frame(1.0 + 0.1 * k))
    out = fc.forecast()
    torch.testing.assert_close(model.sigma, before)
    ix = int((3.0 - GRID.x_range[0]) / GRID.voxel_size)
    wall = out.sigma[..., ix]
    assert wall.min() == 0.0 and wall.max() == 50.0  # the rays to the 6 m returns cut it


def test_picks_frames_by_time_with_tolerance():
    config = tiny_config(n_in=3, period=0.2)  # 10 Hz input, every other frame wanted
    fc = Forecaster(OccupancyNet(config), config, sensor="vlp16", max_rays=500)
    stamps = [1.0, 1.1, 1.21, 1.3, 1.4, 1.5, 1.59]  # 1.21 and 1.59 jitter within 0.03 s
    for s in stamps:
        fc.add_frame(frame(s))
    picked = [f.stamp_ns for f in fc.select_inputs()]
    assert picked == [1_210_000_000, 1_400_000_000, 1_590_000_000]
    # A gap larger than the tolerance: no frame near t0 - 0.2 s.
    fc2 = Forecaster(OccupancyNet(config), config, sensor="vlp16")
    for s in (1.0, 1.2, 1.45, 1.6):
        fc2.add_frame(frame(s))
    with pytest.raises(ForecastUnavailable, match=r"t0-0.200 s"):
        fc2.select_inputs()


def test_stamps_going_backwards_reset_the_history(config, net):
    fc = Forecaster(net, config)
    for s in (1.0, 1.1, 1.2):
        assert fc.add_frame(frame(s)) == "added"
    assert fc.add_frame(frame(1.2)) == "duplicate"
    assert fc.history_length == 3
    assert fc.add_frame(frame(0.5)) == "reset"
    assert fc.history_length == 1 and fc.resets == 1
    with pytest.raises(ForecastUnavailable):
        fc.forecast()


def test_history_stays_bounded(config, net):
    fc = Forecaster(net, config, max_history_frames=8)
    for k in range(500):  # 1 kHz input: the count cap binds before the time span does
        fc.add_frame(frame(1.0 + k * 0.001))
    assert fc.history_length == 8
    fc2 = Forecaster(net, config, max_history_frames=1000)
    for k in range(100):  # 10 Hz: the time span (2 periods + tolerance + slack) binds
        fc2.add_frame(frame(1.0 + k * 0.1))
    assert fc2.history_length <= 4


def test_cadence(config, net):
    fc = Forecaster(net, config, forecast_period_s=0.2, sensor="vlp16", max_rays=200)
    made = []
    for k in range(10):
        out = fc.step(frame(1.0 + 0.1 * k))
        if out is not None:
            made.append(round(out.stamp_ns * 1e-9, 3))
    assert made == [1.2, 1.4, 1.6, 1.8]


def test_constant_velocity_poses_and_rendered_wall(config):
    # The sensor drives +x at 10 m/s; an opaque wall at x = 5 m in the reference frame.
    model = WallModel(config, x_wall=5.0)
    fc = Forecaster(model, config, sensor="vlp16", free_space="keep")
    for k in range(3):
        fc.add_frame(frame(1.0 + 0.1 * k, x=1.0 * k))
    out = fc.forecast()
    np.testing.assert_allclose(out.T_world_ref[:3, 3], [2.0, 0, 0])
    np.testing.assert_allclose(out.T_world_future[:, 0, 3], [3.0, 4.0], atol=1e-9)
    np.testing.assert_allclose(out.T_ref_future[:, 0, 3], [1.0, 2.0], atol=1e-9)
    for k, pts in enumerate(out.future_points):
        assert len(pts) > 100
        # Every kept ray ends on the wall's near face (within one voxel): the rays that
        # point away from it escape the grid and are dropped.
        assert np.all(np.abs(pts[:, 0] - 5.0) < GRID.voxel_size + 1e-3), pts[:, 0].min()
        origin = out.T_ref_future[k, :3, 3]
        assert np.all(pts[:, 0] > origin[0])
    world = out.future_points_world()
    np.testing.assert_allclose(world[0][:, 0], out.future_points[0][:, 0] + 2.0, atol=1e-4)


def dense_wall(x: float, half_az_deg: float = 20.0, half_el_deg: float = 10.0,
               step_deg: float = 0.2) -> np.ndarray:
    """Return points on the plane x = ``x`` ahead of the sensor, one every ``step_deg``."""
    az, el = np.meshgrid(np.radians(np.arange(-half_az_deg, half_az_deg + 1e-9, step_deg)),
                         np.radians(np.arange(-half_el_deg, half_el_deg + 1e-9, step_deg)))
    d = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], -1)
    return (d * (x / d[..., 0:1])).reshape(-1, 3).astype(np.float32)


def test_past_returns_sharpen_the_rendered_scans_where_they_agree(config):
    # The network says a wall at x = 5 m; the past sweeps saw one, densely, at 4.3 m.
    past = dense_wall(4.3)
    scans = {}
    for past_returns in (False, True):
        fc = Forecaster(WallModel(config, x_wall=5.0), config, sensor="vlp16",
                        free_space="keep", motion_model="stationary", past_returns=past_returns)
        for k in range(3):
            fc.add_frame(frame(1.0 + 0.1 * k, points=past))
        scans[past_returns] = fc.forecast().future_points[0]

    def facing_the_past_wall(pts):  # well inside the past wall's azimuths and elevations
        az = np.degrees(np.arctan2(pts[:, 1], pts[:, 0]))
        el = np.degrees(np.arctan2(pts[:, 2], np.hypot(pts[:, 0], pts[:, 1])))
        return (np.abs(az) < 15) & (np.abs(el) < 8) & (pts[:, 0] > 0)

    ahead = {key: pts[facing_the_past_wall(pts)] for key, pts in scans.items()}
    # The rendered wall alone: the near face of the voxel at 5 m; kept sharp by the past
    # returns: the past wall, where the 4 nearest past returns agree (all of it here).
    assert len(ahead[False]) > 50 and np.all(np.abs(ahead[False][:, 0] - 5.0) < 0.5 + 1e-3)
    assert len(ahead[True]) >= len(ahead[False])
    np.testing.assert_allclose(ahead[True][:, 0], 4.3, atol=0.01)
    # Rays beyond the past wall's edges keep the network's depth.
    beyond = scans[True][~facing_the_past_wall(scans[True]) & (scans[True][:, 0] > 4.5)]
    assert len(beyond) > 0 and np.all(np.abs(beyond[:, 0] - 5.0) < 0.5 + 1e-3)


def test_carving_removes_density_the_t0_sweep_saw_through(config):
    # The scans end on a cylinder of radius 6 m, so their rays cross the wall at x = 5 m
    # wherever the wall is within the cylinder: carved, the wall is gone there, and the
    # rendered rays that met it now escape; kept, the wall stops them.
    frames = [frame(1.0 + 0.1 * k) for k in range(3)]
    made = {}
    for mode in ("keep", "carve"):
        fc = Forecaster(WallModel(config, x_wall=5.0), config, sensor="vlp16", free_space=mode)
        for f in frames:
            fc.add_frame(f)
        made[mode] = fc.forecast()
    sample = samples.make_sample(frames, None, config,
                                 output_poses_world=made["carve"].T_world_future)
    carvable = seen_by_newest_sweep(sample, config.grid).carvable
    wall = made["keep"].sigma[0] > 0
    assert (wall & carvable).sum() > 30  # the t0 rays crossed much of the wall
    assert np.all(made["carve"].sigma[:, carvable] == 0)
    np.testing.assert_array_equal(made["carve"].sigma[:, ~carvable],
                                  made["keep"].sigma[:, ~carvable])
    assert np.all(made["carve"].probability[:, carvable] == 0)
    # Rays through carved voxels escape (the 2,000 t0 rays leave some wall voxels uncrossed,
    # which still stop rays).
    assert len(made["carve"].future_points[0]) < 0.8 * len(made["keep"].future_points[0])
    with pytest.raises(ValueError, match="free_space = 'cut' is not one of carve, keep"):
        Forecaster(WallModel(config, x_wall=5.0), config, free_space="cut")


def test_a_network_with_free_space_input_gets_the_t0_sweeps_free_space(config):
    with_free = config.replace(model=replace(config.model, free_space_input=True))
    torch.manual_seed(0)
    fc = Forecaster(OccupancyNet(with_free), with_free, sensor="vlp16", max_rays=500,
                    free_space="keep")
    for k in range(3):
        fc.add_frame(frame(1.0 + 0.1 * k))
    out = fc.forecast(render_future=False, visibility=False)
    assert out.sigma.shape == (2,) + GRID.shape_zyx
    assert "visibility" in out.timings_ms  # traced for the network, though no BEV asked


def test_given_future_poses_and_stationary_model(config):
    model = WallModel(config, x_wall=5.0)
    fc = Forecaster(model, config, sensor="vlp16", motion_model="stationary", max_rays=500,
                    free_space="keep")
    for k in range(3):
        fc.add_frame(frame(1.0 + 0.1 * k, x=1.0 * k))
    out = fc.forecast()
    np.testing.assert_allclose(out.T_ref_future[:, :3, 3], 0.0, atol=1e-9)
    planned = np.stack([pose_x(2.0), pose_x(4.5)])
    out2 = fc.forecast(future_poses_world=planned)
    np.testing.assert_allclose(out2.T_ref_future[:, 0, 3], [0.0, 2.5], atol=1e-9)
    with pytest.raises(ValueError, match="future_poses_world"):
        fc.forecast(future_poses_world=planned[:1])


def test_empty_clouds_still_forecast(config, net):
    fc = Forecaster(net, config, sensor="vlp16", max_rays=500)
    empty = np.zeros((0, 3), np.float32)
    for k in range(3):
        fc.add_frame(frame(1.0 + 0.1 * k, points=empty))
    out = fc.forecast()
    assert out.probability.shape[0] == 2
    assert not out.observed_columns.any()


def test_observed_ray_pattern_by_default(config):
    vlp = sensors.get_sensor("vlp16")
    o, d, rings = vlp.ray_pattern()
    pts = (o + d * 6.0).astype(np.float32)
    # sensor=None: the pattern comes from the scan
    fc = Forecaster(WallModel(config, x_wall=5.0), config, free_space="keep")
    for k in range(3):
        f = frame(1.0 + 0.1 * k, points=pts)
        f.fields = {"ring": rings}
        fc.add_frame(f)
    out = fc.forecast()
    observed = fc.sensor_for(f)
    assert observed.n_beams == 16
    assert sum(len(p) for p in out.future_points) > 0


def test_the_observed_pattern_is_made_as_frames_come_not_in_the_forecast(config, monkeypatch):
    # The pattern of a 64-beam scan costs about 60 ms; the first forecast paid it before.
    vlp = sensors.get_sensor("vlp16")
    o, d, rings = vlp.ray_pattern()
    pts = (o + d * 6.0).astype(np.float32)
    made = []
    real = sensors.sensor_from_scan
    monkeypatch.setattr(sensors, "sensor_from_scan",
                        lambda *a, **k: made.append(1) or real(*a, **k))
    fc = Forecaster(WallModel(config, x_wall=5.0), config, free_space="keep", max_rays=300)

    def add(stamp_s: float, frame_id: str = "lidar") -> Frame:
        f = frame(stamp_s, points=pts)
        f.fields, f.frame_id = {"ring": rings}, frame_id
        fc.add_frame(f)
        return f

    first = add(1.0)
    assert len(made) == 1 and fc.sensor_for(first).n_beams == 16
    assert len(fc._ray_pattern(fc.sensor_for(first))[1]) == 300  # thinned at once, too
    for k in (1, 2):
        add(1.0 + 0.1 * k)
    out = fc.forecast()
    assert len(made) == 1  # the forecast made none
    assert sum(len(p) for p in out.future_points) > 0
    add(1.3, frame_id="other_lidar")  # another frame id: its own pattern
    assert len(made) == 2
    add(0.5, frame_id="other_lidar")  # stamps went back: the history and pattern restart
    assert len(made) == 3


def test_bev_values_and_helpers():
    prob = np.array([[0.0, 0.504], [0.996, 1.0]])
    observed = np.array([[True, True], [False, True]])
    v = bev_values(prob, observed)
    assert v.dtype == np.int8
    assert v.tolist() == [[0, 50], [-1, 100]]
    c = GRID.voxel_centres(np.array([31]), np.array([0]), np.array([0]))
    np.testing.assert_allclose(c, [[7.75, -7.75, -1.75]])
    T = np.eye(4)
    a = 0.3
    T[:3, :3] = [[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]]
    tilt = np.eye(4)
    tilt[1:3, 1:3] = [[np.cos(0.1), -np.sin(0.1)], [np.sin(0.1), np.cos(0.1)]]
    T = T @ tilt
    T[:3, 3] = [1, 2, 3]
    Y = yaw_only(T)
    assert np.arctan2(Y[1, 0], Y[0, 0]) == pytest.approx(a)
    assert Y[2, 2] == pytest.approx(1.0)
    np.testing.assert_allclose(Y[:3, 3], [1, 2, 3])


def test_bad_arguments(config, net):
    with pytest.raises(ValueError, match="motion_model"):
        Forecaster(net, config, motion_model="teleport")
    with pytest.raises(ValueError, match="max_history_frames"):
        Forecaster(net, config, max_history_frames=2)
    with pytest.raises(sensors.SensorError, match="unknown sensor"):
        Forecaster(net, config, sensor="no-such-lidar")


def test_prepared_network_gives_the_same_forecast(config):
    """
    model.prepare_for_inference changes neither the forecast nor the rendered scans.

    It folds BN and uses channels_last (what the node runs on the CPU); the outputs are
    dense.
    """
    torch.manual_seed(1)
    plain = OccupancyNet(config)
    with torch.no_grad():  # non-trivial BN statistics, so that folding them matters
        for m in plain.modules():
            if isinstance(m, torch.nn.BatchNorm2d):
                m.running_mean.uniform_(-0.5, 0.5)
                m.running_var.uniform_(0.5, 2.0)
    plain.eval()
    with torch.inference_mode():
        prepared = prepare_for_inference(plain)
    outs = []
    for model in (plain, prepared):
        fc = Forecaster(model, config, sensor="vlp16", max_rays=2000)
        for k in range(3):
            fc.add_frame(frame(1.0 + 0.1 * k, x=0.5 * k))
        outs.append(fc.forecast())
    a, b = outs
    assert b.sigma.flags["C_CONTIGUOUS"] and b.probability.flags["C_CONTIGUOUS"]
    assert float(np.abs(a.sigma).max()) > 0.0
    np.testing.assert_allclose(b.sigma, a.sigma, rtol=1e-4, atol=1e-5)
    np.testing.assert_allclose(b.probability, a.probability, rtol=1e-4, atol=1e-5)
    for pa, pb in zip(a.future_points, b.future_points):
        assert abs(len(pa) - len(pb)) <= 2  # a ray exactly at a surface may flip
    np.testing.assert_array_equal(b.observed_columns, a.observed_columns)


def test_occupancy_columns_match_the_voxel_centres():
    """
    The vectorised occupancy cloud equals voxel centres mapped by T_world_ref.

    The height band and the point cap select the right voxels.
    """
    rng = np.random.default_rng(3)
    z, y, x = GRID.shape_zyx
    sigma = rng.exponential(1.0, (2, z, y, x)).astype(np.float32)
    # Densities at the threshold's own and one float step either side: the selection on
    # sigma must agree with the threshold on the probability there too.
    at = np.float32(-np.log1p(-0.7))
    sigma[0, 2:5, 0, :3] = [np.nextafter(at, 0, dtype=np.float32), at,
                            np.nextafter(at, 9, dtype=np.float32)]
    prob = 1 - np.exp(-sigma)
    T = np.eye(4)
    T[:3, :3] = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    T[:3, 3] = [120.5, -40.25, 3.0]
    fc = Forecast(stamp_ns=1, frame_id="lidar", times_s=(0.1, 0.2), sigma=sigma,
                  T_world_ref=T, T_world_future=np.stack([T, T]),
                  T_ref_future=np.stack([np.eye(4)] * 2), future_points=[],
                  observed_columns=np.ones((y, x), bool), input_stamps_ns=np.zeros(3, np.int64))
    band = np.zeros(z, bool)
    band[2:5] = True
    cols, truncated = occupancy_columns(fc, GRID, 0.7, 10**9, band)
    it, iz, iy, ix = np.nonzero((prob > 0.7) & band[None, :, None, None])
    want = transforms.transform_points(T, GRID.voxel_centres(ix, iy, iz))
    assert not truncated and len(cols["x"]) == len(it) > 0
    got = np.stack([cols["x"], cols["y"], cols["z"]], axis=1)
    np.testing.assert_allclose(got, want, atol=1e-4)
    np.testing.assert_array_equal(cols["probability"], prob[it, iz, iy, ix])
    np.testing.assert_array_equal(cols["t"], np.float32([0.1, 0.2])[it])
    assert all(c.dtype == np.float32 for c in cols.values())

    capped, truncated = occupancy_columns(fc, GRID, 0.7, 50)
    assert truncated and len(capped["probability"]) == 50
    above = np.sort(prob[prob > 0.7])[::-1]
    np.testing.assert_array_equal(np.sort(capped["probability"])[::-1], above[:50])

    # Layers with a gap, capped: the most probable voxels of those layers only.
    gapped = np.zeros(z, bool)
    gapped[[1, 2, 6]] = True
    cols, truncated = occupancy_columns(fc, GRID, 0.7, 40, gapped)
    it, iz, iy, ix = np.nonzero((prob > 0.7) & gapped[None, :, None, None])
    assert truncated and len(it) > 40 and len(cols["x"]) == 40
    best = np.argsort(-prob[it, iz, iy, ix], kind="stable")[:40]
    want = transforms.transform_points(T, GRID.voxel_centres(ix[best], iy[best], iz[best]))
    got = np.stack([cols["x"], cols["y"], cols["z"]], axis=1)
    order = np.lexsort(got.T)
    np.testing.assert_allclose(got[order], want[np.lexsort(want.T)], atol=1e-4)
    np.testing.assert_array_equal(np.sort(cols["probability"]),
                                  np.sort(prob[it, iz, iy, ix][best]))

    with pytest.raises(ValueError, match=r"z_mask has shape \(3,\) for a sigma of shape"):
        occupancy_columns(fc, GRID, 0.7, 40, np.ones(3, bool))


def test_bf16_precision_stays_close_to_fp32(config):
    """
    precision="bf16" gives a float32 density close to the fp32 one.

    It is what "auto" picks on CPUs with native bf16; it runs the network under autocast
    and hands on a float32 density.
    """
    torch.manual_seed(2)
    model = OccupancyNet(config).eval()
    outs = []
    for precision in ("fp32", "bf16"):
        fc = Forecaster(model, config, sensor="vlp16", max_rays=2000, precision=precision)
        assert fc.precision == precision
        for k in range(3):
            fc.add_frame(frame(1.0 + 0.1 * k, x=0.5 * k))
        outs.append(fc.forecast())
    a, b = outs
    assert b.sigma.dtype == np.float32 and float(np.abs(a.sigma).max()) > 0.0
    # bf16 keeps 8 bits of mantissa: about 0.4 % of a value, a little more after the layers.
    assert np.abs(b.probability - a.probability).mean() < 5e-3
    assert np.abs(b.probability - a.probability).max() < 0.1


def test_precision_names_are_checked(config, net):
    assert resolve_precision("auto", torch.device("cpu")) in ("fp32", "bf16")
    with pytest.raises(ValueError, match="precision = 'fp16' is not one of auto, fp32, bf16"):
        Forecaster(net, config, precision="fp16")


@pytest.mark.parametrize("frame", ["level", "level_base"])
def test_level_frame_outputs_follow_the_vehicle_not_the_lidar_mount(frame):
    """
    A LiDAR yawed 90 deg on a vehicle heading 30 deg, with grid.frame = "level".

    The forecast's reference frame, and so the BEV grid the node publishes, is level
    along the vehicle's heading at the LiDAR ("level_base": 1.2 m below it, on
    base_link's plane); the rendered wall lands at the same world place.
    """
    heading = np.deg2rad(30)
    c, s = np.cos(heading), np.sin(heading)
    R_heading = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    mount = make_transform(np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]]), (0.5, 0.0, 1.2))
    config = tiny_config(n_in=2, n_out=1)
    lowered = 1.2 if frame == "level_base" else 0.0  # the grid holds the same voxels
    z_lo, z_hi = config.grid.z_range
    config = config.replace(grid=replace(config.grid, frame=frame,
                                         z_range=(z_lo + lowered, z_hi + lowered)))
    fc = Forecaster(WallModel(config, 4.0), config, sensor=sensors.get_sensor("vlp16"),
                    free_space="keep")
    for k in range(2):
        T_world_base = make_transform(R_heading, (0.3 * k * c, 0.3 * k * s, 0.0))
        fc.add_frame(Frame(stamp_ns=k * 100_000_000, points=scan(seed=k),
                           T_world_sensor=T_world_base @ mount, frame_id="lidar",
                           T_base_sensor=mount))
    out = fc.forecast()
    T_world_sensor = T_world_base @ mount
    np.testing.assert_allclose(out.T_world_ref[:3, :3], R_heading, atol=1e-9)
    origin = T_world_sensor[:3, 3] - (0.0, 0.0, lowered)
    np.testing.assert_allclose(out.T_world_ref[:3, 3], origin, atol=1e-9)
    corner = bev_origin(out, config.grid)
    np.testing.assert_allclose(corner[:3, :3], R_heading, atol=1e-9)
    np.testing.assert_allclose(corner[:3, 3], origin + R_heading @ [-8.0, -8.0, 0], atol=1e-9)
    # The wall stands 4 m ahead of the LiDAR along the vehicle's heading (not the LiDAR's
    # x axis, which points to the vehicle's left): the rendered points straight ahead
    # lie in the wall's voxel column x_ref in [4, 4.5).
    pts_ref = out.future_points[0]
    ahead = pts_ref[(np.abs(pts_ref[:, 1]) < 0.5) & (pts_ref[:, 0] > 0)]
    assert len(ahead) > 0 and np.all((ahead[:, 0] > 3.9) & (ahead[:, 0] < 4.6)), ahead[:, 0]


# --- the online self-check ------------------------------------------------------------

def wall_scan(x_sensor: float, seed: int, x_wall: float = 6.25, n: int = 3000) -> np.ndarray:
    """Return returns on a wall x = x_wall (world), y in [-4, 4], z in [-1, 1], sensor frame."""
    rng = np.random.default_rng(seed)
    pts = np.stack([np.full(n, x_wall), rng.uniform(-4, 4, n), rng.uniform(-1, 1, n)], 1)
    pts[:, 0] -= x_sensor
    return pts.astype(np.float32)


@pytest.mark.parametrize("model_wall", [6.0, 3.0])
def test_self_check_scores_past_forecasts_against_the_arriving_sweep(model_wall):
    """
    The self-check scores past forecasts against the arriving sweep.

    The world is a wall at x = 6.25 m; the stand-in network always forecasts an opaque
    wall voxel column at [model_wall, model_wall + 0.5) of its reference frame. When the
    sweep forecast 0.1 s earlier arrives, its rays through that density stop where they
    leave the column, while the past sweeps, on the same wall, predict it almost exactly:
    the running ratio says the forecast is worse than the past scans.
    """
    config = tiny_config(n_in=2, n_out=1)
    fc = Forecaster(WallModel(config, model_wall), config, self_check_rays=500, free_space="keep")
    assert Forecaster(WallModel(config, 6.0), config).self_check is None  # off by default
    speed = 2.0
    low, high = [], []
    for k in range(4):
        x = speed * 0.1 * k
        fc.add_frame(frame(0.1 * k, x=x, points=wall_scan(x, seed=k)))
        fc.run_self_check()
        fc.run_self_check()  # a forecast is scored once, however often this is called
        if k >= 1:
            fc.forecast()
        if k >= 2:  # the forecast of the previous frame is checked by this one
            subset = np.linspace(0, 2999, 500).round().astype(int)
            q = wall_scan(x, seed=k)[subset].astype(np.float64)
            r = np.linalg.norm(q, axis=1)
            # The column's faces in this sweep's frame: the forecast's reference frame is
            # the sensor 0.1 s earlier, speed * 0.1 behind. Each ray stops between them.
            faces = np.array([model_wall, model_wall + 0.5]) - speed * 0.1
            err = np.abs(r[:, None] * faces[None] / q[:, :1] - r[:, None])  # (rays, 2)
            inside = (q[:, 0] > faces[0]) & (q[:, 0] < faces[1])
            low.append(np.mean(np.where(inside, 0.0, err.min(axis=1))))
            high.append(np.mean(err.max(axis=1)))
    s = fc.self_check.summary()
    assert s["checks"] == 2 and s["window"] == 2
    assert s["horizon_s"] == pytest.approx(0.1)
    assert np.mean(low) <= s["model_l1"] <= np.mean(high), (s, low, high)
    assert s["baseline_l1"] < 0.05
    assert s["ratio"] > 5.0 and s["last_check_ms"] > 0


def test_self_check_yields_to_a_busy_forecaster_once_a_second():
    """
    While the next forecast computes or waits, one check per second of sensor time runs.

    Every 0.1 s sweep has a forecast due (horizon 0.1 s); with ``busy`` the first is
    scored, the next nine are dropped and counted, the one a second later is scored and
    the one after it dropped; not busy, every one is scored.
    """
    config = tiny_config(n_in=2, n_out=1)
    busy = Forecaster(WallModel(config, 6.0), config, self_check_rays=200, free_space="keep")
    idle = Forecaster(WallModel(config, 6.0), config, self_check_rays=200, free_space="keep")
    for k in range(14):
        x = 0.2 * k
        for fc, loaded in ((busy, True), (idle, False)):
            fc.add_frame(frame(0.1 * k, x=x, points=wall_scan(x, seed=k, n=600)))
            fc.run_self_check(busy=loaded)
            if k >= 1:
                fc.forecast()
    assert idle.self_check.summary()["checks"] == 12
    assert idle.self_check.summary()["skipped"] == 0
    s = busy.self_check.summary()
    assert (s["checks"], s["skipped"]) == (2, 10), s


def test_self_check_has_nothing_to_say_before_a_forecast_comes_due():
    config = tiny_config(n_in=2, n_out=2)
    fc = Forecaster(WallModel(config, 6.0), config, self_check_rays=100, free_space="keep")
    for k in range(2):
        fc.add_frame(frame(0.1 * k, points=wall_scan(0.0, seed=k)))
    fc.forecast()
    assert fc.run_self_check() is None  # the forecast waits for a sweep at 0.2 s
    s = fc.self_check.summary()
    assert s["checks"] == 0 and np.isnan(s["ratio"]) and np.isnan(s["model_l1"])
    with pytest.raises(ValueError, match="max_rays = 0"):
        SelfCheck(config, max_rays=0)


def test_self_check_forgets_waiting_forecasts_when_time_goes_backwards():
    config = tiny_config(n_in=2, n_out=1)
    fc = Forecaster(WallModel(config, 6.0), config, self_check_rays=100, free_space="keep")
    for k in range(2):
        fc.add_frame(frame(0.1 * k, points=wall_scan(0.0, seed=k)))
    fc.forecast()  # t0 = 0.1 s, waiting for the sweep at 0.2 s
    arriving = frame(0.2, points=wall_scan(0.0, seed=2))
    assert fc.add_frame(frame(0.05, points=wall_scan(0.0, seed=3))) == "reset"  # a bag looped
    assert fc.self_check.check(arriving) is None and fc.self_check.summary()["checks"] == 0


def test_self_check_scores_each_forecast_at_its_horizon_and_spaces_them():
    config = tiny_config(n_in=2, n_out=2)  # horizon 0.2 s
    fc = Forecaster(WallModel(config, 6.0), config, self_check_rays=100, free_space="keep")
    for k in range(6):
        fc.add_frame(frame(0.1 * k, points=wall_scan(0.0, seed=k)))
        if k >= 1:
            fc.forecast()
        fc.run_self_check()
    # Forecasts at t0 = 0.1 .. 0.5 s; the sweeps at t0 + 0.2 s came for 0.1, 0.2 and 0.3.
    s = fc.self_check.summary()
    assert s["checks"] == 3 and s["horizon_s"] == pytest.approx(0.2)
    # At most max_waiting forecasts wait, spread over the horizon: one per 0.2 s here.

    check = SelfCheck(config, max_rays=10, max_waiting=1)
    sigma = np.zeros((2, *config.grid.shape_zyx), np.float32)
    kept = [check.remember(int(t * 1e9), sigma, np.eye(4), np.zeros((1, 3)))
            for t in (0.1, 0.2, 0.3, 0.35, 0.5)]
    assert kept == [True, False, True, False, True]


def test_self_check_searches_a_dense_lidars_past_returns_thinned_evenly():
    """5 sweeps of a 128-beam LiDAR: the baseline's past returns kept at MAX_PAST_POINTS."""
    from occ_forecast_ros.online.self_check import MAX_PAST_POINTS

    config = tiny_config(n_in=2, n_out=2)
    check = SelfCheck(config, max_rays=10)
    past = np.arange(3 * 5 * 200_000, dtype=np.float32).reshape(-1, 3)
    sparse = past[:1000]
    sigma = np.zeros((2, *config.grid.shape_zyx), np.float32)
    assert check.remember(10**8, sigma, np.eye(4), past)
    assert check.remember(10**9, sigma, np.eye(4), sparse)
    dense_kept, sparse_kept = (w.past_points for w in check._waiting)
    assert len(dense_kept) == MAX_PAST_POINTS
    np.testing.assert_array_equal(dense_kept[[0, -1]], past[[0, -1]])  # spread over all
    np.testing.assert_array_equal(sparse_kept, sparse)  # a sparse LiDAR's as they are


def test_from_checkpoint_prepares_warms_up_and_names_what_is_wrong(tmp_path, config):
    from occ_forecast_ros.learning.checkpoint import CheckpointError, save_checkpoint
    from occ_forecast_ros.online.forecaster import ForecasterOptions

    torch.manual_seed(0)
    path = save_checkpoint(tmp_path / "tiny.pt", OccupancyNet(config), config)
    options = ForecasterOptions(device="cpu", precision="fp32", sensor="vlp16", max_rays=500,
                                max_history_frames=2, motion_model="stationary")
    fc = Forecaster.from_checkpoint(path, options)
    assert fc.checkpoint_path == path and fc.precision == "fp32" and fc.device.type == "cpu"
    assert fc.config == config and fc.motion_model == "stationary"
    assert fc.history_length == 0  # the warm-up ran on a history of its own
    assert fc._history.maxlen == config.horizon.n_input  # raised to what the model needs

    def batch_norms(model):
        return [m for m in model.modules() if isinstance(m, torch.nn.BatchNorm2d)]

    assert batch_norms(OccupancyNet(config)) and not batch_norms(fc.model)  # folded
    for k in range(3):
        fc.add_frame(frame(1.0 + 0.1 * k, x=0.5 * k))
    out = fc.forecast()
    assert out.sigma.shape[0] == config.horizon.n_output

    with pytest.raises(CheckpointError, match="does not exist"):
        Forecaster.from_checkpoint(tmp_path / "missing.pt", options)
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError, match="cannot load checkpoint"):
        Forecaster.from_checkpoint(garbage, options)
    with pytest.raises(ValueError, match="motion_model = 'teleport'"):
        Forecaster.from_checkpoint(path, ForecasterOptions(device="cpu", motion_model="teleport"))
    with pytest.raises(ValueError, match="precision = 'fp8'"):
        Forecaster.from_checkpoint(path, ForecasterOptions(device="cpu", precision="fp8"))
    if not torch.cuda.is_available():
        with pytest.raises(ValueError, match="CUDA is not available"):
            Forecaster.from_checkpoint(path, ForecasterOptions(device="cuda"))


@pytest.mark.parametrize("free_space", ["keep", "carve"])
def test_skipped_stages_leave_empty_scans_and_every_column_observed(config, net, free_space):
    fc = Forecaster(net, config, sensor="vlp16", max_rays=500, free_space=free_space)
    for k in range(3):
        fc.add_frame(frame(1.0 + 0.1 * k))
    full = fc.forecast()
    lean = fc.forecast(render_future=False, visibility=False)
    assert "render" in full.timings_ms and "render" not in lean.timings_ms
    # Carving needs the t0 sweep traced whether or not the BEV mask is wanted.
    assert ("visibility" in lean.timings_ms) == (free_space == "carve")
    assert all(len(p) == 0 for p in lean.future_points) and any(len(p) for p in full.future_points)
    assert lean.observed_columns.all() and not full.observed_columns.all()
    np.testing.assert_array_equal(lean.probability, full.probability)
