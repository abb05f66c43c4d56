"""
Forecaster node benchmark (section "node"): the CPU preset over real DDS at real rate.

    .venv/bin/python bench/bench_node.py [--checkpoint models/cpu-1s.pt]
        [--bag bags/sim_heldout.mcap] [--rate 1.0] [--out FILE]

run() -> {"node": {...}}: the node (its own process, shipped checkpoint, default
parameters from config/forecaster.param.yaml) is fed the held-out bag by
`occ-forecast replay --restamp` at real rate (10 Hz clouds); a subscriber in this
process records the outputs (ros/session.py). The node builds only the outputs someone
subscribes to, so it runs twice:

* node.bev_only: the subscriber takes only the BEV grids (~/output/bev/t_<k> and
  ~/output/bev/horizon), what a planner reads;
* node.all_outputs: every output, also the occupancy cloud and the rendered future
  points (node.latency_ms_p95 and node.forecasts_per_s repeat these figures).

Each replays the bag ROUNDS times, into a fresh node every time, and pools the rounds.
Each has:
* latency_ms_p50 / _p95: input cloud stamp -> the forecast's last subscribed output
  delivered to the subscriber (wall clock; the replay stamps clouds with the wall time
  they are sent), over the forecasts of every round; ``rounds`` has each round's own
  percentiles, rate and ratio.
* forecasts_per_s: forecasts delivered per second of replay.
* forecast_ratio: forecasts delivered / sweeps that could be forecast (those with the
  model's whole input history, (n_input - 1) * input_period_s, behind them in the bag).
* dropped_frames: clouds whose inference was skipped because a newer one arrived first
  (the node's /diagnostics), over the rounds.
* rss_mb: the node's peak resident memory during the run (/proc/<pid>/status).
* cpu: cores used on average by the node, the replay and the subscriber while the bag
  played (CPU seconds per second), and machine_busy, the busy share of all the machine's
  cores (/proc/stat): near 1 says the cores, not the node's waits, bound the figures.
* engine: the network's engine as the node chose it, and why; fastdds_profile: the Fast
  DDS profiles file of the node's process (ros/fastdds.py: the package's 32 MB
  shared-memory segment unless the environment has a Fast DDS configuration).
* node_processing_ms_p50 / _p95, stage_ms_p50: the node's own /diagnostics figures
  (stages: medians over its last 100 forecasts), each the median over the rounds.
* node.dense: the same two runs (ROUNDS each, the int8 network beside the checkpoint) on
  dense LiDARs (dense_bags): the real HDL-64E drive of ../shared/data and a simulated
  VLS-128 drive.
Each round runs from an empty int8 cache, as a node's first start on a machine, with the int8
network beside the checkpoint; bev_only and all_outputs run once more (one round) on a
copy without it, where the node calibrates int8 on its first sweeps (measure_both).
The machine is shared: the 1-minute load average before and after is reported.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

DEFAULT_BAG = REPO / "bags" / "sim_heldout.mcap"


BEV_OUTPUTS = ("bev", "horizon")
# Replays of each run with the int8 network beside the checkpoint: one 15 s replay's p95
# rests on its 7 slowest forecasts, which a moment of the shared host's other work sets.
ROUNDS = 3


def in_repo(path: str | Path) -> str:
    """Return a path as the results file names it: relative to the repository when inside."""
    inside = Path(path).is_absolute() and Path(path).is_relative_to(REPO)
    return str(Path(path).relative_to(REPO) if inside else path)


def forecastable_sweeps(bag: Path, checkpoint: Path) -> int:
    """Sweeps of the bag with the model's whole input history behind them."""
    from occ_forecast_ros.io.bags import BagReader
    from occ_forecast_ros.learning.checkpoint import read_checkpoint
    from occ_forecast_ros.config import Config

    h = Config.from_dict(read_checkpoint(checkpoint)["config"]).horizon
    stamps = [f.stamp_ns for f in BagReader(bag).frames(points=False)]
    first = stamps[0] + ((h.n_input - 1) * h.input_period_s - h.tolerance_s) * 1e9
    return sum(1 for s in stamps if s >= first)


def measure(checkpoint: Path, bag: Path = DEFAULT_BAG, rate: float = 1.0,
            extra_params: dict[str, str] | None = None,
            outputs: tuple[str, ...] | None = None, rounds: int = 1) -> dict:
    """
    Replay `bag` into the node `rounds` times, a fresh node each time; pool the figures.

    extra_params override node parameters (name -> value); an int8_cache_dir gets a
    folder per round, so that every round is a first start. outputs: what the subscriber
    takes (recorder.OUTPUTS; default all). The latency percentiles are over the forecasts
    of every round; "rounds" keeps each round's own.
    """
    from occ_forecast_ros.ros.recorder import latencies_ms
    from occ_forecast_ros.ros.session import run_session

    if not checkpoint.exists():
        raise FileNotFoundError(f"checkpoint {checkpoint} does not exist "
                                "(train it: make train-demo)")
    eligible = forecastable_sweeps(bag, checkpoint)
    load_before = round(os.getloadavg()[0], 2)

    def percentile(lat: np.ndarray, q: float) -> float:
        return round(float(np.percentile(lat, q)), 1) if len(lat) else float("nan")

    results, per_round, round_latencies = [], [], []
    for k in range(rounds):
        params = dict(extra_params or {})
        if "int8_cache_dir" in params:
            params["int8_cache_dir"] = str(Path(params["int8_cache_dir"]) / f"round_{k}")
        with tempfile.TemporaryDirectory() as tmp:
            result = run_session(bag, checkpoint, tmp, rate=rate, keep_points=False,
                                 extra_params=params, outputs=outputs,
                                 log=lambda m: print(f"bench_node: {m}", file=sys.stderr,
                                                     flush=True))
        lat = latencies_ms(result.recording)
        results.append(result)
        round_latencies.append(lat)
        per_round.append({
            "latency_ms_p50": percentile(lat, 50), "latency_ms_p95": percentile(lat, 95),
            "forecasts_per_s": round(len(lat) / result.replay_wall_s, 2)
            if result.replay_wall_s > 0 else 0.0,
            "forecast_ratio": round(len(lat) / eligible, 3) if eligible else 0.0})
    latencies = np.concatenate(round_latencies)
    forecasts = len(latencies)
    replay_s = sum(r.replay_wall_s for r in results)
    diag = [r.diagnostics for r in results]

    def diag_values(section: str, key: str) -> list[float]:
        return [float(d[section][key]) for d in diag
                if d.get(section, {}).get(key) not in (None, "")]

    def median_or_nan(values: list[float]) -> float:
        return float(np.median(values)) if values else float("nan")

    stage_keys = {k for d in diag for k in d.get("forecaster: latency", {})
                  if k.startswith("stage_") and d["forecaster: latency"][k]}
    last_latency = diag[-1].get("forecaster: latency", {})
    cpu_keys = {k for r in results for k in r.cpu}
    return {
        "latency_ms_p50": percentile(latencies, 50),
        "latency_ms_p95": percentile(latencies, 95),
        "forecasts_per_s": round(forecasts / replay_s, 2) if replay_s > 0 else 0.0,
        "forecast_ratio": round(forecasts / (eligible * rounds), 3) if eligible else 0.0,
        "dropped_frames": int(sum(diag_values("forecaster: input", "dropped_frames"))),
        "rss_mb": round(max(max(r.rss_mb) for r in results if r.rss_mb), 1)
        if any(r.rss_mb for r in results) else None,
        # cores used on average by each process while the bag played, and the machine's
        # busy share (means over the rounds)
        "cpu": {k: round(float(np.mean([r.cpu[k] for r in results if k in r.cpu])), 3)
                for k in sorted(cpu_keys)},
        "forecasts": forecasts,
        "forecastable_sweeps": eligible,
        "rounds": per_round,
        "clouds_received": int(sum(diag_values("forecaster: input", "clouds"))),
        "clouds_replayed": int(sum(r.published.get("/points", 0) for r in results)),
        "replay_s": round(replay_s, 2),
        "subscribed": list(outputs or ("all",)),
        # the node's own /diagnostics figures: medians over the rounds
        "node_processing_ms_p50": median_or_nan(
            diag_values("forecaster: latency", "processing_ms_p50")),
        "node_processing_ms_p95": median_or_nan(
            diag_values("forecaster: latency", "processing_ms_p95")),
        # each stage's median over the node's last 100 forecasts, then over the rounds
        "stage_ms_p50": {k[len("stage_"):-len("_ms")]: median_or_nan(
            diag_values("forecaster: latency", k)) for k in sorted(stage_keys)},
        # the network's engine as the last round's node chose it (backend / precision
        # auto) and why
        "engine": {k: last_latency.get(k, "")
                   for k in ("engine", "engine_reason", "engine_times", "cpu")},
        # the Fast DDS profiles file the node's process loaded (ros/fastdds.py)
        "fastdds_profile": in_repo(diag[-1].get("forecaster: input", {})
                                   .get("fastdds_profile", "")),
        "checkpoint": in_repo(checkpoint),
        "bag": in_repo(bag),
        "rate": rate,
        "params": dict(extra_params or {}),
        "load_1min_before": load_before,
        "load_1min_after": round(os.getloadavg()[0], 2),
    }


def measure_both(checkpoint: Path, bag: Path = DEFAULT_BAG, rate: float = 1.0,
                 extra_params: dict[str, str] | None = None, live_int8: bool = True,
                 rounds: int = ROUNDS) -> dict:
    """
    {"node": {"bev_only": ..., "all_outputs": ..., and the all-outputs figures}}.

    Both are a node's first start on a machine: its int8 cache (parameter int8_cache_dir)
    is an empty folder, so the int8 candidate is the network beside the checkpoint
    (occ-forecast quantize; the shipped ones have one). With ``live_int8`` and such a
    network, both run once more on a copy of the checkpoint without it, as a user's own
    checkpoint starts: int8 calibrated on the node's first sweeps ("bev_only_live_int8",
    "all_outputs_live_int8"). The first two run ``rounds`` times (measure); the live int8
    ones once, as what they show is the one first start.
    """
    from occ_forecast_ros.core.int8_cache import beside

    params = dict(extra_params or {})
    with tempfile.TemporaryDirectory() as tmp:
        runs = {"": checkpoint}
        if live_int8 and beside(checkpoint).is_dir():
            runs["_live_int8"] = Path(tmp) / checkpoint.name
            shutil.copy2(checkpoint, runs["_live_int8"])
        node = {}
        for suffix, ckpt in runs.items():
            n = 1 if suffix else rounds
            first = {"int8_cache_dir": str(Path(tmp) / f"cache{suffix}_bev"), **params}
            node[f"bev_only{suffix}"] = measure(ckpt, bag, rate, first, outputs=BEV_OUTPUTS,
                                                rounds=n)
            first = {"int8_cache_dir": str(Path(tmp) / f"cache{suffix}_all"), **params}
            node[f"all_outputs{suffix}"] = measure(ckpt, bag, rate, first, rounds=n)
    return {"node": {**node["all_outputs"], **node}}


# Dense LiDARs beside the simulated VLP-16 (about 9k returns a sweep): the real KITTI
# drive's sweeps 60-99 (HDL-64E, about 123k) and a simulated 128-beam drive (about 200k).
SHARED_SCANS = REPO.parent / "shared" / "data" / "kitti_raw_drive_pcd"
DENSE_DIR = REPO / "runs" / "bench"


def dense_bags(folder: Path = DENSE_DIR) -> dict[str, Path]:
    """
    Write (once; kept under runs/, which git ignores) the dense bags the node is timed on.

    "hdl64e_real": `convert pcd` of the real drive's sweeps 60-99 (KISS-ICP poses);
    "vls128_sim": 4 s of the street world seen by a Velodyne VLS-128 (seed 1). Either is
    left out when it cannot be made (no ../shared/data here, say).
    """
    from occ_forecast_ros.cli import main as cli_main
    from occ_forecast_ros.sim.simulate import simulate

    folder.mkdir(parents=True, exist_ok=True)
    bags = {}
    real = folder / "kitti_raw_60-99.mcap"
    if not real.exists() and SHARED_SCANS.is_dir():
        scans = folder / "kitti_raw_60-99"
        shutil.rmtree(scans, ignore_errors=True)
        scans.mkdir()
        for f in sorted(SHARED_SCANS.glob("*.pcd"))[60:100]:
            (scans / f.name).symlink_to(f.resolve())
        cli_main(["convert", "pcd", str(scans), "--out", str(real), "--rate", "10", "--quiet"])
    if real.exists():
        bags["hdl64e_real"] = real
    sim = folder / "sim_vls128.mcap"
    if not sim.exists():
        simulate(sim, seed=1, duration_s=4.0, sensor="vls128", progress=False)
    bags["vls128_sim"] = sim
    return bags


def run() -> dict:
    from occ_forecast_ros.ros.params import default_checkpoint

    result = measure_both(default_checkpoint())
    dense = {}
    for name, bag in dense_bags().items():
        both = measure_both(default_checkpoint(), bag, live_int8=False)["node"]
        dense[name] = {"bev_only": both["bev_only"], "all_outputs": both["all_outputs"]}
    result["node"]["dense"] = dense
    return result


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument("--checkpoint", type=Path, help="default: the shipped models/cpu-1s.pt")
    ap.add_argument("--bag", type=Path, default=DEFAULT_BAG)
    ap.add_argument("--rate", type=float, default=1.0)
    ap.add_argument("--out", type=Path, help="write the JSON here too")
    ap.add_argument("-p", dest="params", action="append", default=[], metavar="NAME:=VALUE",
                    help="node parameter override, e.g. -p num_threads:=2 (repeatable)")
    args = ap.parse_args()
    extra = {}
    for item in args.params:
        name, sep, value = item.partition(":=")
        if not sep or not name:
            ap.error(f"-p {item!r}: expected NAME:=VALUE")
        extra[name] = value
    from occ_forecast_ros.ros.params import default_checkpoint

    t0 = time.monotonic()
    result = measure_both(args.checkpoint or default_checkpoint(), args.bag, args.rate, extra)
    text = json.dumps(result, indent=2)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")
    print(f"bench_node: {time.monotonic() - t0:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
