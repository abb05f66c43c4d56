"""
Evaluation benchmark (section "evaluate"): `occ-forecast evaluate`'s seconds per real sample.

Sweeps 60-89 of the real KITTI drive in ../shared/data (10 Hz HDL-64E, about 122k returns
a sweep) converted as `make real-drive` converts them (`convert pcd`, KISS-ICP poses),
then `evaluate` of models/cpu-1s.pt and both baselines (paper protocol, no pictures) run
as a user runs it, in a fresh process, on 2 and on --samples N samples. The time per
sample is (T(N) - T(2)) / (N - 2): start-up (imports, the first bag read, starting the
workers) left out. Timed in this process (``--workers 1``, every core) and in one
worker per core (``--workers <cores>``, what the default ``--workers 0`` picks for a
whole drive; named here, since auto keeps a 2-sample run in one process), the two
alternated --repeats times, since the cores' speed drifts on a shared machine; each
run and the medians are kept.

    .venv/bin/python bench/bench_evaluate.py [--repeats N] [--samples N]
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SCANS = REPO.parent / "shared" / "data" / "kitti_raw_drive_pcd"
CHECKPOINT = REPO / "models" / "cpu-1s.pt"
SWEEPS = (60, 90)
TARGET_S_PER_SAMPLE = 3.0  # the evaluation-speed target on 2 cores


def _cli(*args: str, log: Path) -> float:
    """Run one `occ-forecast` command in a fresh process; return its wall time (s)."""
    start = time.perf_counter()
    with open(log, "w") as fh:
        done = subprocess.run([sys.executable, "-m", "occ_forecast_ros.cli", *args], cwd=REPO,
                              stdout=fh, stderr=subprocess.STDOUT)
    if done.returncode:
        raise RuntimeError(f"occ-forecast {' '.join(args)} failed ({done.returncode}): "
                           f"{log.read_text()[-2000:]}")
    return time.perf_counter() - start


def _evaluate(bag: Path, out: Path, samples: int, workers: int) -> tuple[float, dict]:
    """Time one evaluate of ``samples`` samples; returns (seconds, metrics.json's workers)."""
    seconds = _cli("evaluate", "--checkpoint", str(CHECKPOINT), "--max-samples", str(samples),
                   "--plots", "0", "--no-progress", "--device", "cpu", "--workers", str(workers),
                   "--out", str(out), str(bag), log=out.with_suffix(".log"))
    return seconds, json.loads((out / "metrics.json").read_text())["workers"]


def run(repeats: int = 2, samples: int = 10) -> dict:
    sys.path.insert(0, str(REPO / "tools"))
    from real_drive import link_sweeps

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        link_sweeps(SCANS, SWEEPS, tmp / "scans")
        bag = tmp / "drive.mcap"
        convert_s = _cli("convert", "pcd", str(tmp / "scans"), "--out", str(bag), "--rate", "10",
                         "--overwrite", "--quiet", log=tmp / "convert.log")
        load_before = round(os.getloadavg()[0], 2)
        modes = {"workers_1": 1, "workers_per_core": len(os.sched_getaffinity(0))}
        runs: dict[str, list[dict]] = {name: [] for name in modes}
        for r in range(repeats):
            for name, workers in modes.items():
                two, _ = _evaluate(bag, tmp / f"{name}_{r}_2", 2, workers)
                many, plan = _evaluate(bag, tmp / f"{name}_{r}_n", samples, workers)
                runs[name].append({"t_2_samples_s": round(two, 2),
                                   f"t_{samples}_samples_s": round(many, 2),
                                   "s_per_sample": round((many - two) / (samples - 2), 3),
                                   "processes": plan["processes"], "note": plan["note"],
                                   "load_1min": round(os.getloadavg()[0], 2)})
    medians = {name: statistics.median(x["s_per_sample"] for x in r) for name, r in runs.items()}
    return {"evaluate": {
        "drive": f"{SCANS.name} sweeps {SWEEPS[0]}-{SWEEPS[1] - 1}, KISS-ICP poses",
        "checkpoint": CHECKPOINT.name, "samples": samples, "repeats": repeats,
        "convert_s": round(convert_s, 1),
        **{name: {"s_per_sample_median": medians[name], "runs": runs[name]} for name in runs},
        "speedup_workers": round(medians["workers_1"] / medians["workers_per_core"], 2),
        "target_s_per_sample": TARGET_S_PER_SAMPLE,
        "meets_target": medians["workers_per_core"] <= TARGET_S_PER_SAMPLE,
        "cores": len(os.sched_getaffinity(0)),
        "load_1min_before": load_before, "load_1min_after": round(os.getloadavg()[0], 2),
    }}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--samples", type=int, default=10)
    args = ap.parse_args()
    print(json.dumps(run(args.repeats, args.samples), indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
