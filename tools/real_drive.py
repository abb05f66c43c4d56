"""
`make real-drive`: the whole recipe on a real drive that comes as a folder of scans.

    .venv/bin/python tools/real_drive.py [--scans ../shared/data/kitti_raw_drive_pcd]
        [--out runs/real-drive] [--train 0:60] [--test 60:100] [--epochs 1] [--stride 1]
        [--beside runs/drives/train bags/sim_train.mcap] [--repeat 1] [--height-jitter 0.05]

The steps, each an `occ-forecast` command run as a user would run it, timed:

1. convert: the training sweeps and the test sweeps, each a folder of links to the scan
   files, to one bag each (`convert pcd`: poses from KISS-ICP LiDAR odometry, the mount
   height from the ground estimate);
2. score the shipped checkpoint on the test bag against both baselines (`evaluate`, paper
   protocol, logged poses);
3. fine-tune it on the training bag's windows (counted --repeat times), beside the simulated
   bags it was trained on (`train --init --height-jitter`): real windows alone make the
   network forget the other LiDARs, and without the height augmentation it learns where
   this one mount's height estimate puts the road within a layer (docs/training.md
   "Fine-tuning on your own logs");
4. score the fine-tuned model on the test bag again.

Everything it writes (bags, checkpoints, metrics, report.md, report.json) goes under --out,
which git ignores: the scans' licence (KITTI: CC BY-NC-SA) forbids shipping what is made
from them.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DEFAULT_SCANS = REPO.parent / "shared" / "data" / "kitti_raw_drive_pcd"
HORIZON_KEYS = ("0.2", "0.4", "0.6", "0.8", "1.0", "mean")
REPORT_METHODS = ("model", "model_past", "ray_tracing", "voxel_ray_tracing")


def _span(text: str) -> tuple[int, int]:
    try:
        first, end = (int(v) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected FIRST:END (sweep indices, END "
                                         "excluded)") from None
    if not 0 <= first < end:
        raise argparse.ArgumentTypeError(f"{text!r}: need 0 <= FIRST < END")
    return first, end


def link_sweeps(scans: Path, span: tuple[int, int], folder: Path) -> int:
    """Make ``folder`` a folder of links to sweeps span[0]..span[1]-1 of ``scans`` (name order)."""
    from occ_forecast_ros.io.scans import scan_files

    files = scan_files(scans)[span[0]:span[1]]
    if len(files) != span[1] - span[0]:
        raise SystemExit(f"{scans}: {len(scan_files(scans))} sweeps, no sweeps "
                         f"{span[0]}..{span[1] - 1}")
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.iterdir():
        old.unlink()
    for f in files:
        (folder / f.name).symlink_to(f.resolve())
    return len(files)


def run_step(name: str, args: list[str], log: Path, times: dict[str, float]) -> None:
    """Run one `occ-forecast` command, its output to log (and a line to stdout), timed."""
    cmd = [sys.executable, "-m", "occ_forecast_ros.cli", *args]
    print(f"[{name}] occ-forecast {' '.join(args)}", flush=True)
    start = time.perf_counter()
    with open(log, "w") as fh:
        done = subprocess.run(cmd, cwd=REPO, stdout=fh, stderr=subprocess.STDOUT)
    times[name] = time.perf_counter() - start
    if done.returncode:
        sys.exit(f"[{name}] failed (exit {done.returncode}); its output: {log}\n"
                 + log.read_text()[-3000:])
    print(f"[{name}] {times[name]:.0f} s", flush=True)


def _row(label: str, report: dict, keys: list[str]) -> str:
    cells = []
    for key in keys:
        values = [report[name].get(key, {}).get("l1") for name in REPORT_METHODS]
        cells.append("n/a" if None in values else " / ".join(f"{v:.2f}" for v in values))
    return f"| {label} | " + " | ".join(cells) + " |"


def write_report(out: Path, before: dict, after: dict, times: dict[str, float],
                 settings: dict) -> str:
    keys = [k for k in HORIZON_KEYS if k in before["model"]]
    mount = before["logs"][0]["mount"]
    lines = [
        "# Real drive: shipped cpu-1s, then fine-tuned on the drive's first sweeps",
        "",
        f"Scans: `{settings['scans']}`; training sweeps {settings['train']}, test sweeps "
        f"{settings['test']}; {before['samples']} test samples (stride {settings['stride']}). "
        f"Poses: {before['logs'][0]['poses']}, written by KISS-ICP LiDAR odometry at "
        "conversion. "
        f"Mount: {mount['note']}.",
        "",
        f"Fine-tuned: {settings['epochs']} epoch(s) on the training sweeps' windows (every "
        f"2nd), counted {settings['repeat']} time(s)"
        + (" beside " + ", ".join(f"`{b}`" for b in settings["beside"])
           if settings["beside"] else "")
        + f"; heights jittered by up to {settings['height_jitter_m']:g} m.",
        "",
        "Paper protocol, logged poses, near-field L1 (m): model / model + past returns / "
        "paper's ray tracing / voxel ray tracing, per horizon (s) and the mean over the "
        "horizon.",
        "",
        "| model | " + " | ".join(keys) + " |",
        "|---|" + "---:|" * len(keys),
        _row("shipped `cpu-1s`", before, keys),
        _row("fine-tuned", after, keys),
        "",
        f"Times on {settings['cpu']} ({os.cpu_count()} cores): "
        + ", ".join(f"{k} {v:.0f} s" for k, v in times.items()) + ".",
        "",
    ]
    text = "\n".join(lines)
    (out / "report.md").write_text(text)
    (out / "report.json").write_text(json.dumps(
        {"settings": settings, "times_s": times, "before": before, "after": after},
        indent=1, default=str))
    return text


def _cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scans", type=Path, default=DEFAULT_SCANS)
    parser.add_argument("--out", type=Path, default=REPO / "runs" / "real-drive")
    parser.add_argument("--checkpoint", type=Path, default=REPO / "models" / "cpu-1s.pt")
    parser.add_argument("--rate", type=float, default=10.0, help="sweeps per second")
    parser.add_argument("--train", type=_span, default=(0, 60), metavar="FIRST:END")
    parser.add_argument("--test", type=_span, default=(60, 100), metavar="FIRST:END")
    parser.add_argument("--epochs", type=int, default=1)
    parser.add_argument("--beside", type=Path, nargs="*", metavar="BAG",
                        default=[REPO / "runs" / "drives" / "train",
                                 REPO / "bags" / "sim_train.mcap"],
                        help="bags or folders of bags the fine-tuning trains on beside the "
                             "real windows (default: the shipped cpu-1s's training data); "
                             "none: the real windows alone")
    parser.add_argument("--repeat", type=int, default=1,
                        help="the real training bag's windows count N times beside them")
    parser.add_argument("--height-jitter", type=float, default=0.05, metavar="M",
                        help="the fine-tuning's height augmentation (train --height-jitter)")
    parser.add_argument("--stride", type=int, default=1, help="evaluate every N-th window")
    parser.add_argument("--max-samples", type=int, default=0, help="evaluate at most N")
    parser.add_argument("--max-steps", type=int, default=0, help="train at most N steps")
    parser.add_argument("--plots", type=int, default=3, help="samples to plot per evaluation")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args(argv)

    missing = [str(p) for p in args.beside if not p.exists()]
    if missing:
        raise SystemExit(f"--beside: {', '.join(missing)} not found (the simulated training "
                         "drives come from `make train-drives`)")
    if args.repeat < 1:
        raise SystemExit(f"--repeat {args.repeat} must be at least 1")
    if not 0.0 <= args.height_jitter <= 1.0:
        raise SystemExit(f"--height-jitter {args.height_jitter:g} must be in [0, 1] m")
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    times: dict[str, float] = {}
    bags = {}
    for part, span in (("train", args.train), ("test", args.test)):
        link_sweeps(args.scans, span, out / f"scans_{part}")
        bags[part] = out / f"{part}.mcap"
        run_step(f"convert {part}", ["convert", "pcd", str(out / f"scans_{part}"), "--out",
                                     str(bags[part]), "--rate", str(args.rate), "--overwrite",
                                     "--quiet"], out / f"convert_{part}.log", times)
    evaluate = ["evaluate", "--no-progress", "--stride", str(args.stride), "--max-samples",
                str(args.max_samples), "--plots", str(args.plots), "--device", "cpu"]
    run_step("score shipped", [*evaluate, "--checkpoint", str(args.checkpoint), "--out",
                               str(out / "eval_shipped"), str(bags["test"])],
             out / "eval_shipped.log", times)
    # Every 2nd window, as the shipped checkpoints were trained; the test sweeps are the
    # validation that counts, so nothing of the training sweeps is held out.
    train = ["train", "--init", str(args.checkpoint), "--epochs", str(args.epochs),
             "--stride", "2", "--val-fraction", "0", "--height-jitter", str(args.height_jitter),
             "--threads", str(args.threads), "--no-progress", "--device", "cpu",
             "--checkpoint-every", "50", "--out", str(out / "finetune"),
             *[str(bags["train"])] * args.repeat, *(str(p) for p in args.beside)]
    if args.max_steps:
        train += ["--max-steps", str(args.max_steps)]
    run_step("fine-tune", train, out / "finetune.log", times)
    run_step("score fine-tuned", [*evaluate, "--checkpoint", str(out / "finetune" / "model.pt"),
                                  "--out", str(out / "eval_finetuned"), str(bags["test"])],
             out / "eval_finetuned.log", times)

    before = json.loads((out / "eval_shipped" / "metrics.json").read_text())
    after = json.loads((out / "eval_finetuned" / "metrics.json").read_text())
    settings = {"scans": str(args.scans), "train": "%d-%d" % (args.train[0], args.train[1] - 1),
                "test": "%d-%d" % (args.test[0], args.test[1] - 1), "epochs": args.epochs,
                "repeat": args.repeat, "beside": [str(p) for p in args.beside],
                "height_jitter_m": args.height_jitter,
                "stride": args.stride, "checkpoint": str(args.checkpoint), "cpu": _cpu_name()}
    print(write_report(out, before, after, times, settings))
    return 0


if __name__ == "__main__":
    sys.exit(main())
