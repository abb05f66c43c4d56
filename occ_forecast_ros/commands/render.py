"""
`occ-forecast render`: novel views of the forecast made at one sweep of a bag.

For each future step: a LiDAR model's rendered scan (``--sensor``; PCD and a picture) and
a pinhole camera's dense depth image (``--camera``; PNG, raw float32 .npy, the pixels'
status and the back-projected cloud), from the vehicle's own future LiDAR poses or from
viewpoints it did not drive (``--pose``, ``--trajectory``). The library is
online/novel_views.py; docs/renderer.md "Novel views" describes the options and outputs.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from . import add_log_arguments, add_rendering_arguments, log_options

DEFAULT_FOV_DEG = 90.0
BAG_NAME = "render.mcap"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--checkpoint", type=Path, required=True,
                        help="model checkpoint (model.pt / checkpoint.pt)")
    parser.add_argument("bag", help="the bag (file or rosbag2 folder)")
    parser.add_argument("--at", required=True, metavar="SWEEP_OR_STAMP",
                        help="the sweep to forecast from (t0): its index among the bag's posed "
                             "sweeps (0 = the first), or its stamp in integer nanoseconds")
    parser.add_argument("--out", required=True, type=Path, help="output folder")
    parser.add_argument("--sensor", action="append", default=[], metavar="NAME",
                        help="render this LiDAR model's scan (vlp16, hdl64e, os1-128, ...; "
                             "repeatable): <name>_t<k>.pcd and .png")
    parser.add_argument("--camera", metavar="WIDTHxHEIGHT",
                        help="render a pinhole camera's depth image: camera_t<k>_depth.png, "
                             "_depth.npy (float32 m), _status.npy, _cloud.pcd")
    parser.add_argument("--fov", type=float, default=None, metavar="DEG",
                        help=f"the camera's horizontal field of view (default "
                             f"{DEFAULT_FOV_DEG:g} deg)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--pose", metavar="X,Y,Z,YAW[,PITCH]",
                       help="one viewpoint for every step, in the forecast's reference frame "
                            "(the grid's frame at t0: x forward, y left, z up from the road; "
                            "metres; yaw left-positive, pitch down-positive, degrees)")
    where.add_argument("--trajectory", type=Path, metavar="FILE",
                       help="a viewpoint per step, or per time with interpolation (header "
                            "line: x y z yaw [pitch] [t])")
    add_rendering_arguments(parser)
    parser.add_argument("--bag-out", action="store_true",
                        help=f"also write every rendered cloud into {BAG_NAME} in --out "
                             "(world frame, stamped at its future time)")
    parser.add_argument("--device", default="auto", help="auto, cpu, cuda, ...")
    add_log_arguments(parser)


def run(args: argparse.Namespace) -> int:
    from .. import sensors
    from ..core.camera import PinholeCamera
    from ..core.views import ESCAPED, OUTSIDE, SURFACE
    from ..errors import UsageError
    from ..evaluation.view_plots import plot_cloud_bev, plot_depth_image
    from ..io.scans import write_pcd
    from ..io.viewpoints import parse_pose, read_trajectory
    from ..online import novel_views as nv
    from ..online.forecaster import Forecaster, ForecasterOptions

    if not args.sensor and args.camera is None:
        raise UsageError("nothing to render: give --sensor NAME and/or --camera WIDTHxHEIGHT")
    if args.fov is not None and args.camera is None:
        raise UsageError("--fov is the camera's field of view: give --camera WIDTHxHEIGHT too")
    camera = (PinholeCamera.from_text(args.camera, DEFAULT_FOV_DEG if args.fov is None
                                      else args.fov) if args.camera else None)
    models = [sensors.get_sensor(name) for name in args.sensor]
    pose = parse_pose(args.pose) if args.pose else None
    at = nv.parse_at(args.at)
    log = log_options(args)

    forecaster = Forecaster.from_checkpoint(args.checkpoint, ForecasterOptions(
        device=args.device, depth_estimate=args.depth_estimate, free_space=args.free_space,
        warm_up=False))
    result = nv.forecast_at(forecaster, args.bag, at, log)
    fc, grid = result.forecast, forecaster.config.grid
    times = fc.times_s
    if pose is not None:
        T_views, source = np.repeat(pose[None], len(times), axis=0), f"--pose {args.pose}"
    elif args.trajectory is not None:
        T_views, source = read_trajectory(args.trajectory, times), str(args.trajectory)
    else:
        T_views = result.T_ref_future
        source = f"the vehicle's future LiDAR poses ({result.future_poses})"
    print(result.log_note)
    print(f"forecast at sweep {result.sweep_index} of {result.n_sweeps} ({fc.stamp_ns} ns); "
          f"viewpoints: {source}")
    args.out.mkdir(parents=True, exist_ok=True)
    summary = {"bag": str(result.bag), "checkpoint": str(args.checkpoint),
               "sweep_index": result.sweep_index, "stamp_ns": fc.stamp_ns,
               "reference_frame": grid.frame, "T_world_ref": fc.T_world_ref.tolist(),
               "times_s": list(times), "viewpoints": source,
               "poses": [nv.pose_numbers(T) for T in T_views],
               "depth_estimate": args.depth_estimate, "free_space": args.free_space,
               "sensors": {}, "camera": None}
    clouds: dict[str, list[np.ndarray]] = {}

    for model in models:
        rendered = nv.render_sensor(forecaster, fc, model, T_views)
        files = []
        for k, t in enumerate(times):
            stem = args.out / f"{model.name}_t{k + 1}"
            write_pcd(stem.with_suffix(".pcd"), rendered.points[k],
                      {"range": rendered.ranges[k]})
            plot_cloud_bev(rendered.points[k], grid, stem.with_suffix(".png"),
                           f"{model.name}, forecast +{t:g} s", viewpoint=T_views[k])
            files.append(stem.name)
            c = rendered.counts[k]
            print(f"  +{t:g} s {model.name}: {c['returns']} of {c['rays']} rays return, "
                  f"{c['escaped']} escaped the grid -> {stem}.pcd, .png")
            note = nv.outside_note(T_views[k], grid, c["outside"], c["rays"])
            if note:
                print(f"  +{t:g} s {model.name}: {note}")
        clouds[f"/render/{model.name}/points"] = rendered.points
        summary["sensors"][model.name] = {"files": files, "counts": rendered.counts}

    if camera is not None:
        cam = nv.render_camera(forecaster, fc, camera, T_views)
        surface = cam.status == SURFACE
        vmax = float(cam.depth[surface].max()) if surface.any() else 1.0
        steps, cloud_points = [], []
        for k, t in enumerate(times):
            stem = args.out / f"camera_t{k + 1}"
            np.save(f"{stem}_depth.npy", cam.depth[k])
            np.save(f"{stem}_status.npy", cam.status[k])
            points, depth = cam.cloud(k)
            write_pcd(f"{stem}_cloud.pcd", points, {"range": depth})
            p = summary["poses"][k]
            plot_depth_image(cam.depth[k], cam.status[k], f"{stem}_depth.png",
                             f"depth +{t:g} s, camera at ({p['x']:.1f}, {p['y']:.1f}, "
                             f"{p['z']:.1f}) m, yaw {p['yaw']:.0f}, pitch {p['pitch']:.0f} deg",
                             vmax=vmax)
            codes = (("surface", SURFACE), ("escaped", ESCAPED), ("outside", OUTSIDE))
            counts = {name: int((cam.status[k] == code).sum()) for name, code in codes}
            steps.append(counts)
            cloud_points.append(points)
            n = camera.width * camera.height
            print(f"  +{t:g} s camera: {counts['surface']} of {n} pixels on a surface, "
                  f"{counts['escaped']} escaped, {counts['outside']} never enter the grid -> "
                  f"{stem}_depth.png, _depth.npy, _status.npy, _cloud.pcd")
            note = nv.outside_note(T_views[k], grid, counts["outside"], n)
            if note:
                print(f"  +{t:g} s camera: {note}")
        clouds["/render/camera/points"] = cloud_points
        summary["camera"] = {"width": camera.width, "height": camera.height,
                             "fov_deg": camera.fov_deg, "focal_px": camera.focal_px,
                             "counts": steps}

    if args.bag_out:
        _write_bag(args.out / BAG_NAME, fc, clouds, log.odom_frame)
        print(f"wrote {args.out / BAG_NAME}")
    (args.out / "render.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(f"wrote {args.out / 'render.json'}")
    return 0


def _write_bag(path: Path, fc, clouds: dict[str, list[np.ndarray]], frame_id: str) -> None:
    """Every step's clouds in the world frame, each stamped at its future time."""
    from ..io.bags import BagWriter
    from ..io.transforms import transform_points

    offsets = [int(round(t * 1e9)) for t in fc.times_s]
    with BagWriter(path, overwrite=True) as bag:
        for topic, per_step in clouds.items():
            for offset, points in zip(offsets, per_step):
                world = transform_points(fc.T_world_ref, points).astype(np.float32)
                bag.write_cloud(topic, fc.stamp_ns + offset, frame_id, {"xyz": world})
