"""
Novel views of a forecast: pinhole depth images, LiDAR models by name, viewpoints.

The depth of a hand-built wall is checked per pixel against its closed form, through the
Forecaster and the renderer the node's future scans use; cameras outside the grid and
looking away give NaN and say so; `occ-forecast render` runs end to end on a small bag,
and every bad input it handles is checked for the message its user sees.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
import torch

from helpers.bags import write_street_bag
from helpers.checkpoints import make_checkpoint
from helpers.configs import tiny_config
from helpers.images import image_is_blank
from occ_forecast_ros import sensors
from occ_forecast_ros.cli import main as cli_main
from occ_forecast_ros.config import Config, GridConfig
from occ_forecast_ros.core import views
from occ_forecast_ros.core.camera import CameraError, PinholeCamera
from occ_forecast_ros.io.frames import Frame
from occ_forecast_ros.io.scans import read_scan
from occ_forecast_ros.io.viewpoints import (ViewpointError, parse_pose, read_trajectory,
                                            view_pose)
from occ_forecast_ros.online import novel_views as nv
from occ_forecast_ros.online.forecaster import Forecaster

# x -2..6, y and z -4..4 m, 0.25 m voxels; the wall fills x >= 3 m (voxel face 20).
GRID = GridConfig((-2.0, 6.0), (-4.0, 4.0), (-4.0, 4.0), 0.25)
WALL_X = 3.0
WALL_SIGMA = 20.0  # per voxel length: the median lies ln 2 / 20 voxel lengths behind the face
MEDIAN_BEHIND_M = math.log(2.0) / WALL_SIGMA * GRID.voxel_size


class WallModel(torch.nn.Module):
    """A stand-in network: constant density WALL_SIGMA in x >= WALL_X at every future time."""

    def __init__(self, config: Config):
        super().__init__()
        z, y, x = config.grid.shape_zyx
        sigma = torch.zeros(1, config.horizon.n_output, z, y, x)
        sigma[..., int(round((WALL_X - GRID.x_range[0]) / GRID.voxel_size)):] = WALL_SIGMA
        self.register_buffer("sigma", sigma)

    def forward(self, occupancy: torch.Tensor) -> torch.Tensor:
        return self.sigma.expand(occupancy.shape[0], -1, -1, -1, -1)


@pytest.fixture(scope="module")
def wall():
    """Return a Forecaster of the wall, its density kept as it is, and its forecast at t0."""
    config = tiny_config(grid=GRID, n_in=3, n_out=2, period=0.1)
    fc = Forecaster(WallModel(config), config, "cpu", free_space="keep")
    points = np.array([[1.0, 0.0, 0.0]] * 200, np.float32)
    for k in range(3):
        fc.add_frame(Frame(int(k * 1e8), points, np.eye(4), frame_id="lidar"))
    return fc, fc.forecast(render_future=False, visibility=False)


def wall_range(origin_x: float, directions: np.ndarray) -> np.ndarray:
    """Return the distance along each ray to the face x = WALL_X, plus the median's offset."""
    return (WALL_X - origin_x) / directions[:, 0] + MEDIAN_BEHIND_M


def test_wall_depth_image_is_exact_per_pixel(wall):
    forecaster, fc = wall
    camera = PinholeCamera(16, 12, 60.0)
    poses = np.stack([view_pose(0.0, 0.5, -0.3, 0.0), view_pose(1.0, -1.0, 0.4, 0.0)])
    result = nv.render_camera(forecaster, fc, camera, poses)
    assert result.depth.shape == (2, 12, 16) and result.depth.dtype == np.float32
    assert (result.status == views.SURFACE).all()
    for k, x0 in enumerate((0.0, 1.0)):
        expected = camera.image(wall_range(x0, camera.directions()))
        np.testing.assert_allclose(result.depth[k], expected, atol=2e-4, rtol=0)
        # Back-projected: every pixel's point lies MEDIAN_BEHIND_M along its ray past the face.
        along = camera.image(camera.directions()[:, 0]) * MEDIAN_BEHIND_M
        np.testing.assert_allclose(result.points[k][..., 0], WALL_X + along, atol=2e-4)
    points, depth = result.cloud(1)
    assert points.shape == (12 * 16, 3) and len(depth) == 12 * 16


def test_camera_pixel_conventions():
    camera = PinholeCamera(4, 2, 90.0)
    assert camera.focal_px == pytest.approx(2.0)
    d = camera.image(camera.directions().T).T  # (W, H, 3) -> index [u, v]
    top_left, bottom_right = d[0, 0], d[-1, -1]
    assert top_left[1] > 0 and top_left[2] > 0  # left and up
    assert bottom_right[1] < 0 and bottom_right[2] < 0
    np.testing.assert_allclose(np.linalg.norm(camera.directions(), axis=1), 1.0)
    assert camera.vertical_fov_deg == pytest.approx(math.degrees(2 * math.atan(0.5)))


def test_view_pose_yaw_left_and_pitch_down():
    left = view_pose(1.0, 2.0, 3.0, 90.0)
    np.testing.assert_allclose(left[:3, 0], [0.0, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(left[:3, 3], [1.0, 2.0, 3.0])
    down = view_pose(0.0, 0.0, 0.0, 0.0, 30.0)
    np.testing.assert_allclose(down[:3, 0], [math.cos(math.pi / 6), 0, -0.5], atol=1e-12)
    assert nv.pose_numbers(view_pose(1, 2, 3, -40, 12)) == pytest.approx(
        {"x": 1, "y": 2, "z": 3, "yaw": -40, "pitch": 12})


def test_camera_outside_the_grid_looking_in_measures_from_the_camera(wall):
    forecaster, fc = wall
    camera = PinholeCamera(20, 4, 120.0)
    result = nv.render_camera(forecaster, fc, camera, np.stack([view_pose(-10.0, 0, 0, 0)] * 2))
    status = result.status[0].reshape(-1)
    d = camera.directions()
    slope = np.abs(d[:, 1] / d[:, 0])
    misses = slope * 8.0 > 4.0  # beside the grid's y edges at x = -2 m
    hits = slope * 13.0 <= 4.0  # inside them still at the wall, x = 3 m
    assert misses.any() and hits.any()
    np.testing.assert_array_equal(status == views.OUTSIDE, misses)
    np.testing.assert_array_equal(status == views.SURFACE, hits)
    depth = result.depth[0].reshape(-1)
    assert np.isnan(depth[misses]).all()
    np.testing.assert_allclose(depth[hits], wall_range(-10.0, d[hits]), atol=5e-4)
    n_out = int(misses.sum())
    assert nv.outside_note(result.T_ref_views[0], GRID, n_out, 80) == (
        f"the viewpoint at (-10.00, 0.00, 0.00) m lies outside the grid (x -2..6, y -4..4, "
        f"z -4..4 m): {n_out} of 80 rays ({100 * n_out / 80:.1f} %) never enter the grid; "
        "their depth is NaN")


def test_camera_looking_away_from_the_grid_is_nan_not_a_crash(wall):
    forecaster, fc = wall
    camera = PinholeCamera(8, 6, 60.0)
    result = nv.render_camera(forecaster, fc, camera, np.stack([view_pose(-10.0, 0, 0, 180)] * 2))
    assert np.isnan(result.depth).all() and (result.status == views.OUTSIDE).all()
    assert result.cloud(0)[0].shape == (0, 3)
    assert nv.outside_note(result.T_ref_views[0], GRID, 48, 48).endswith(
        "lies outside the grid (x -2..6, y -4..4, z -4..4 m): no ray enters the grid (it "
        "looks away from it); their depth is NaN")


def test_rays_that_escape_are_marked_not_surfaces(wall):
    forecaster, fc = wall
    camera = PinholeCamera(8, 6, 60.0)
    result = nv.render_camera(forecaster, fc, camera, np.stack([view_pose(0.0, 0, 0, 180)] * 2))
    assert (result.status == views.ESCAPED).all()  # away from the wall, out of the grid's back
    # The median of a ray whose mass all escapes is where it leaves the grid: x = -2 m.
    np.testing.assert_allclose(result.points[0][..., 0], -2.0, atol=1e-4)
    assert result.cloud(0)[0].shape == (0, 3)


@pytest.mark.parametrize("name", ["vlp16", "HDL-64E", "os1_128"])
def test_sensors_by_name_render_their_own_pattern(wall, name):
    forecaster, fc = wall
    model = sensors.get_sensor(name)
    poses = np.stack([view_pose(0.0, 0.0, 0.0, 0.0)] * 2)
    result = nv.render_sensor(forecaster, fc, model, poses)
    counts = result.counts[0]
    assert counts["rays"] == model.n_rays
    assert counts["returns"] > 0 and counts["escaped"] > 0  # the wall ahead, nothing behind
    assert counts["returns"] + counts["escaped"] + counts["outside"] + counts["out_of_range"] \
        == model.n_rays
    np.testing.assert_allclose(result.points[0][:, 0], WALL_X, atol=0.01)


def test_pose_text_errors():
    np.testing.assert_allclose(parse_pose("1, 2,3,0")[:3, 3], [1, 2, 3])
    for text, message in [
        ("1,2,3", "--pose '1,2,3': expected x,y,z,yaw[,pitch] (metres, degrees), got 3 values"),
        ("1,2,a,0", "--pose '1,2,a,0': z = 'a' is not a finite number"),
        ("1,2,3,0,95", "pitch 95 deg is outside [-90, 90] deg"),
    ]:
        with pytest.raises(ViewpointError) as err:
            parse_pose(text)
        assert str(err.value) == message


def test_camera_option_errors():
    assert PinholeCamera.from_text("64x48", 70) == PinholeCamera(64, 48, 70.0)
    for size, fov, message in [
        ("64*48", 90, "--camera '64*48': expected WIDTHxHEIGHT in pixels, e.g. 640x480"),
        ("0x48", 90, "--camera 0x48: width and height must be whole numbers >= 1"),
        ("64x48", 180, "--fov 180: the horizontal field of view must be in [1, 170] degrees"),
    ]:
        with pytest.raises(CameraError) as err:
            PinholeCamera.from_text(size, fov)
        assert str(err.value) == message


def test_trajectory_one_pose_per_step(tmp_path):
    path = tmp_path / "views.txt"
    path.write_text("# a camera moving left\nx, y, z, yaw, pitch\n1, 2, 1.5, 10, 5\n"
                    "1, 3, 1.5, 20, 5  # second step\n")
    poses = read_trajectory(path, [0.2, 0.4])
    np.testing.assert_allclose(poses[1], view_pose(1, 3, 1.5, 20, 5))


def test_trajectory_interpolated_in_time(tmp_path):
    path = tmp_path / "views.txt"
    path.write_text("t yaw x y z\n0 0 0 0 1\n1.0 40 10 -5 1\n")
    poses = read_trajectory(path, [0.25, 0.5])
    np.testing.assert_allclose(poses[0], view_pose(2.5, -1.25, 1, 10, 0))
    np.testing.assert_allclose(poses[1], view_pose(5.0, -2.5, 1, 20, 0))


@pytest.mark.parametrize("text, message", [
    ("", "{p}: empty trajectory file (expected a header line naming the columns x y z yaw "
         "[pitch] [t])"),
    ("x y z roll\n", "{p}:1: unknown column 'roll' in the header (columns: x y z yaw pitch t)"),
    ("x y z\n", "{p}:1: the header has no column yaw (it needs x y z yaw, optionally pitch "
                "and t)"),
    ("x y z yaw x\n", "{p}:1: a column is named twice in the header"),
    ("x y z yaw\n1 2 3\n", "{p}:2: 3 values, the header names 4 (x y z yaw)"),
    ("x y z yaw\n1 2 3 nan\n", "{p}:2: yaw = 'nan' is not a finite number"),
    ("x y z yaw pitch\n1 2 3 0 91\n", "{p}:2: pitch 91 deg is outside [-90, 90] deg"),
    ("x y z yaw\n1 2 3 0\n", "{p}: 1 poses without a t column; the forecast has 2 future "
                             "steps, one pose each (or add a t column to interpolate)"),
    ("t x y z yaw\n0 1 2 3 0\n0 1 2 3 0\n", "{p}:3: t = 0 s does not increase (the row "
                                            "before has 0 s)"),
    ("t x y z yaw\n0 1 2 3 0\n0.3 1 2 3 0\n", "{p}: the future step at t = 0.4 s lies "
                                              "outside the trajectory's times 0 .. 0.3 s"),
])
def test_trajectory_errors(tmp_path, text, message):
    path = tmp_path / "views.txt"
    path.write_text(text)
    with pytest.raises(ViewpointError) as err:
        read_trajectory(path, [0.2, 0.4])
    assert str(err.value) == message.format(p=path)


def test_missing_trajectory_file(tmp_path):
    with pytest.raises(ViewpointError, match="no such trajectory file"):
        read_trajectory(tmp_path / "none.txt", [0.2])


# ---------------------------------------------------------------- the command, end to end

@pytest.fixture(scope="module")
def drive(tmp_path_factory):
    """Write a 10-sweep street bag and an untrained checkpoint (3 in / 2 out at 0.1 s)."""
    folder = tmp_path_factory.mktemp("render")
    stamps = write_street_bag(folder / "street.mcap", n_frames=10)
    return folder / "street.mcap", make_checkpoint(folder / "model.pt"), stamps


@pytest.fixture(scope="module")
def rendered(drive, tmp_path_factory):
    bag, checkpoint, stamps = drive
    out = tmp_path_factory.mktemp("out")
    argv = ["render", "--checkpoint", str(checkpoint), str(bag), "--at", str(stamps[6]),
            "--out", str(out), "--sensor", "vlp32c", "--camera", "24x16", "--fov", "100",
            "--pose", "0,1,1.5,20,10", "--bag-out", "--device", "cpu"]
    assert cli_main(argv) == 0
    return out, stamps


def test_render_command_writes_every_output(rendered):
    out, stamps = rendered
    summary = json.loads((out / "render.json").read_text())
    assert summary["sweep_index"] == 6 and summary["stamp_ns"] == stamps[6]
    assert summary["poses"][0] == pytest.approx({"x": 0, "y": 1, "z": 1.5, "yaw": 20,
                                                 "pitch": 10})
    assert summary["camera"]["width"] == 24 and summary["camera"]["fov_deg"] == 100
    for k in (1, 2):
        depth = np.load(out / f"camera_t{k}_depth.npy")
        status = np.load(out / f"camera_t{k}_status.npy")
        assert depth.shape == status.shape == (16, 24) and depth.dtype == np.float32
        assert np.isnan(depth[status == views.OUTSIDE]).all()
        assert np.isfinite(depth[status != views.OUTSIDE]).all()
        cloud, fields = read_scan(out / f"camera_t{k}_cloud.pcd")
        assert len(cloud) == int((status == views.SURFACE).sum()) == len(fields["range"])
        scan, _ = read_scan(out / f"vlp32c_t{k}.pcd")
        assert len(scan) == summary["sensors"]["vlp32c"]["counts"][k - 1]["returns"] > 0
        for picture in (f"camera_t{k}_depth.png", f"vlp32c_t{k}.png"):
            assert not image_is_blank(out / picture)
    from occ_forecast_ros.io.bags import BagReader
    topics = BagReader(out / "render.mcap", cloud_topic="/render/camera/points",
                       require_odometry=False).topics()
    assert topics["/render/vlp32c/points"][1] == 2 and topics["/render/camera/points"][1] == 2


def test_render_by_sweep_index_with_the_vehicles_own_poses(drive, tmp_path, capsys):
    bag, checkpoint, stamps = drive
    argv = ["render", "--checkpoint", str(checkpoint), str(bag), "--at", "9", "--out",
            str(tmp_path), "--sensor", "vlp16", "--device", "cpu"]
    assert cli_main(argv) == 0
    text = capsys.readouterr().out
    # The last sweep has no logged future: the motion model extrapolates the poses.
    assert (f"forecast at sweep 9 of 10 ({stamps[9]} ns); viewpoints: the vehicle's future "
            "LiDAR poses (constant_velocity)") in text
    summary = json.loads((tmp_path / "render.json").read_text())
    assert summary["poses"][0]["x"] == pytest.approx(0.5, abs=1e-6)  # 5 m/s, 0.1 s ahead


@pytest.mark.parametrize("extra, message", [
    ([], "nothing to render: give --sensor NAME and/or --camera WIDTHxHEIGHT"),
    (["--sensor", "vlp16", "--fov", "60"],
     "--fov is the camera's field of view: give --camera WIDTHxHEIGHT too"),
    (["--sensor", "hdl16"], f"unknown sensor 'hdl16' (known: {', '.join(sensors.SENSOR_NAMES)})"),
    (["--camera", "10x10", "--pose", "1,2"],
     "--pose '1,2': expected x,y,z,yaw[,pitch] (metres, degrees), got 2 values"),
])
def test_render_option_errors(drive, tmp_path, capsys, extra, message):
    bag, checkpoint, _ = drive
    argv = ["render", "--checkpoint", str(checkpoint), str(bag), "--at", "5", "--out",
            str(tmp_path), *extra]
    assert cli_main(argv) == 2
    assert capsys.readouterr().err == f"occ-forecast render: error: {message}\n"


def test_render_at_errors_name_the_valid_range(drive, tmp_path, capsys):
    bag, checkpoint, stamps = drive
    first, last = stamps[0], stamps[-1]
    cases = [
        ("1.5", "--at '1.5': expected a sweep index or an integer stamp in nanoseconds"),
        ("10", f"--at 10: neither a sweep index of {bag} (0..9) nor the stamp of one of its "
               f"sweeps ({first}..{last} ns, within 0.03 s)"),
        ("1", f"--at 1: sweep 1 ({stamps[1]} ns) of {bag} has too little history for a "
              f"forecast: the model takes 3 sweeps 0.1 s apart (within 0.03 s); sweeps 2..9 "
              f"have it (stamps {stamps[2]}..{last} ns)"),
    ]
    for at, message in cases:
        argv = ["render", "--checkpoint", str(drive[1]), str(bag), "--at", at, "--out",
                str(tmp_path), "--sensor", "vlp16", "--device", "cpu"]
        assert cli_main(argv) == 2
        assert capsys.readouterr().err == f"occ-forecast render: error: {message}\n"


def test_render_from_a_trajectory_file(drive, tmp_path):
    bag, checkpoint, _ = drive
    path = tmp_path / "views.csv"
    path.write_text("t, x, y, z, yaw\n0, 0, 0, 1, 0\n0.2, 2, -2, 1, -90\n")
    argv = ["render", "--checkpoint", str(checkpoint), str(bag), "--at", "4", "--out",
            str(tmp_path / "out"), "--camera", "8x6", "--trajectory", str(path),
            "--device", "cpu"]
    assert cli_main(argv) == 0
    summary = json.loads((tmp_path / "out" / "render.json").read_text())
    assert summary["viewpoints"] == str(path)
    assert summary["poses"][0] == pytest.approx({"x": 1, "y": -1, "z": 1, "yaw": -45,
                                                 "pitch": 0})
    assert summary["poses"][1] == pytest.approx({"x": 2, "y": -2, "z": 1, "yaw": -90,
                                                 "pitch": 0})
