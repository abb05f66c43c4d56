"""
`occ-forecast quantize --checkpoint CKPT BAG...`: a checkpoint's int8 network, ahead of time.

NNCF post-training quantization (core/engines.py) calibrated on the network inputs of
a few samples of the bags, saved beside the checkpoint (``cpu-1s.pt`` ->
``cpu-1s.int8/``, core/int8_cache.py). The node and ``evaluate`` then time it with the
other engines at start-up instead of calibrating int8 on the latency path.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from ..core.engines import CALIBRATION_SAMPLES


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--checkpoint", type=Path, required=True,
                        help="model checkpoint (model.pt / checkpoint.pt)")
    parser.add_argument("bags", nargs="+",
                        help="bags or folders of bags of the sensor's drives to calibrate on")
    parser.add_argument("--samples", type=int, default=CALIBRATION_SAMPLES,
                        help=f"samples to calibrate on (default {CALIBRATION_SAMPLES})")
    parser.add_argument("--stride", type=int, default=4,
                        help="every N-th sample window of the bags (default 4)")


def run(args: argparse.Namespace) -> int:
    import torch

    from ..core import engines, int8_cache
    from ..errors import UsageError
    from ..learning.checkpoint import CheckpointError, load_checkpoint
    from ..learning.model import prepare_for_inference

    if args.samples < 1 or args.stride < 1:
        raise UsageError(f"--samples {args.samples} and --stride {args.stride} must be >= 1")
    if not args.checkpoint.is_file():
        raise CheckpointError(f"checkpoint {args.checkpoint} does not exist")
    start = time.perf_counter()
    loaded = load_checkpoint(args.checkpoint, map_location="cpu")
    with torch.inference_mode():
        model = prepare_for_inference(loaded.model)  # the network the node runs
    grids = engines.calibration_inputs(args.bags, loaded.config, args.samples, args.stride)
    engine = engines.build_engine(model, engines.example_input(loaded.config), "openvino",
                                  "int8", threads=torch.get_num_threads(), calibration=grids)
    calibration = {"bags": [str(b) for b in args.bags], "samples": len(grids),
                   "stride": args.stride}
    try:
        folder = int8_cache.write_beside(args.checkpoint, engine, calibration)
    except OSError as exc:
        raise UsageError(f"cannot write the int8 network beside {args.checkpoint}: "
                         f"{exc}") from None
    print(f"wrote {folder}: int8, calibrated on {len(grids)} samples of "
          f"{', '.join(calibration['bags'])} in {time.perf_counter() - start:.1f} s",
          file=sys.stderr)
    return 0
