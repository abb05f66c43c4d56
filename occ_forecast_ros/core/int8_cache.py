"""
int8 networks kept on disk, so that a start-up times them with the other engines.

Calibrating int8 takes seconds of NNCF, which a node should not spend on the latency
path. Two places hold a network quantized already; `find_saved_int8` looks in both, and
the start-up selection (engines.select_engine) times what it finds beside fp32:

* **Beside the checkpoint**: ``models/cpu-1s.pt`` -> ``models/cpu-1s.int8/``, written by
  ``occ-forecast quantize`` on bags of the sensor's drives (the shipped checkpoints come
  with one, calibrated on the simulated training bag). Its ``int8.json`` names the
  checkpoint's sha256: a retrained checkpoint does not use the int8 network of the old one.
* **The cache** (`Int8Cache`): a node with precision auto and neither of those calibrates
  int8 on its own first sweeps (online/live_int8.py) and saves it here for its next start.
  The entry is named by a hash of the network's ONNX export (its weights and input shape)
  and of the OpenVINO and NNCF versions: another checkpoint, or an upgrade, calibrates again.

Each is a folder holding ``network.xml`` and ``network.bin``, written in a temporary
folder beside it and renamed into place, so a reader sees a whole one or none, and two
nodes saving the same network at once keep one of them.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
from importlib.metadata import version
from pathlib import Path

from .engines import OpenVinoEngine, openvino_capabilities

__all__ = ["Int8Cache", "default_directory", "beside", "write_beside", "load_beside",
           "find_saved_int8", "saved_int8_applies"]

IR_NAME = "network.xml"
MANIFEST_NAME = "int8.json"


def default_directory() -> Path:
    """``$ROS_HOME/occ_forecast_ros/int8`` (ROS_HOME defaults to ~/.ros, as in ROS 2)."""
    ros_home = os.environ.get("ROS_HOME") or os.path.join(os.path.expanduser("~"), ".ros")
    return Path(ros_home) / "occ_forecast_ros" / "int8"


def _versions() -> dict[str, str]:
    # From the installed metadata: importing NNCF takes about 3 s, which a start-up that
    # only loads the saved network need not pay.
    return {"openvino": version("openvino"), "nncf": version("nncf")}


def saved_int8_applies(backend: str, precision: str, device, calibration) -> bool:
    """Whether a saved int8 network can be the int8 candidate of a start-up selection."""
    return (not calibration and backend in ("auto", "openvino")
            and precision in ("auto", "int8") and device.type == "cpu"
            and bool(openvino_capabilities()))


def _sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _write_folder(folder: Path, write, replace: bool) -> None:
    """Fill a staging folder with ``write(staging)``, then rename it to ``folder``."""
    folder.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{folder.name}-", dir=folder.parent))
    old = None
    try:
        os.chmod(staging, 0o755)  # mkdtemp's 0700 would hide a shared model folder's network
        write(staging)
        if replace and folder.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{folder.name}-old-", dir=folder.parent))
            os.rename(folder, old / folder.name)
        os.rename(staging, folder)  # atomic; fails when the folder exists
    except OSError:
        if replace or not (folder / IR_NAME).is_file():
            raise
    finally:
        shutil.rmtree(staging, ignore_errors=True)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)


# ------------------------------------------------------------ beside the checkpoint
def beside(checkpoint: str | Path) -> Path:
    """Return the folder of a checkpoint's int8 network: ``cpu-1s.pt`` -> ``cpu-1s.int8``."""
    return Path(checkpoint).with_suffix(".int8")


def write_beside(checkpoint: str | Path, engine: OpenVinoEngine, calibration: dict) -> Path:
    """Save ``engine`` (int8, quantized from ``checkpoint``) beside it; replace what is there."""
    checkpoint = Path(checkpoint)
    manifest = {"checkpoint": checkpoint.name, "checkpoint_sha256": _sha256(checkpoint),
                "calibration": calibration, **_versions()}

    def write(staging: Path) -> None:
        engine.save(staging / IR_NAME)
        (staging / MANIFEST_NAME).write_text(json.dumps(manifest, indent=1) + "\n")

    folder = beside(checkpoint)
    _write_folder(folder, write, replace=True)
    return folder


def load_beside(checkpoint: str | Path, threads: int = 0) -> tuple[OpenVinoEngine | None, str]:
    """
    Return the int8 network beside ``checkpoint`` and where it came from.

    (None, "") when there is none; (None, why) when the one there is not this
    checkpoint's or does not load.
    """
    folder = beside(checkpoint)
    if not (folder / IR_NAME).is_file():
        return None, ""
    try:
        manifest = json.loads((folder / MANIFEST_NAME).read_text())
        sha = manifest["checkpoint_sha256"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        return None, (f"{folder} was not used: its {MANIFEST_NAME} does not say which "
                      f"checkpoint it was quantized from ({type(exc).__name__}: {exc})")
    actual = _sha256(checkpoint)
    if sha != actual:
        return None, (f"{folder} was not used: it was quantized from another checkpoint "
                      f"(sha256 {sha[:12]}, not {actual[:12]}); run occ-forecast quantize "
                      f"again")
    try:
        engine = OpenVinoEngine(folder / IR_NAME, "int8", threads)
    except Exception as exc:  # a torn folder, or an IR this OpenVINO cannot read
        return None, f"{folder} was not used: it does not load ({type(exc).__name__}: {exc})"
    cal = manifest.get("calibration") or {}
    on = f", calibrated on {', '.join(cal['bags'])}" if cal.get("bags") else ""
    return engine, f"int8 quantized for the checkpoint ({folder}{on})"


class Int8Cache:
    """The int8 entry of one network (``onnx_model``, its ONNX export) in ``directory``."""

    def __init__(self, directory: str | Path, onnx_model: bytes):
        self.directory = Path(directory).expanduser()
        versions = ", ".join(f"{k} {v}" for k, v in _versions().items()).encode()
        key = hashlib.sha256(onnx_model + b"\0" + versions).hexdigest()[:20]
        self.entry = self.directory / key

    @property
    def xml(self) -> Path:
        return self.entry / IR_NAME

    def load(self, threads: int = 0) -> OpenVinoEngine | None:
        """Return the saved int8 engine, None when there is none; raise when it does not load."""
        if not self.xml.is_file():
            return None
        return OpenVinoEngine(self.xml, "int8", threads)

    def discard(self) -> None:
        """Remove the entry (one that does not load), so that it can be saved again."""
        shutil.rmtree(self.entry, ignore_errors=True)

    def save(self, engine: OpenVinoEngine) -> None:
        """Keep ``engine``'s quantized graph; an entry already there stays as it is."""
        _write_folder(self.entry, lambda staging: engine.save(staging / IR_NAME),
                      replace=False)


def find_saved_int8(checkpoint: str | Path | None, cache: Int8Cache | None,
                    threads: int = 0) -> tuple[OpenVinoEngine | None, str]:
    """
    Return a saved int8 network of the checkpoint and a line for the selection's reason.

    Beside the checkpoint first, then the cache. The line says where the network came
    from, or (None, ...) why one found was not used ("" when there was none). A cache
    entry that does not load is removed, so that live int8 calibrates and saves it again.
    """
    notes = []
    if checkpoint is not None:
        engine, note = load_beside(checkpoint, threads)
        if engine is not None:
            return engine, note
        notes.append(note)
    if cache is not None:
        try:
            engine = cache.load(threads)
        except Exception as exc:  # a torn or foreign entry: calibrate and save again
            cache.discard()
            notes.append(f"the int8 network saved at an earlier start did not load "
                         f"({type(exc).__name__}: {exc})")
        else:
            if engine is not None:
                return engine, f"int8 calibrated at an earlier start ({cache.entry})"
    return None, "; ".join(n for n in notes if n)
