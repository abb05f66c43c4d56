"""
The node builds only the outputs someone subscribes to, over real DDS.

With a BEV-only subscriber it still forecasts but renders no future scan and builds no
cloud; a subscriber that comes later turns its output on. And the node benchmark's two
runs.
"""
from __future__ import annotations

import importlib.util
import json
import time
from pathlib import Path

from helpers.bags import write_street_bag
from helpers.checkpoints import make_checkpoint
from helpers.configs import node_config
from helpers.node import PATIENT_WAITS, node_command, replay
from helpers.processes import REPO, start, stop
from helpers.ros_env import isolated_ros_env, ros_context, spin_until, wait_until_active

from occ_forecast_ros.ros.recorder import ForecastRecorder


def last_diagnostics(recorder: ForecastRecorder) -> dict:
    diags = recorder.snapshot().diagnostics
    return diags[-1] if diags else {}


def forecasts_in(recorder: ForecastRecorder, n_clouds: int, records) -> bool:
    """Every cloud buffered and as many forecasts counted as `records(rec)` received."""
    rec = recorder.snapshot()
    d = last_diagnostics(recorder)
    return bool(d) and (int(d["forecaster: buffer"]["frames_buffered"]) >= n_clouds
                        and int(d["forecaster: input"]["forecasts"]) == len(records(rec)) > 0)


def test_only_subscribed_outputs_cost_work_and_a_later_subscriber_turns_one_on(tmp_path: Path):
    config = node_config()
    ckpt = make_checkpoint(tmp_path / "tiny.pt", config)
    bag = tmp_path / "street"
    stamps = write_street_bag(bag, n_frames=15)
    env = isolated_ros_env()
    node_log = tmp_path / "node.log"
    node = start(node_command(ckpt, "-p", "input_qos:=reliable", "-p", "sensor:=vlp16",
                              *PATIENT_WAITS, extrinsic="tf"), env, node_log)
    try:
        assert wait_until_active(env, node, 90), node_log.read_text()
        with ros_context(env) as (client, executor):
            recorder = ForecastRecorder(client, "/forecaster", config.horizon.n_output,
                                        outputs=("bev",))
            spin_until(executor, lambda: client.count_publishers("/forecaster/output/bev/t_1"), 30)
            replay(env, bag, executor)
            assert spin_until(executor, lambda: forecasts_in(recorder, len(stamps),
                                                             lambda r: r.bev[1]), 60), \
                node_log.read_text()
            bev_only = recorder.snapshot()
            diag_bev_only = last_diagnostics(recorder)

            recorder.subscribe("future_points")
            # The node sees the new subscriber once discovery matched it (both sides).
            spin_until(executor, lambda: False, 4.0)
            replay(env, bag, executor)  # stamps go back: the history restarts

            def rendering() -> bool:
                d = last_diagnostics(recorder)
                return (len(recorder.snapshot().future_points) >= 5
                        and "stage_render_ms" in d.get("forecaster: latency", {}))

            assert spin_until(executor, rendering, 60), \
                (last_diagnostics(recorder), node_log.read_text())
            both = recorder.snapshot()
            diag_both = last_diagnostics(recorder)
        assert node.poll() is None, node_log.read_text()
    finally:
        code = stop(node)
    assert code == 0, node_log.read_text()

    forecasts = int(diag_bev_only["forecaster: input"]["forecasts"])
    assert forecasts >= 5 and len(bev_only.bev[2]) == forecasts
    assert bev_only.occupancy == [] and bev_only.future_points == [] and bev_only.horizon == []
    inp = diag_bev_only["forecaster: input"]
    assert int(inp["unsubscribed_future_points"]) == forecasts
    assert int(inp["unsubscribed_occupancy"]) == forecasts
    assert int(inp["unsubscribed_horizon"]) == forecasts and "unsubscribed_bev" not in inp
    stages = diag_bev_only["forecaster: latency"]
    assert "stage_network_ms" in stages and "stage_visibility_ms" in stages
    assert "stage_render_ms" not in stages  # no future scan rendered for nobody

    assert len(both.future_points) >= 5 and both.occupancy == []
    assert {r.stamp_ns for r in both.future_points} <= {r.stamp_ns for r in both.bev[1]}
    assert "stage_render_ms" in diag_both["forecaster: latency"]
    after = diag_both["forecaster: input"]
    assert int(after["unsubscribed_future_points"]) < int(after["forecasts"])


def test_node_benchmark_writes_the_bev_only_and_all_outputs_figures(tmp_path: Path):
    spec = importlib.util.spec_from_file_location("bench_node", REPO / "bench" / "bench_node.py")
    bench_node = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench_node)
    ckpt = make_checkpoint(tmp_path / "tiny.pt")
    bag = tmp_path / "street"
    write_street_bag(bag, n_frames=20)
    t0 = time.monotonic()
    # No int8 beside it: two runs, of two rounds each (pooled).
    result = bench_node.measure_both(ckpt, bag, rounds=2)["node"]
    print(f"bench_node on the tiny bag: {time.monotonic() - t0:.0f} s", json.dumps(result)[:300])
    keys = {"forecasts_per_s", "forecast_ratio", "latency_ms_p50", "latency_ms_p95",
            "dropped_frames"}
    for run in ("bev_only", "all_outputs"):
        assert keys <= set(result[run]), (run, sorted(result[run]))
        assert result[run]["forecasts"] > 0 and 0 < result[run]["forecast_ratio"] <= 1
        cpu = result[run]["cpu"]  # the cores each process used while the bag played
        assert 0 < cpu["node_cores"] <= cpu["cores"] and 0 < cpu["machine_busy"] <= 1
        assert cpu["replay_cores"] > 0 and cpu["subscriber_cores"] > 0
        rounds = result[run]["rounds"]
        assert len(rounds) == 2 and all(r["forecasts_per_s"] > 0 for r in rounds)
        # Pooled over the rounds: the percentiles are over every round's forecasts.
        eligible = result[run]["forecastable_sweeps"]
        assert result[run]["forecasts"] == sum(round(r["forecast_ratio"] * eligible)
                                               for r in rounds) > eligible
        assert result[run]["latency_ms_p95"] >= result[run]["latency_ms_p50"] > 0
    assert result["latency_ms_p95"] == result["all_outputs"]["latency_ms_p95"]
    assert result["forecasts_per_s"] == result["all_outputs"]["forecasts_per_s"]
    # tiny-e2e: 3 inputs 0.1 s apart, so every sweep from the third on can be forecast.
    assert result["bev_only"]["forecastable_sweeps"] == 18
    assert "render" not in result["bev_only"]["stage_ms_p50"]
    assert "render" in result["all_outputs"]["stage_ms_p50"]
