"""`occ-forecast train`: fit the occupancy network to rosbags (the library is train.py)."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from . import add_log_arguments, log_options
from ..choices import AMP_MODES
from ..config import LOSSES


def add_arguments(parser: argparse.ArgumentParser) -> None:
    src = parser.add_mutually_exclusive_group()
    src.add_argument("--preset", default=None, help="named preset (default cpu-1s)")
    src.add_argument("--config", default=None, help="YAML config (Config.save_yaml format)")
    parser.add_argument("--out", required=True, type=Path, help="output folder")
    parser.add_argument("bags", nargs="+",
                        help="bags (mcap/db3 file, rosbag2 folder, ROS1 .bag) or folders of bags")
    val = parser.add_mutually_exclusive_group()
    val.add_argument("--val-bags", nargs="+", default=None, help="bags held out for validation")
    val.add_argument("--val-fraction", type=float, default=None,
                     help="hold out the last fraction of every bag's time line (default 0.1)")
    parser.add_argument("--loss", choices=LOSSES, default=None, help="override train.loss")
    parser.add_argument("--epochs", type=int, default=None, help="override train.epochs")
    parser.add_argument("--batch-size", type=int, default=None, help="override train.batch_size")
    parser.add_argument("--lr", type=float, default=None, help="override train.learning_rate")
    parser.add_argument("--rays-per-sample", type=int, default=None,
                        help="override train.rays_per_sample (0 = all future rays)")
    parser.add_argument("--seed", type=int, default=None, help="override train.seed")
    parser.add_argument("--thin-inputs", type=float, default=None, metavar="SHARE",
                        help="override train.thin_inputs: this share of the training samples "
                             "has its input sweeps voxel-filtered (density augmentation)")
    parser.add_argument("--height-jitter", type=float, default=None, metavar="M",
                        help="override train.height_jitter_m: every training sample's heights "
                             "move by a draw in +-M metres (height augmentation)")
    parser.add_argument("--stride", type=int, default=1, help="use every N-th sample window")
    parser.add_argument("--stream", action="store_true",
                        help="decode bags while training (bounded memory) instead of caching "
                             "all samples in memory; needs --val-bags for validation")
    parser.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint.pt")
    parser.add_argument("--init", type=Path, default=None, metavar="CHECKPOINT",
                        help="fine-tune: start from this checkpoint's weights with a fresh "
                             "schedule; without --preset/--config the run takes its config")
    parser.add_argument("--checkpoint-every", type=int, default=0, metavar="N",
                        help="also checkpoint every N steps (default: every epoch only)")
    parser.add_argument("--max-steps", type=int, default=0, help="stop after N steps in all")
    parser.add_argument("--max-val-samples", type=int, default=64)
    parser.add_argument("--device", default="auto", help="auto, cpu, cuda, cuda:1, ...")
    parser.add_argument("--amp", choices=AMP_MODES, default="off",
                        help="mixed precision on GPU (ignored on CPU)")
    parser.add_argument("--threads", type=int, default=0,
                        help="CPU threads of torch and the renderer (0: their defaults)")
    parser.add_argument("--no-progress", action="store_true", help="no tqdm progress bar")
    add_log_arguments(parser)
    parser.add_argument("--step-delay", type=float, default=0.0, help=argparse.SUPPRESS)


def config_from_args(args: argparse.Namespace):
    """
    Build the run's Config from the options.

    --preset / --config, else the --init checkpoint's, else cpu-1s, with the command-line
    overrides of its train section.
    """
    from ..learning.checkpoint import read_checkpoint
    from ..config import Config, TrainConfig, load_config

    if args.config or args.preset:
        config = load_config(args.config or args.preset)
    elif args.init is not None:  # fine-tuning: the checkpoint's own config
        config = Config.from_dict(read_checkpoint(args.init)["config"])
    else:
        config = load_config("cpu-1s")
    if args.init is not None and args.lr is None:
        # Fine-tuning goes on at the rate where the checkpoint's schedule ended: its first
        # rate disturbs the trained weights more than a small new bag can correct.
        stored = Config.from_dict(read_checkpoint(args.init)["config"]).train
        args.lr = stored.final_learning_rate
    overrides = {k: v for k, v in {
        "loss": args.loss, "epochs": args.epochs, "batch_size": args.batch_size,
        "learning_rate": args.lr, "rays_per_sample": args.rays_per_sample, "seed": args.seed,
        "thin_inputs": args.thin_inputs, "height_jitter_m": args.height_jitter,
    }.items() if v is not None}
    if overrides:
        train_dict = {**config.to_dict()["train"], **overrides}
        config = config.replace(train=TrainConfig(**train_dict))
    return config


def run(args: argparse.Namespace) -> int:
    from .. import runtime

    runtime.configure(args.threads)
    import torch.distributed as dist

    from ..learning.train import (CHECKPOINT_NAME, MODEL_NAME, TrainOptions, initial_weights,
                                  train, training_data)

    try:
        config = config_from_args(args)
        if args.init is not None:  # refuse a mismatched checkpoint before loading any data
            initial_weights(args.init, config)
        train_data, val = training_data(args.bags, config, stride=args.stride,
                                        stream=args.stream, val_bags=args.val_bags,
                                        val_fraction=args.val_fraction,
                                        log=log_options(args))
        if not args.stream:
            print(f"{len(train_data)} training and {len(val)} validation samples "
                  f"(cached in memory)", flush=True)
        opts = TrainOptions(device=args.device, amp=args.amp,
                            checkpoint_every=args.checkpoint_every,
                            max_val_samples=args.max_val_samples,
                            progress=not args.no_progress, resume=args.resume,
                            max_steps=args.max_steps, step_delay_s=args.step_delay,
                            init_from=args.init)
        result = train(config, train_data, val, args.out, opts)
    finally:
        if dist.is_initialized():
            dist.destroy_process_group()
    if result.val_history:
        print(json.dumps(result.val_history[-1]["near_field"], indent=1))
    print(f"wrote {args.out / CHECKPOINT_NAME} and {args.out / MODEL_NAME}")
    return 0
