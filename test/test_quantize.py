"""
A checkpoint's int8 network, quantized ahead of time (`occ-forecast quantize`).

It is written beside the checkpoint (core/int8_cache.py), the Forecaster and evaluate
time it with the other engines at start-up, and it is used only with the very checkpoint
it was quantized from. The shipped checkpoints carry one each.
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from helpers.bags import write_street_bag
from helpers.checkpoints import make_checkpoint
from occ_forecast_ros.cli import main as cli_main
from occ_forecast_ros.core import engines, int8_cache
from occ_forecast_ros.online.forecaster import Forecaster, ForecasterOptions

REPO = Path(__file__).resolve().parents[1]
INT8 = "openvino int8"

needs_int8 = pytest.mark.skipif("INT8" not in engines.openvino_capabilities(),
                                reason="OpenVINO runs no int8 on this CPU")


@pytest.fixture(scope="module")
def quantized(tmp_path_factory) -> Path:
    """Quantize a tiny checkpoint on a street bag; return it (its int8 network beside it)."""
    tmp = tmp_path_factory.mktemp("quantize")
    ckpt = make_checkpoint(tmp / "tiny.pt")
    bag = tmp / "street.mcap"
    write_street_bag(bag, n_frames=20)
    assert cli_main(["quantize", "--checkpoint", str(ckpt), "--samples", "3", "--stride", "2",
                     str(bag)]) == 0
    return ckpt


def auto_options(**kwargs) -> ForecasterOptions:
    return ForecasterOptions(device="cpu", backend="auto", precision="auto", warm_up=False,
                             **kwargs)


@needs_int8
def test_quantize_writes_the_network_beside_the_checkpoint_with_its_origin(quantized, capsys):
    folder = quantized.with_suffix(".int8")
    assert sorted(p.name for p in folder.iterdir()) == [
        "int8.json", "network.bin", "network.xml"]
    manifest = json.loads((folder / "int8.json").read_text())
    assert manifest["checkpoint"] == "tiny.pt"
    assert manifest["checkpoint_sha256"] == int8_cache._sha256(quantized)
    assert manifest["calibration"]["samples"] == 3
    assert manifest["calibration"]["bags"][0].endswith("street.mcap")
    assert set(manifest) >= {"openvino", "nncf"}
    assert [p.name for p in quantized.parent.iterdir() if p.name.startswith(".")] == []


@needs_int8
def test_the_forecaster_times_the_checkpoints_int8_network_at_start_up(quantized):
    fc = Forecaster.from_checkpoint(quantized, auto_options())
    sel = fc.selection
    assert INT8 in sel.times_ms and fc.live_int8 is None and fc.int8_skipped == ""
    assert f"; int8 quantized for the checkpoint ({quantized.with_suffix('.int8')}, " \
           f"calibrated on " in sel.reason
    # Named, int8 needs no calibration bag when the checkpoint has its network.
    named = Forecaster.from_checkpoint(quantized, ForecasterOptions(
        device="cpu", backend="openvino", precision="int8", warm_up=False))
    assert named.engine.name == INT8 and named.selection.reason.startswith(
        f"{INT8}: asked for; int8 quantized for the checkpoint")


@needs_int8
def test_another_checkpoints_int8_network_is_not_used_and_the_node_says_why(quantized,
                                                                            tmp_path):
    other = make_checkpoint(tmp_path / "tiny.pt", density_bias=0.5)  # retrained, say
    shutil.copytree(quantized.with_suffix(".int8"), other.with_suffix(".int8"))
    fc = Forecaster.from_checkpoint(other, auto_options())
    assert INT8 not in fc.selection.times_ms
    assert fc.int8_skipped.startswith(f"{other.with_suffix('.int8')} was not used: it was "
                                      f"quantized from another checkpoint (sha256 ")
    assert fc.int8_skipped.endswith("run occ-forecast quantize again")
    assert fc.live_int8 is not None  # calibrated on its own first sweeps instead
    with pytest.raises(engines.EngineError, match="or quantize the checkpoint ahead of time"):
        Forecaster.from_checkpoint(other, ForecasterOptions(
            device="cpu", backend="openvino", precision="int8", warm_up=False))


@needs_int8
def test_a_torn_int8_folder_is_named_and_skipped(quantized, tmp_path):
    ckpt = tmp_path / "tiny.pt"
    shutil.copy2(quantized, ckpt)
    folder = shutil.copytree(quantized.with_suffix(".int8"), ckpt.with_suffix(".int8"))
    (folder / "network.bin").write_bytes(b"torn")
    engine, note = int8_cache.load_beside(ckpt)
    assert engine is None and note.startswith(f"{folder} was not used: it does not load (")
    (folder / "int8.json").write_text("{")
    engine, note = int8_cache.load_beside(ckpt)
    assert engine is None and "its int8.json does not say which checkpoint" in note


@needs_int8
def test_evaluate_uses_the_checkpoints_int8_network(quantized, tmp_path, capsys):
    bag = tmp_path / "street.mcap"
    write_street_bag(bag, n_frames=8)
    assert cli_main(["evaluate", "--checkpoint", str(quantized), "--backend", "openvino",
                     "--precision", "int8", "--out", str(tmp_path / "eval"), "--no-progress",
                     "--plots", "0", str(bag)]) == 0
    err = capsys.readouterr().err
    assert "network: openvino int8 (openvino int8: asked for; int8 quantized for the " \
           "checkpoint" in err


def test_quantize_names_a_missing_checkpoint_bag_and_bad_counts(tmp_path, capsys):
    ckpt = make_checkpoint(tmp_path / "tiny.pt")
    missing = tmp_path / "missing.pt"
    assert cli_main(["quantize", "--checkpoint", str(missing), str(tmp_path)]) == 2
    assert f"occ-forecast quantize: error: checkpoint {missing} does not exist" \
        in capsys.readouterr().err
    assert cli_main(["quantize", "--checkpoint", str(ckpt), str(tmp_path / "no.mcap")]) == 2
    assert f"{tmp_path / 'no.mcap'}: no such bag file or folder" in capsys.readouterr().err
    assert cli_main(["quantize", "--checkpoint", str(ckpt), "--samples", "0",
                     str(tmp_path)]) == 2
    assert "--samples 0 and --stride 4 must be >= 1" in capsys.readouterr().err
    short = tmp_path / "short.mcap"
    write_street_bag(short, n_frames=2)  # too short for one sample
    assert cli_main(["quantize", "--checkpoint", str(ckpt), str(short)]) == 2
    assert f"occ-forecast quantize: error: {short}: 2 frames span" in capsys.readouterr().err
    assert not ckpt.with_suffix(".int8").exists()


@needs_int8
def test_quantize_names_the_folder_it_cannot_write(tmp_path, capsys, monkeypatch):
    ckpt = make_checkpoint(tmp_path / "tiny.pt")
    bag = tmp_path / "street.mcap"
    write_street_bag(bag, n_frames=12)

    def read_only(self, xml):
        raise OSError(30, "Read-only file system", str(xml))

    monkeypatch.setattr(engines.OpenVinoEngine, "save", read_only)
    assert cli_main(["quantize", "--checkpoint", str(ckpt), "--samples", "2", str(bag)]) == 2
    err = capsys.readouterr().err
    assert f"occ-forecast quantize: error: cannot write the int8 network beside {ckpt}: " \
           f"[Errno 30] Read-only file system" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["street.mcap", "tiny.pt"]


@pytest.mark.parametrize("ckpt", sorted((REPO / "models").glob("*.pt")), ids=lambda p: p.name)
def test_every_shipped_checkpoint_carries_its_own_int8_network(ckpt):
    """A checkpoint retrained without `make int8` fails here, not silently in the node."""
    manifest = json.loads((ckpt.with_suffix(".int8") / "int8.json").read_text())
    assert manifest["checkpoint_sha256"] == int8_cache._sha256(ckpt), \
        f"{ckpt.with_suffix('.int8')} is another checkpoint's: run make int8"
    assert manifest["calibration"] == {"bags": ["bags/sim_train.mcap"], "samples": 8,
                                       "stride": 4}
