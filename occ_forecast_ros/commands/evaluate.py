"""
`occ-forecast evaluate`: the paper's metrics for a checkpoint and the baselines.

The library is evaluate.py.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import add_log_arguments, add_rendering_arguments, log_options
from ..choices import BACKENDS, PRECISIONS
from ..evaluation.evaluate import POSE_MODES
from ..evaluation.workers import MAX_AUTO_WORKERS
from ..evaluation.forecasts import SURFACES
from ..evaluation.metrics import PROTOCOLS


def add_arguments(parser: argparse.ArgumentParser) -> None:
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--checkpoint", type=Path, help="model checkpoint (model.pt / checkpoint.pt)")
    what.add_argument("--baseline-only", action="store_true",
                      help="score only the two ray-tracing baselines (needs --preset or --config)")
    cfg = parser.add_mutually_exclusive_group()
    cfg.add_argument("--preset", default=None,
                     help="preset the checkpoint must match (grid, horizon), or the baseline's")
    cfg.add_argument("--config", default=None, help="YAML config, as --preset")
    parser.add_argument("--out", required=True, type=Path, help="output folder")
    parser.add_argument("bags", nargs="+", help="bags or folders of bags")
    parser.add_argument("--protocol", choices=PROTOCOLS, default="paper",
                        help="paper: the authors' per-frame averaging (default); pooled: "
                             "rays pooled per horizon (docs/evaluation.md 'Evaluation protocols')")
    parser.add_argument("--poses", choices=POSE_MODES, default="gt",
                        help="future ego poses, for every method: from the log (gt) or "
                             "extrapolated at constant velocity")
    add_rendering_arguments(parser)
    parser.add_argument("--no-past-returns", action="store_true",
                        help="leave out the 'model + past returns' row: the model's depth "
                             "where the past returns around a ray disagree, their range where "
                             "they lie on one surface (docs/evaluation.md 'The past returns as "
                             "a prior')")
    parser.add_argument("--stride", type=int, default=1, help="use every N-th sample window")
    parser.add_argument("--max-samples", type=int, default=0, help="stop after N samples")
    parser.add_argument("--plots", type=int, default=3, help="samples to plot (PNG)")
    parser.add_argument("--device", default="auto", help="auto, cpu, cuda, ...")
    parser.add_argument("--backend", choices=BACKENDS, default="torch",
                        help="the network's inference engine on the CPU: torch (default: "
                             "the model as trained, the same figures on every machine), "
                             "openvino, onnxruntime, or auto (the fastest measured here, "
                             "as the node picks it)")
    parser.add_argument("--precision", choices=PRECISIONS, default="fp32",
                        help="the network's arithmetic: fp32 (default), bf16 (where the CPU "
                             "has it), int8 (openvino: calibrated on --calibration-bag, else the "
                             "int8 network beside the checkpoint, occ-forecast quantize) or "
                             "auto")
    parser.add_argument("--calibration-bag", action="append", default=[], metavar="BAG",
                        help="int8: calibrate on a few samples of this bag (repeatable; "
                             "best a drive not evaluated)")
    parser.add_argument("--breakdown", action="store_true",
                        help="also bin every method's per-ray L1 by range, surface, grazing "
                             "rays, gaps and occlusion: breakdown.md, breakdown.json and "
                             "breakdown_*.png in --out")
    parser.add_argument("--forecasts", action="append", default=[], metavar="[NAME=]PATH",
                        help="also score another method's point-cloud forecasts (a rosbag2 or a "
                             "folder, docs/forecasts.md) on the same rays, as NAME (default "
                             "forecasts); repeatable")
    parser.add_argument("--min-confidence", type=float, default=None, metavar="C",
                        help="drop forecast points whose confidence field is below C before "
                             "the fit (the paper filters at 0.05)")
    parser.add_argument("--surface", choices=SURFACES, default="nearest-angle",
                        help="how a forecast cloud gives a depth per query ray: the range of "
                             "the point nearest in angle (the authors' interpolation; default) "
                             "or a range-image mesh")
    parser.add_argument("--by-class", action="store_true",
                        help="also score every method on the rays of each class (pedestrians, "
                             "vehicles, all foreground, background) from the bags' labels "
                             "(simulator ground truth or a class_group cloud field): tables "
                             "in metrics.md, \"by_class\" in metrics.json")
    parser.add_argument("--workers", type=int, default=0, metavar="N",
                        help="score the samples in N processes of one thread each; 0 "
                             "(default): one per core, at most "
                             f"{MAX_AUTO_WORKERS}; 1: in this process on every core (the "
                             "network's figures then differ in the tenth digit)")
    parser.add_argument("--no-progress", action="store_true")
    add_log_arguments(parser)


def run(args: argparse.Namespace) -> int:
    import torch

    from ..learning.checkpoint import check_compatible, load_checkpoint
    from ..config import ConfigError, load_config
    from ..device import resolve_device
    from ..core import engines, int8_cache
    from ..errors import UsageError
    from ..evaluation.evaluate import evaluate
    from ..learning.model import fuse_for_inference, prepare_for_inference

    wanted = load_config(args.config or args.preset) if args.preset or args.config else None
    model = None
    if args.checkpoint is not None:
        loaded = load_checkpoint(args.checkpoint)
        config, model = loaded.config, loaded.model
        if wanted is not None:
            check_compatible(config, wanted, source=args.checkpoint)
    elif wanted is None:
        raise ConfigError("--baseline-only needs --preset NAME or --config YAML")
    else:
        config = wanted
    device = resolve_device(args.device)
    selection = None
    if model is not None:
        if args.backend != "torch" or args.precision != "fp32":
            # The inference form the node runs (BN folded; channels_last on the CPU), then
            # the engine: auto = the fastest measured on this machine. The default, torch
            # fp32 as trained, keeps every figure reproducible from machine to machine.
            with torch.inference_mode():
                model = (prepare_for_inference(model) if device.type == "cpu"
                         else fuse_for_inference(model)).to(device)
        calibration = (engines.calibration_inputs(args.calibration_bag, config)
                       if args.calibration_bag else None)
        saved = None
        if int8_cache.saved_int8_applies(args.backend, args.precision, device, calibration):
            engine, note = int8_cache.load_beside(args.checkpoint, torch.get_num_threads())
            saved = (engine, note) if engine is not None else None
            if note and engine is None:
                print(f"warning: {note}", file=sys.stderr, flush=True)
        selection = engines.select_engine(model, engines.example_input(config, device),
                                          args.backend, args.precision,
                                          threads=torch.get_num_threads(),
                                          calibration=calibration, saved_int8=saved)
        print(f"network: {selection.backend} {selection.precision} ({selection.reason}"
              f"{'; ' + selection.times_text() if selection.times_ms else ''}); CPU: "
              f"{selection.cpu.summary()}", file=sys.stderr, flush=True)
    methods = None
    if args.forecasts:
        from ..evaluation.forecasts import forecast_predictors
        from ..evaluation.predictors import predictors_for

        methods = predictors_for(config, model, device, args.depth_estimate, args.free_space,
                                 past_returns=not args.no_past_returns,
                                 engine=selection.engine if selection is not None else None)
        methods += forecast_predictors(args.forecasts, config.horizon, args.odom_frame,
                                       args.min_confidence, args.surface)
    elif args.min_confidence is not None:
        raise UsageError("--min-confidence filters the points of --forecasts; none given")
    report = evaluate(args.bags, config, args.out, model, protocol=args.protocol,
                      poses=args.poses, stride=args.stride, max_samples=args.max_samples,
                      n_plots=args.plots, device=device, engine=selection,
                      progress=not args.no_progress, depth_estimate=args.depth_estimate,
                      free_space=args.free_space, log=log_options(args),
                      breakdown=args.breakdown, methods=methods,
                      past_returns=not args.no_past_returns, by_class=args.by_class,
                      workers=args.workers)
    print(report["table"])
    print(f"wrote {args.out / 'metrics.json'} and {args.out / 'metrics.md'}")
    if args.breakdown:
        print(f"wrote {args.out / 'breakdown.json'} and {args.out / 'breakdown.md'}")
    return 0
