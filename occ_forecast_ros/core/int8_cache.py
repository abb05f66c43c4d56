"""
int8 networks calibrated in the node, kept on disk for its next start-up.

A node with precision auto and no calibration bag calibrates int8 on its own first
sweeps (online/live_int8.py): seconds of NNCF on a busy CPU, during which it forecasts
with a slower engine. The quantized graph is saved here, so that the next start on the
same network goes straight to timing it against the fp32 engine in place. The entry is
named by a hash of the network's ONNX export (its weights and input shape) and of the
OpenVINO and NNCF versions: another checkpoint, or an upgrade, calibrates again.

Each entry is a folder ``<key>/`` holding ``network.xml`` and ``network.bin``. It is
written in a temporary folder beside it and renamed into place, so a reader sees a
whole entry or none, and two nodes saving the same network at once keep one of them.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
from importlib.metadata import version
from pathlib import Path

from .engines import OpenVinoEngine

__all__ = ["Int8Cache", "default_directory"]

IR_NAME = "network.xml"


def default_directory() -> Path:
    """``$ROS_HOME/occ_forecast_ros/int8`` (ROS_HOME defaults to ~/.ros, as in ROS 2)."""
    ros_home = os.environ.get("ROS_HOME") or os.path.join(os.path.expanduser("~"), ".ros")
    return Path(ros_home) / "occ_forecast_ros" / "int8"


def _versions() -> bytes:
    # From the installed metadata: importing NNCF takes about 3 s, which a start-up that
    # only loads the saved network need not pay.
    return f"openvino {version('openvino')}, nncf {version('nncf')}".encode()


class Int8Cache:
    """The int8 entry of one network (``onnx_model``, its ONNX export) in ``directory``."""

    def __init__(self, directory: str | Path, onnx_model: bytes):
        self.directory = Path(directory).expanduser()
        key = hashlib.sha256(onnx_model + b"\0" + _versions()).hexdigest()[:20]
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
        self.directory.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{self.entry.name}-", dir=self.directory))
        try:
            engine.save(staging / IR_NAME)
            os.rename(staging, self.entry)  # atomic; fails when the entry exists
        except OSError:
            if not self.xml.is_file():
                raise
        finally:
            shutil.rmtree(staging, ignore_errors=True)
