"""
int8 calibrated on the Forecaster's own first sweeps (online/live_int8.py).

A Forecaster with precision auto and no calibration bag collects its first input grids,
quantizes the network on them in the background, times both engines in place and keeps
the faster; every forecast meanwhile comes out, and a failed quantization is named.
"""
from __future__ import annotations

import re
from functools import partial

import numpy as np
import pytest
import torch

from helpers import configs
from occ_forecast_ros.config import GridConfig
from occ_forecast_ros.core import engines
from occ_forecast_ros.io.frames import Frame
from occ_forecast_ros.learning.model import OccupancyNet, prepare_for_inference
from occ_forecast_ros.online import live_int8
from occ_forecast_ros.online.forecaster import Forecaster

GRID = GridConfig((-8.0, 8.0), (-8.0, 8.0), (-2.0, 2.0), 0.5)
tiny_config = partial(configs.tiny_config, grid=GRID, period=0.1)

needs_int8 = pytest.mark.skipif("INT8" not in engines.openvino_capabilities(),
                                reason="OpenVINO runs no int8 on this CPU")


def frame(k: int) -> Frame:
    rng = np.random.default_rng(k)
    az = rng.uniform(-np.pi, np.pi, 3000)
    pts = np.stack([6 * np.cos(az), 6 * np.sin(az), rng.uniform(-1.5, 1.5, 3000)], axis=1)
    pose = np.eye(4)
    pose[0, 3] = 0.3 * k
    return Frame(stamp_ns=k * 100_000_000, points=pts.astype(np.float32),
                 T_world_sensor=pose, frame_id="lidar")


def auto_forecaster(**kwargs) -> Forecaster:
    config = tiny_config()
    torch.manual_seed(0)
    with torch.inference_mode():
        net = prepare_for_inference(OccupancyNet(config))
    return Forecaster(net, config, sensor="vlp16", max_rays=500, backend="auto",
                      precision="auto", **kwargs)


def forecast_until_decided(fc: Forecaster, first: int, limit: int = 40) -> list:
    out = []
    for k in range(first, first + limit):
        fc.add_frame(frame(k))
        out.append(fc.forecast())
        if fc.live_int8 is None:
            return out
        fc.live_int8.join(timeout=60)  # let the background quantization finish in the test
    raise AssertionError(f"no decision after {limit} forecasts: {fc.live_int8.state}")


@needs_int8
def test_int8_is_calibrated_on_the_first_sweeps_and_kept_when_faster(monkeypatch):
    fc = auto_forecaster()
    started = fc.selection
    assert fc.live_int8 is not None and fc.live_int8.state == "collecting"
    assert live_int8.INT8 not in started.times_ms  # no bag: auto could not time int8
    # The start-up selection's ONNX export is quantized; the model is not exported again.
    assert started.onnx_model
    monkeypatch.setattr(engines, "export_onnx", lambda *a: pytest.fail("exported again"))
    fc.live_int8 = live_int8.LiveInt8(fc.model, started, count=3, trial_passes=2)
    for k in range(3):
        fc.add_frame(frame(k))
    forecasts = forecast_until_decided(fc, 3)
    assert len(forecasts) >= 3 + 2 * 2 - 2  # 3 to collect, then 2 passes of each engine
    sel = fc.selection
    assert sel is not started and fc.engine is sel.engine
    timed = {live_int8.INT8, started.engine.name}
    assert {f"{n} (in the node)" for n in timed} <= set(sel.times_ms)
    faster = min(timed, key=lambda n: sel.times_ms[f"{n} (in the node)"])
    assert sel.engine.name == faster
    assert sel.reason.startswith(f"{faster}: faster than ")
    assert re.search(r"first 3 sweeps in \d+\.\d s \(", sel.reason), sel.reason
    assert sel.reason.endswith(started.reason)
    for out in forecasts:  # every forecast came out, whichever engine made it
        assert out.sigma.shape[0] == 2 and np.all(out.sigma >= 0)


@needs_int8
def test_a_failed_quantization_keeps_the_engine_and_says_why(monkeypatch):
    fc = auto_forecaster()
    started = fc.selection
    fc.live_int8 = live_int8.LiveInt8(fc.model, started, count=3)

    def broken(*args, **kwargs):
        raise RuntimeError("NNCF statistics failed")

    monkeypatch.setattr(engines, "build_engine", broken)
    for k in range(3):
        fc.add_frame(frame(k))
    forecast_until_decided(fc, 3)
    assert fc.engine is started.engine
    assert fc.selection.failed[live_int8.INT8] == "RuntimeError: NNCF statistics failed"


@needs_int8
def test_the_calibrated_network_is_saved_and_the_next_start_times_it_at_start_up(tmp_path):
    first = auto_forecaster()
    calibrated = first.live_int8 = live_int8.LiveInt8(first.model, first.selection, count=3,
                                                      trial_passes=2, cache_dir=tmp_path)
    for k in range(3):
        first.add_frame(frame(k))
    forecast_until_decided(first, 3)
    entry, = tmp_path.iterdir()
    assert sorted(p.name for p in entry.iterdir()) == ["network.bin", "network.xml"]
    assert "first 3 sweeps in " in first.selection.reason
    assert f", saved to {entry}" in first.selection.reason
    cache = live_int8.Int8Cache(tmp_path, first.selection.onnx_model)
    x = engines.example_input(tiny_config(), seed=3)
    assert torch.equal(cache.load()(x), calibrated.int8(x))  # the same int8 network

    # The next start on the same network: the saved int8 is a start-up candidate, timed
    # with the others before the first sweep; nothing is collected, calibrated or tried.
    second = auto_forecaster(int8_cache_dir=tmp_path)
    assert second.live_int8 is None and second.int8_skipped == ""
    assert live_int8.INT8 in second.selection.times_ms
    assert f"; int8 calibrated at an earlier start ({entry})" in second.selection.reason
    for k in range(3):
        second.add_frame(frame(k))
    assert second.forecast() is not None and second.live_int8 is None
    assert list(tmp_path.iterdir()) == [entry]  # nothing saved twice, no staging left


@needs_int8
def test_a_saved_network_that_does_not_load_is_calibrated_and_saved_again(tmp_path):
    fc = auto_forecaster()
    cache = live_int8.Int8Cache(tmp_path, fc.selection.onnx_model)
    cache.entry.mkdir()
    cache.xml.write_text("<net>torn")
    fc = auto_forecaster(int8_cache_dir=tmp_path)
    assert "the int8 network saved at an earlier start did not load (" in fc.int8_skipped
    assert live_int8.INT8 not in fc.selection.times_ms
    assert fc.live_int8 is not None and fc.live_int8.state == "collecting"
    fc.live_int8 = live_int8.LiveInt8(fc.model, fc.selection, count=3, trial_passes=2,
                                      cache_dir=tmp_path)
    for k in range(3):
        fc.add_frame(frame(k))
    forecast_until_decided(fc, 3)
    assert f", saved to {cache.entry}" in fc.selection.reason
    assert live_int8.Int8Cache(tmp_path, fc.selection.onnx_model).load() is not None


@needs_int8
def test_a_cache_folder_that_cannot_be_written_leaves_int8_running_and_says_so(tmp_path):
    blocked = tmp_path / "a_file"
    blocked.write_text("not a folder")
    fc = auto_forecaster()
    fc.live_int8 = live_int8.LiveInt8(fc.model, fc.selection, count=3, trial_passes=2,
                                      cache_dir=blocked)
    for k in range(3):
        fc.add_frame(frame(k))
    forecast_until_decided(fc, 3)
    assert live_int8.INT8 + " (in the node)" in fc.selection.times_ms  # int8 was timed
    assert re.search(rf", not saved to {re.escape(str(blocked))}/\w+ \((FileExistsError|"
                     rf"NotADirectoryError): ", fc.selection.reason), fc.selection.reason


def test_not_wanted_when_int8_was_timed_named_or_turned_off():
    assert auto_forecaster(live_int8=False).live_int8 is None
    config = tiny_config()
    net = OccupancyNet(config).eval()
    named = Forecaster(net, config, backend="torch", precision="fp32")
    assert named.live_int8 is None  # precision named: nothing to choose
    fc = auto_forecaster()
    if fc.live_int8 is not None:  # a selection that timed int8 already needs no second try
        timed = fc.selection.times_ms | {live_int8.INT8: 1.0}
        sel = type(fc.selection)(fc.selection.engine, ("auto", "auto"), "x", fc.selection.cpu,
                                 timed)
        assert not live_int8.wanted(sel, torch.device("cpu"))
