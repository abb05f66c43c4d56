"""
The latency status of /diagnostics when the input stamps are not the node's clock's.

A bag replayed without /clock keeps its old stamps: against the wall clock they give a
"latency" of years. The node then says so instead (ros/diagnostics.py); the DDS case is
in test/test_node_e2e.py.
"""
from __future__ import annotations

from builtin_interfaces.msg import Time

from occ_forecast_ros.ros.diagnostics import (CLOCK_MISMATCH_S, PipelineStats, Thresholds,
                                              diagnostic_array, levels, parse_diagnostics,
                                              pipeline_latency_ms)

S = 1_000_000_000
TH = Thresholds(latency_warn_ms=300.0, latency_error_ms=1000.0, drop_warn_ratio=0.5,
                drop_error_ratio=0.95, stale_input_s=0.0)
NOW = 1_800_000_000 * S  # the node's clock


def test_latency_only_from_stamps_of_this_clock():
    assert pipeline_latency_ms(NOW, NOW - 120_000_000) == 120.0
    assert pipeline_latency_ms(NOW, NOW - int(CLOCK_MISMATCH_S * S)) == CLOCK_MISMATCH_S * 1e3
    assert pipeline_latency_ms(NOW, NOW - int(CLOCK_MISMATCH_S * S) - 1) is None
    assert pipeline_latency_ms(NOW, 1_700_000_000 * S) is None  # a bag of 2023
    assert pipeline_latency_ms(0, NOW) is None  # use_sim_time before any /clock


def _snapshot(latencies, sim_time=False):
    stats = PipelineStats()
    for ms in latencies:
        stats.forecast_published(ms, 50.0, {"network": 30.0}, clock_offset_s=None)
    snap = stats.snapshot()
    snap["sim_time"] = sim_time
    return snap


def test_stamps_of_another_clock_read_not_available_not_years():
    snap = _snapshot([None, None])
    assert snap["latency_ms_p95"] is None and snap["stamps_off_clock"] == 2
    assert levels(snap, TH)["latency"] == (
        1, "n/a: input stamps are not this clock's (replay without /clock?)")
    sim = _snapshot([None], sim_time=True)
    assert levels(sim, TH)["latency"][1].startswith("n/a: input stamps are not the sim clock's")
    assert levels(_snapshot([]), TH)["latency"] == (0, "no forecast yet")
    assert levels(_snapshot([100.0, 120.0]), TH)["latency"] == (0, "p95 pipeline latency 119 ms")
    mixed = levels(_snapshot([100.0, None]), TH)["latency"]
    assert mixed == (1, "p95 pipeline latency 100 ms; 1 of the last forecasts' input stamps "
                        "were not this clock's")


def test_the_latency_status_carries_the_engine_and_the_clock():
    stats = PipelineStats()
    stats.set_engine("openvino", "fp32", "openvino fp32: fastest of 3 measured here",
                     "openvino fp32 80.0 ms, torch fp32 90.0 ms", "CPU X: avx2 fma")
    stats.forecast_published(None, 50.0, clock_offset_s=1e8)
    snap = stats.snapshot()
    snap["sim_time"] = False
    status = parse_diagnostics(diagnostic_array(snap, TH, Time(), "forecaster"))
    latency = status["forecaster: latency"]
    assert latency["engine"] == "openvino fp32" and latency["cpu"] == "CPU X: avx2 fma"
    assert latency["engine_reason"].endswith("fastest of 3 measured here")
    assert latency["clock_offset_s"] == "100000000.000" and latency["stamps_off_clock"] == "1"
    assert latency["latency_ms_p95"] == "" and latency["_message"].startswith("n/a")


def test_stage_times_are_medians_over_the_forecasts_that_ran_them():
    stats = PipelineStats(window=4)
    for network, render in [(900.0, None), (30.0, 20.0), (40.0, None), (50.0, 24.0),
                            (35.0, None)]:  # the first falls out of the window of 4
        stages = {"network": network}
        if render is not None:
            stages["render"] = render
        stats.forecast_published(10.0, 50.0, stages, clock_offset_s=0.0)
    stage_ms = stats.snapshot()["stage_ms"]
    assert stage_ms == {"network": 37.5, "render": 22.0}
    diag = parse_diagnostics(diagnostic_array(stats.snapshot() | {"sim_time": False}, TH,
                                              Time(), "forecaster"))
    assert float(diag["forecaster: latency"]["stage_network_ms"]) == 37.5
