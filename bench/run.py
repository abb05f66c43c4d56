"""
Benchmark harness behind `make bench`: runs every bench/bench_*.py and merges results.

    .venv/bin/python bench/run.py [--out bench/results.json] [--only NAME] [--timeout S]

Each module defines ``run() -> dict`` returning its own top-level section(s), e.g.
{"render": {...}}. Every module runs in its own Python process, so that thread settings,
compiled-kernel caches and the peak-memory figure (ru_maxrss) of one module never leak
into another, and a module that crashes or fails to import cannot take the others down.
The dicts are deep-merged into --out together with a "machine" section (CPU model, core
count, library versions, load average before and after). A failing module is reported
under "errors" (with its traceback) and makes the harness exit non-zero at the end.

--only NAME (``render`` or ``bench_render``) runs one module and updates its sections in
an existing --out file, keeping the others.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import importlib.util
import json
import os
import platform
import subprocess
import sys
import tempfile
import traceback
from pathlib import Path

BENCH_DIR = Path(__file__).resolve().parent
REPO = BENCH_DIR.parent


def discover(bench_dir: Path = BENCH_DIR) -> list[str]:
    """Return the module names bench_*.py in ``bench_dir``, sorted."""
    return sorted(p.stem for p in Path(bench_dir).glob("bench_*.py"))


def deep_merge(into: dict, new: dict) -> dict:
    """Merge ``new`` into ``into`` recursively (dicts merge, other values replace)."""
    for key, value in new.items():
        if isinstance(value, dict) and isinstance(into.get(key), dict):
            deep_merge(into[key], value)
        else:
            into[key] = value
    return into


def machine_info() -> dict:
    """Describe what the figures were measured on."""
    info = {"platform": platform.platform(), "python": platform.python_version(),
            "cpu_count": os.cpu_count(), "cpu_model": _cpu_model()}
    for lib in ("numpy", "torch", "numba", "openvino", "onnxruntime"):
        try:
            info[lib] = __import__(lib).__version__
        except Exception as exc:  # the harness reports, it does not need them
            info[lib] = f"unavailable ({exc})"
    info["cpu_features"] = _cpu_features()
    return info


def _cpu_features() -> dict:
    """Return the CPU's instruction sets that the inference engines care about."""
    try:
        if str(REPO) not in sys.path:
            sys.path.insert(0, str(REPO))
        from occ_forecast_ros.core import engines  # the package's own reading of the flags
        return {**engines.cpu_features().to_dict(),
                "openvino_capabilities": list(engines.openvino_capabilities())}
    except Exception as exc:  # the harness reports, it does not need them
        return {"unavailable": f"{type(exc).__name__}: {exc}"}


def _cpu_model() -> str:
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, timeout=10).stdout
        for line in out.splitlines():
            if line.startswith("Model name:"):
                return line.split(":", 1)[1].strip()
    except (OSError, subprocess.SubprocessError):
        pass
    return platform.processor() or "unknown"


def _load() -> float:
    return round(os.getloadavg()[0], 2)


def run_module_here(name: str, bench_dir: Path = BENCH_DIR) -> dict:
    """Import <bench_dir>/<name>.py and call its run(); used inside the child process."""
    path = Path(bench_dir) / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"bench_modules.{name}", path)
    module = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(REPO))
    spec.loader.exec_module(module)
    if not callable(getattr(module, "run", None)):
        raise TypeError(f"{path} defines no run() function")
    result = module.run()
    if not isinstance(result, dict):
        raise TypeError(f"{path}: run() returned {type(result).__name__}, expected a dict")
    return result


def _child(name: str, out: Path, bench_dir: Path) -> int:
    try:
        payload = {"result": run_module_here(name, bench_dir)}
        code = 0
    except BaseException:  # report everything, including SystemExit from a module
        payload = {"error": traceback.format_exc()}
        code = 1
    out.write_text(json.dumps(payload, default=_json_default))
    return code


def _json_default(value):
    try:  # numpy scalars and arrays
        return value.tolist()
    except AttributeError:
        return str(value)


def run_module(name: str, timeout: float | None,
               bench_dir: Path = BENCH_DIR) -> tuple[dict | None, str | None]:
    """Run one module in a fresh interpreter: (result, None) or (None, error text)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "result.json"
        cmd = [sys.executable, str(Path(__file__).resolve()), "--child", name, "--out", str(out),
               "--bench-dir", str(bench_dir)]
        try:
            proc = subprocess.run(cmd, cwd=REPO, timeout=timeout, stdout=sys.stderr,
                                  stderr=subprocess.PIPE, text=True)
        except subprocess.TimeoutExpired:
            return None, f"timed out after {timeout} s"
        sys.stderr.write(proc.stderr)
        if not out.exists():
            return None, (f"process exited with code {proc.returncode} without a result; "
                          f"stderr tail:\n{proc.stderr[-4000:]}")
        payload = json.loads(out.read_text())
    if "error" in payload:
        return None, payload["error"]
    return payload["result"], None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument("--out", type=Path, default=BENCH_DIR / "results.json")
    ap.add_argument("--only", help="run one module: NAME or bench_NAME")
    ap.add_argument("--timeout", type=float, default=None,
                    help="seconds allowed per module (default: no limit)")
    ap.add_argument("--bench-dir", type=Path, default=BENCH_DIR,
                    help="folder holding the bench_*.py modules (default: this one)")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        return _child(args.child, args.out, args.bench_dir)

    names = discover(args.bench_dir)
    results: dict = {}
    if args.only:
        wanted = args.only if args.only.startswith("bench_") else f"bench_{args.only}"
        if wanted not in names:
            print(f"bench/run.py: no module {wanted}.py in {args.bench_dir} "
                  f"(have: {', '.join(names) or 'none'})", file=sys.stderr)
            return 2
        names = [wanted]
        if args.out.exists():  # update this module's sections, keep the others
            try:
                results = json.loads(args.out.read_text())
            except json.JSONDecodeError:
                print(f"bench/run.py: {args.out} is not valid JSON; starting afresh",
                      file=sys.stderr)
        results.get("errors", {}).pop(wanted, None)
    else:
        results.pop("errors", None)

    load_before = _load()
    failed = []
    for name in names:
        print(f"bench/run.py: {name} ...", file=sys.stderr, flush=True)
        result, error = run_module(name, args.timeout, args.bench_dir)
        if error is None:
            if args.only:  # its sections as measured now: no key of an earlier run stays
                results.update(result)
            else:
                deep_merge(results, result)
        else:
            failed.append(name)
            results.setdefault("errors", {})[name] = error
            print(f"bench/run.py: {name} FAILED:\n{error}", file=sys.stderr)
    machine = machine_info()
    machine.update(load_1min_before=load_before, load_1min_after=_load(),
                   finished_utc=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
                   command=" ".join([Path(sys.executable).name, "bench/run.py"] +
                                    (argv if argv is not None else sys.argv[1:])))
    results["machine"] = deep_merge(results.get("machine", {}), machine)
    if not results.get("errors"):
        results.pop("errors", None)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.out.with_suffix(args.out.suffix + ".tmp")
    tmp.write_text(json.dumps(results, indent=2, sort_keys=True, default=_json_default) + "\n")
    tmp.replace(args.out)
    print(f"bench/run.py: wrote {args.out}" +
          (f"; FAILED: {', '.join(failed)}" if failed else ""), file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
