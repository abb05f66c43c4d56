"""
`make real-forms`: checkpoints scored on the real drive in every form real logs come in.

    .venv/bin/python tools/real_forms.py [--scans ../shared/data/kitti_raw_drive_pcd]
        [--fast-scans ../shared/data/kitti_raw_drive_fast_pcd]
        [--out runs/real-forms] [--checkpoint models/cpu-1s.pt ...] [--test 60:100]
        [--against runs/real-forms-before/report.json] [--record models/real_forms.json]

The drive's test sweeps are converted once (`convert pcd`: KISS-ICP poses, base_link on
the estimated road), then written again in the forms a SLAM tool leaves them
(convert/forms.rewrite_bag): keyframes every 5th sweep (2 Hz), voxel-downsampled to about
13k returns a sweep, and base_link at the LiDAR facing backwards. Each checkpoint is
scored (`occ-forecast evaluate`, paper protocol, logged poses) on the forms of its own
rate: a 10 Hz horizon on the 10 Hz forms, a 2 Hz one on the keyframe forms. The report
gives, per checkpoint and form, the mean near-field L1 over the horizon of the network
alone (what the node publishes), the model + past returns, and both baselines.

A second real drive, twice as fast (8 m/s; `--fast-scans`, all 22 sweeps), is a form of
its own for the 10 Hz horizons: where the car moves fast the past scans go stale sooner,
and no checkpoint trains on it.

--against an earlier report.json: the gate of the loop. A checkpoint (by preset name) whose
network alone is worse than there by more than 2 % on any form fails, and so does the run
(exit 1). --record: write the figures to a JSON file kept beside the checkpoints.
Everything else goes under --out, which git ignores (the scans are non-commercial data).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tools"))

from real_drive import DEFAULT_SCANS, _cpu_name, _span, link_sweeps, run_step  # noqa: E402

DEFAULT_FAST_SCANS = DEFAULT_SCANS.parent / "kitti_raw_drive_fast_pcd"
FAST_FORM = "fast drive (8 m/s), 10 Hz"  # a form of its own drive, for 10 Hz horizons

METHODS = ("model", "model_past", "ray_tracing", "voxel_ray_tracing")
TOLERANCE = 0.02  # a candidate may be this much worse than the one it replaces, no more
THIN_TO = 13000   # returns of a SLAM keyframe (an OS1-64's voxel-downsampled keyframes)
#: form -> (rewrite_bag arguments, the sweep period it has)
FORMS = {
    "10 Hz": ({}, 0.1),
    "10 Hz, thinned to ~13k": ({"thin_to": THIN_TO}, 0.1),
    "10 Hz, base_link at the LiDAR facing backwards": ({"base_yaw_deg": 180.0}, 0.1),
    "2 Hz keyframes": ({"cloud_every": 5}, 0.5),
    "2 Hz keyframes, thinned to ~13k": ({"cloud_every": 5, "thin_to": THIN_TO}, 0.5),
    "2 Hz keyframes, base_link at the LiDAR facing backwards":
        ({"cloud_every": 5, "base_yaw_deg": 180.0}, 0.5),
}


def forms_of(input_period_s: float, fast_drive: bool = False) -> list[str]:
    """
    Return the forms a horizon is scored on: those of the slowest rate that still feeds it.

    fast_drive: the fast drive's form too, where that rate is 10 Hz (its 22 sweeps hold no
    sample of a 2 Hz horizon).
    """
    fits = [period for _, period in FORMS.values() if period <= input_period_s + 1e-9]
    names = [name for name, (_, period) in FORMS.items() if fits and period == max(fits)]
    return names + [FAST_FORM] if fast_drive and fits and max(fits) == 0.1 else names


def write_forms(test_bag: Path, out: Path, names: list[str]) -> dict[str, Path]:
    """Write the named forms of the test bag (convert/forms.rewrite_bag) under out."""
    from occ_forecast_ros.convert.forms import rewrite_bag

    bags = {}
    for k, (name, (kwargs, _)) in enumerate(FORMS.items()):
        if name in names:
            bags[name] = test_bag if not kwargs else rewrite_bag(
                test_bag, out / f"form_{k}.mcap", **kwargs)
    return bags


def summary(metrics: dict) -> dict:
    return {m: {"l1": metrics[m]["mean"]["l1"], "absrel": metrics[m]["mean"]["absrel"]}
            for m in METHODS if m in metrics} | {"samples": metrics["samples"]}


def gate(report: dict, against: dict) -> list[str]:
    """Return the forms on which a checkpoint's network alone is worse than before by > 2 %."""
    worse = []
    for preset, forms in report["checkpoints"].items():
        before = against.get("checkpoints", {}).get(preset, {})
        for form, got in forms["forms"].items():
            old = before.get("forms", {}).get(form)
            if old is None:
                continue
            new_l1, old_l1 = got["model"]["l1"], old["model"]["l1"]
            if new_l1 > old_l1 * (1 + TOLERANCE):
                worse.append(f"{preset}, {form}: network alone {new_l1:.3f} m against "
                             f"{old_l1:.3f} m before ({100 * (new_l1 / old_l1 - 1):+.1f} %)")
    return worse


def table(report: dict) -> str:
    lines = ["| checkpoint | form | samples | network alone | model + past returns | "
             "ray tracing (paper) | voxel ray tracing |", "|---|---|---:|---:|---:|---:|---:|"]
    for preset, forms in report["checkpoints"].items():
        for form, got in forms["forms"].items():
            lines.append(f"| `{preset}` | {form} | {got['samples']} | " + " | ".join(
                f"{got[m]['l1']:.2f}" for m in METHODS) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scans", type=Path, default=DEFAULT_SCANS)
    # str, not Path: Path("") is ".", so '' could not mean "leave it out"
    parser.add_argument("--fast-scans", default=str(DEFAULT_FAST_SCANS),
                        help="the second, faster drive (every sweep is scored); "
                        "'' = leave it out")
    parser.add_argument("--out", type=Path, default=REPO / "runs" / "real-forms")
    parser.add_argument("--checkpoint", type=Path, action="append",
                        help="checkpoint to score (repeatable; default the shipped two)")
    parser.add_argument("--test", type=_span, default=(60, 100), metavar="FIRST:END")
    parser.add_argument("--rate", type=float, default=10.0, help="the scans' sweep rate")
    parser.add_argument("--max-samples", type=int, default=0, help="score at most N a form")
    parser.add_argument("--against", type=Path, help="an earlier report.json to gate on")
    parser.add_argument("--record", type=Path, help="also write the figures here (JSON)")
    args = parser.parse_args(argv)

    from occ_forecast_ros.learning.checkpoint import load_checkpoint

    checkpoints = args.checkpoint or [REPO / "models" / "cpu-1s.pt",
                                      REPO / "models" / "cpu-2hz-1s.pt"]
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    times: dict[str, float] = {}

    def convert(name: str, scans: Path, span: tuple[int, int], part: str, log: str) -> Path:
        """Link sweeps span of scans under out/scans_<part>, convert them to out/<part>.mcap."""
        link_sweeps(scans, span, out / f"scans_{part}")
        run_step(name, ["convert", "pcd", str(out / f"scans_{part}"), "--out",
                        str(out / f"{part}.mcap"), "--rate", str(args.rate), "--overwrite",
                        "--quiet"], out / log, times)
        return out / f"{part}.mcap"

    test_bag = convert("convert", args.scans, args.test, "test", "convert.log")
    configs = {ckpt: load_checkpoint(ckpt).config for ckpt in checkpoints}
    fast = bool(args.fast_scans) and any(
        FAST_FORM in forms_of(c.horizon.input_period_s, True) for c in configs.values())
    if fast:  # only for a checkpoint that is scored on it
        from occ_forecast_ros.io.scans import scan_files

        fast_scans = Path(args.fast_scans)
        fast_bag = convert("convert the fast drive", fast_scans,
                           (0, len(scan_files(fast_scans))), "fast", "convert_fast.log")
    wanted = [f for c in configs.values() for f in forms_of(c.horizon.input_period_s)]
    start = time.perf_counter()
    bags = write_forms(test_bag, out, wanted)
    times["forms"] = time.perf_counter() - start
    if fast:
        bags[FAST_FORM] = fast_bag
    report = {"scans": str(args.scans), "test": "%d-%d" % (args.test[0], args.test[1] - 1),
              "fast_scans": str(args.fast_scans) if fast else "",
              "protocol": "paper, logged poses, mean near-field L1 (m) over the horizon",
              "cpu": _cpu_name(), "checkpoints": {}}
    for ckpt, config in configs.items():
        entry = {"checkpoint": str(ckpt), "forms": {}}
        for k, form in enumerate(forms_of(config.horizon.input_period_s, fast)):
            target = out / f"eval_{config.name}_{k}"
            run_step(f"{config.name}: {form}",
                     ["evaluate", "--no-progress", "--plots", "1", "--device", "cpu",
                      "--max-samples", str(args.max_samples), "--checkpoint", str(ckpt),
                      "--out", str(target), str(bags[form])],
                     out / f"eval_{config.name}_{k}.log", times)
            entry["forms"][form] = summary(json.loads((target / "metrics.json").read_text()))
        report["checkpoints"][config.name] = entry
    report["times_s"] = times
    text = f"# Real drive in every form\n\n{report['protocol']}; sweeps {report['test']}.\n\n"
    text += table(report) + "\n"
    failed = []
    if args.against:
        failed = gate(report, json.loads(args.against.read_text()))
        text += ("\nWorse than " + str(args.against) + " by more than 2 %:\n"
                 + "".join(f"- {w}\n" for w in failed) if failed
                 else f"\nNo form worse than {args.against} by more than 2 %.\n")
    (out / "report.json").write_text(json.dumps(report, indent=1))
    (out / "report.md").write_text(text)
    if args.record:
        args.record.write_text(json.dumps(report, indent=1) + "\n")
    print(text)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
