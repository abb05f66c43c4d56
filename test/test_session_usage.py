"""The CPU figures of a measured node run (ros/session.py CpuUsage), on a real process."""
from __future__ import annotations

import os
import subprocess
import sys
import time

from occ_forecast_ros.ros.session import CpuUsage, machine_cpu_s, process_cpu_s

# Busy on one core for 1.5 s, then idle.
BUSY = "import time\nend = time.perf_counter() + 1.5\nwhile time.perf_counter() < end: pass\n" \
       "time.sleep(30)\n"


def test_a_busy_process_reads_as_about_one_core_and_an_idle_one_as_none():
    proc = subprocess.Popen([sys.executable, "-c", BUSY])
    try:
        usage = CpuUsage(proc.pid)
        time.sleep(1.0)
        busy = usage.figures()
        time.sleep(1.5)  # now idle
        idle_from = CpuUsage(proc.pid)
        time.sleep(0.5)
        idle = idle_from.figures()
    finally:
        proc.kill()
        proc.wait()
    # One core while it spins (the scheduler may share it on a loaded machine).
    assert 0.4 < busy["node_cores"] <= 1.05, busy
    assert idle["node_cores"] < 0.05, idle
    assert busy["cores"] == os.cpu_count() and 0.9 < busy["span_s"] < 3
    # The spinning process keeps at least its share of the machine busy.
    assert 0.4 / os.cpu_count() < busy["machine_busy"] <= 1.0
    assert 0 <= busy["subscriber_cores"] < 0.5  # this test only sleeps


def test_machine_and_process_counters_only_grow():
    busy, total = machine_cpu_s()
    me = process_cpu_s(os.getpid())
    sum(i * i for i in range(2_000_000))  # some work of this process
    busy2, total2 = machine_cpu_s()
    assert 0 <= busy <= total and busy2 >= busy and total2 > total
    assert process_cpu_s(os.getpid()) > me
