"""Trainer: one-batch overfit, exact resume after SIGKILL, config stored in the checkpoint."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

from helpers.checkpoints import SHIPPED_CPU_1S
from helpers.processes import with_test_path
from helpers.training import synthetic_samples, training_config
from occ_forecast_ros.learning.checkpoint import load_checkpoint, read_checkpoint
from occ_forecast_ros.cli import main as cli_main
from occ_forecast_ros.config import Config, load_config
from occ_forecast_ros.core.batch import collate_samples
from occ_forecast_ros.learning.model import OccupancyNet
from helpers.images import image_is_blank
from occ_forecast_ros.sim.simulate import simulate
from occ_forecast_ros.learning.train import TrainOptions, forward_loss, train


def test_one_batch_overfit_loss_falls_five_fold():
    torch.manual_seed(0)
    config = training_config()
    batch = collate_samples(synthetic_samples(2, config), config, "cpu")
    model = OccupancyNet(config)
    opt = torch.optim.Adam(model.parameters(), lr=1e-2)
    losses = []
    for _ in range(150):
        opt.zero_grad()
        loss, _ = forward_loss(model, batch, config, "l1", torch.device("cpu"))
        loss.backward()
        opt.step()
        losses.append(float(loss.detach()))
        if losses[0] / losses[-1] >= 5 * 1.2:  # a margin over the 5x asked for
            break
    assert losses[0] / min(losses) >= 5.0, f"loss {losses[0]:.3f} -> {min(losses):.3f}"


def test_train_writes_checkpoint_log_curves_and_config(tmp_path):
    config = training_config(epochs=2, rays=200)
    samples = synthetic_samples(4, config, seed=1)
    result = train(config, samples, samples[:1], tmp_path, TrainOptions(progress=False))
    assert result.step == 4 and result.epoch == 2
    payload = read_checkpoint(tmp_path / "checkpoint.pt")
    assert Config.from_dict(payload["config"]) == config
    assert payload["state"]["step"] == 4 and payload["state"]["epoch"] == 2
    loaded = load_checkpoint(tmp_path / "model.pt")
    assert loaded.config == config
    log = [json.loads(line) for line in (tmp_path / "train_log.jsonl").read_text().splitlines()]
    assert [r["step"] for r in log if "step" in r and "loss" in r] == [1, 2, 3, 4]
    val = [r["validation"] for r in log if "validation" in r]
    assert len(val) == 2 and val[-1]["near_field"]["0.4"]["rays"] > 0
    assert not image_is_blank(tmp_path / "training_curves.png")


_RUNNER = """
import torch
torch.set_num_threads(1)
from helpers.training import synthetic_samples, training_config
from occ_forecast_ros.learning.train import TrainOptions, train
config = training_config(epochs=3, rays=150)
samples = synthetic_samples(6, config, seed=2)
train(config, samples, [], {out!r}, TrainOptions(progress=False, resume=True,
      checkpoint_every=1, step_delay_s={delay}))
"""


def _run_trainer(out: Path, delay: float = 0.0) -> subprocess.Popen:
    code = _RUNNER.format(out=str(out), delay=delay)
    return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, env=with_test_path(os.environ))


def _losses(log_path: Path) -> dict[int, float]:
    rows = [json.loads(line) for line in log_path.read_text().splitlines() if line.strip()]
    return {r["step"]: r["loss"] for r in rows if "loss" in r}


def test_resume_after_sigkill_continues_steps_and_loss(tmp_path):
    """Kill mid-epoch with SIGKILL, resume: same step count and same losses as a clean run."""
    reference = _run_trainer(tmp_path / "clean")
    out_ref, _ = reference.communicate(timeout=120)
    assert reference.returncode == 0, out_ref
    clean = _losses(tmp_path / "clean" / "train_log.jsonl")
    assert sorted(clean) == list(range(1, 10))  # 3 epochs x 3 batches

    killed = _run_trainer(tmp_path / "killed", delay=0.3)
    log = tmp_path / "killed" / "train_log.jsonl"
    deadline = time.time() + 90
    while time.time() < deadline:  # wait until step 5 (mid-epoch 2) is logged
        if log.exists() and max(_losses(log), default=0) >= 5:
            break
        time.sleep(0.05)
    killed.send_signal(signal.SIGKILL)
    killed.communicate(timeout=30)
    assert killed.returncode == -signal.SIGKILL
    partial = _losses(log)
    assert 5 <= max(partial) < 9

    resumed = _run_trainer(tmp_path / "killed")
    out_res, _ = resumed.communicate(timeout=120)
    assert resumed.returncode == 0, out_res
    assert "resuming from" in out_res
    final = _losses(log)
    assert sorted(final) == list(range(1, 10))
    for step in range(1, 10):
        assert final[step] == pytest.approx(clean[step], rel=1e-5, abs=1e-6), step


# --- fine-tuning (--init) ------------------------------------------------------------


def test_fine_tuning_the_shipped_checkpoint_lowers_an_unseen_bags_validation_l1(tmp_path, capsys):
    """
    Fine-tuning the shipped checkpoint on an unseen drive lowers the validation L1 of another.

    `occ-forecast train --init models/cpu-1s.pt` on a drive the checkpoint never saw (a
    new seed, an HDL-32E in the street world), validated on a second such drive
    (`--val-bags`, as a user holds out one of their own logs): one epoch at the rate
    where the checkpoint's schedule ended lowers the validation L1 loss, the expected
    depth's (measured 0.852 -> 0.800 m). The near-field L1 under the paper protocol
    reads the median depth, which the loss does not train; it rose 0.845 -> 0.888 m over
    the 1 s horizon (0.862 m at a third of the rate), so the test bounds it to +0.06 m: a
    fine-tune that broke the network would move it by metres.
    """
    bag, val = tmp_path / "unseen.mcap", tmp_path / "unseen_val.mcap"
    simulate(bag, seed=11, duration_s=10.0, sensor="hdl32e", azimuth_count=600, progress=False)
    simulate(val, seed=12, duration_s=5.0, sensor="hdl32e", azimuth_count=600, progress=False)
    out = tmp_path / "ft"
    rc = cli_main(["train", "--init", str(SHIPPED_CPU_1S), "--epochs", "1", "--val-bags", str(val),
                   "--threads", "2", "--no-progress", "--out", str(out), str(bag)])
    printed = capsys.readouterr().out
    assert rc == 0, printed
    assert f"initialised the weights from {SHIPPED_CPU_1S}" in printed
    log = [json.loads(line) for line in (out / "train_log.jsonl").read_text().splitlines()]
    vals = [r["validation"] for r in log if "validation" in r]
    before, after = vals[0], vals[-1]
    assert before["step"] == 0 and after["step"] > 20
    assert after["loss"] < 0.97 * before["loss"], vals
    assert after["near_field"]["mean"]["l1"] < before["near_field"]["mean"]["l1"] + 0.06, vals
    # The run took the checkpoint's config and its schedule's last learning rate.
    steps = [r for r in log if "loss" in r and "validation" not in r]
    assert steps[0]["lr"] == pytest.approx(5e-5)
    assert load_config(out / "config.yaml").grid.shape_zyx == (12, 200, 200)


def test_init_refuses_a_checkpoint_of_another_config(tmp_path, capsys):
    rc = cli_main(["train", "--init", str(SHIPPED_CPU_1S), "--preset", "kitti-1s", "--out",
                   str(tmp_path / "o"), str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 2
    assert f"{SHIPPED_CPU_1S}: --init needs a checkpoint of the same grid" in err
    assert "grid.x_range: [-40.0, 40.0] != [-70.0, 70.0]" in err
    missing = tmp_path / "none.pt"
    assert cli_main(["train", "--init", str(missing), "--out", str(tmp_path / "o"),
                     str(tmp_path)]) == 2
    assert f"{missing}: no such checkpoint file" in capsys.readouterr().err


def test_a_bag_listed_twice_counts_twice_cached_and_streamed(tmp_path):
    """A bag listed N times trains on its samples N times (decoded once when cached)."""
    from occ_forecast_ros.learning.train import training_data

    bag = tmp_path / "drive.mcap"
    simulate(bag, seed=2, duration_s=2.0, sensor="vlp16", azimuth_count=360, progress=False)
    config = load_config("cpu-1s")
    once, _ = training_data([bag], config, val_fraction=0.0, progress=False)
    twice, _ = training_data([bag, bag], config, val_fraction=0.0, progress=False)
    assert len(once) > 0
    assert len(twice) == 2 * len(once)
    assert twice.parts[0] is twice.parts[1]  # one decoding, shared
    streamed = training_data([bag, bag], config, stream=True, progress=False)[0]
    assert sum(1 for _ in streamed) == len(twice)
