"""bench/run.py: merging module results, isolating and reporting failing modules."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
RUN = REPO / "bench" / "run.py"

GOOD = '''
def run():
    return {"alpha": {"rays_per_s": 10.0, "nested": {"a": 1}}, "machine": {"extra": "x"}}
'''
OTHER = '''
def run():
    return {"alpha": {"nested": {"b": 2}}, "beta": {"ms": 3.5}}
'''
BROKEN_IMPORT = '''
import module_that_does_not_exist_anywhere
def run():
    return {}
'''
BROKEN_RUN = '''
def run():
    raise RuntimeError("bench exploded on purpose")
'''


def harness(tmp_path, *args):
    return subprocess.run([sys.executable, str(RUN), "--bench-dir", str(tmp_path), *args],
                          capture_output=True, text=True, timeout=120)


def write(tmp_path, **modules):
    for name, text in modules.items():
        (tmp_path / f"bench_{name}.py").write_text(text)


def test_merges_all_modules_and_adds_machine_info(tmp_path):
    write(tmp_path, good=GOOD, other=OTHER)
    out = tmp_path / "results.json"
    proc = harness(tmp_path, "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    res = json.loads(out.read_text())
    assert res["alpha"] == {"rays_per_s": 10.0, "nested": {"a": 1, "b": 2}}
    assert res["beta"] == {"ms": 3.5}
    assert res["machine"]["extra"] == "x"
    assert res["machine"]["cpu_count"] >= 1 and res["machine"]["cpu_model"]
    assert "errors" not in res


def test_failing_modules_are_reported_and_the_rest_still_runs(tmp_path):
    write(tmp_path, a_broken_import=BROKEN_IMPORT, b_good=GOOD, c_broken_run=BROKEN_RUN)
    out = tmp_path / "results.json"
    proc = harness(tmp_path, "--out", str(out))
    assert proc.returncode != 0
    res = json.loads(out.read_text())
    assert res["alpha"]["rays_per_s"] == 10.0
    assert "module_that_does_not_exist_anywhere" in res["errors"]["bench_a_broken_import"]
    assert "bench exploded on purpose" in res["errors"]["bench_c_broken_run"]
    assert "FAILED" in proc.stderr


def test_only_updates_one_module_and_keeps_the_rest(tmp_path):
    write(tmp_path, good=GOOD, other=OTHER)
    out = tmp_path / "results.json"
    out.write_text(json.dumps({"kept": {"v": 1}, "beta": {"ms": 99.0},
                               "errors": {"bench_other": "old failure"}}))
    proc = harness(tmp_path, "--out", str(out), "--only", "other")
    assert proc.returncode == 0, proc.stderr
    res = json.loads(out.read_text())
    assert res["kept"] == {"v": 1} and res["beta"] == {"ms": 3.5}
    assert "alpha" in res and "rays_per_s" not in res["alpha"]  # good did not run
    assert "errors" not in res
    proc = harness(tmp_path, "--out", str(out), "--only", "missing")
    assert proc.returncode == 2 and "no module bench_missing.py" in proc.stderr
