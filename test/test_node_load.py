"""
Load: 120k-point clouds at 20 Hz for 40 s into the CPU-preset network.

The node must stay up with bounded memory and report dropped frames instead of queueing them.

The node subscribes reliably here (input_qos:=reliable): over best-effort UDP loopback a
2 MB cloud is ~30 fragments and DDS itself loses most of them on a busy 2-core machine,
so the node would never see the overload this test is about. Small odometry datagrams
then queue behind cloud fragments on the same socket and arrive late, hence the longer
odom_wait_s.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from helpers.checkpoints import make_checkpoint
from helpers.node import node_command
from helpers.processes import read_json, rss_mb, script_command, start, stop
from helpers.ros_env import isolated_ros_env, wait_until_active
from occ_forecast_ros.config import preset

DURATION_S = 40.0
WARM_UP_S = 15.0


def test_120k_points_at_20hz_bounded_memory_and_drops(tmp_path: Path):
    config = preset("cpu-1s")
    ckpt = make_checkpoint(tmp_path / "cpu.pt", config)
    env = isolated_ros_env()
    node_log = tmp_path / "node.log"
    probe_out, sent_out = tmp_path / "probe.json", tmp_path / "sent.json"
    procs = []
    samples: list[tuple[float, float]] = []
    try:
        node = start(node_command(ckpt, "-p", "input_qos:=reliable", "-p", "odom_wait_s:=1.0"),
                     env, node_log)
        procs.append(node)
        assert wait_until_active(env, node, 120), node_log.read_text()
        probe = start(script_command("node_probe", "--out", str(probe_out),
                                     "--n-output", str(config.horizon.n_output),
                                     "--timeout", str(DURATION_S + 60), "--idle", "5",
                                     "--min-forecasts", "1", "--light", "--input-topic", ""),
                      env, tmp_path / "probe.log")
        procs.append(probe)
        pub = start(script_command("node_publish", "load", "--out", str(sent_out), "--points",
                                   "120000", "--rate", "20", "--duration", str(DURATION_S)),
                    env, tmp_path / "pub.log")
        procs.append(pub)
        t_start = time.monotonic()  # the publisher waits for discovery, then sends at once
        deadline = t_start + DURATION_S + 90
        while pub.poll() is None and time.monotonic() < deadline:
            assert node.poll() is None, "the node died:\n" + node_log.read_text()
            samples.append((time.monotonic() - t_start, rss_mb(node.pid)))
            time.sleep(1.0)
        assert pub.wait(timeout=30) == 0, (tmp_path / "pub.log").read_text()
        assert probe.wait(timeout=60) == 0, (tmp_path / "probe.log").read_text()
        assert node.poll() is None, "the node died:\n" + node_log.read_text()
    finally:
        codes = [stop(p) for p in procs]
    assert codes[0] == 0, node_log.read_text()

    sent, rec = read_json(sent_out), read_json(probe_out)
    n_sent = len(sent["clouds"])
    assert sent["points"] >= 120_000 and n_sent >= 0.8 * DURATION_S * 20
    t = np.array([s[0] for s in samples])
    rss = np.array([s[1] for s in samples])
    (tmp_path / "rss.txt").write_text("\n".join(f"{a:.1f} {b:.1f}" for a, b in samples))
    after = rss[t >= WARM_UP_S]
    assert len(after) >= 20
    # Growth = the last 10 s against the first 10 s after warm-up (medians: RSS moves by
    # a few tens of MB from one sample to the next as 2 MB frames come and go).
    growth = np.median(after[-10:]) - np.median(after[:10])
    assert growth < 100.0, f"RSS grew {growth:.0f} MB after warm-up: {np.round(after).tolist()}"
    assert after.max() - after.min() < 200.0, np.round(after).tolist()

    inp = rec["diagnostics"][-1]["forecaster: input"]
    clouds, forecasts = int(inp["clouds"]), int(inp["forecasts"])
    dropped = int(inp["dropped_frames"])
    assert clouds >= 0.8 * n_sent, (clouds, n_sent)
    assert forecasts >= 10 and len(rec["occupancy"]) >= 10
    # Inference cannot keep up with 20 Hz of 120k points on this CPU: the node says so.
    assert dropped > 0 and forecasts + dropped <= clouds
    assert any(float(d.get("drop_ratio", 0)) > 0 for d in rec["diagnostics_all"])
    # No queue builds up: the last forecasts are as fresh as the early ones.
    lat = np.array(rec["latency_ms"])
    assert np.median(lat[-10:]) < 3000.0, lat[-10:]
    assert np.median(lat[-10:]) < 3 * np.median(lat[: max(10, len(lat) // 3)]) + 500.0
