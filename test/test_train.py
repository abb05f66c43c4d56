"""Trainer: one-batch overfit, exact resume after SIGKILL, config stored in the checkpoint."""
from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch

from occ_forecast_ros.config import Config, GridConfig, HorizonConfig, ModelConfig, TrainConfig
from occ_forecast_ros.frames import Sample

ROOM = (np.array([-4.0, -3.2, -1.0]), np.array([4.4, 3.6, 1.0]))  # walls, floor, ceiling


def tiny_config(epochs: int = 2, batch_size: int = 2, lr: float = 5e-3, rays: int = 0,
                variant: str = "dynamic") -> Config:
    """A 24 x 24 x 5 grid, 3 in / 2 out, narrow network: fast on two cores."""
    return Config(
        name="tiny",
        grid=GridConfig((-4.8, 4.8), (-4.8, 4.8), (-1.2, 0.8), 0.4),
        horizon=HorizonConfig(3, 2, 0.2, 0.2, 0.03),
        model=ModelConfig(variant=variant, encoder_widths=(8, 8, 16, 16, 16),
                          encoder_layers=(1, 1, 1, 1, 1), decoder_widths=(16, 8)),
        train=TrainConfig(learning_rate=lr, epochs=epochs, batch_size=batch_size,
                          rays_per_sample=rays, lr_decay_epochs=10))


def _cast_in_room(origin: np.ndarray, n_rays: int, rng: np.random.Generator) -> np.ndarray:
    """End points of rays from `origin` to the inside of an axis-aligned room (box)."""
    az = rng.uniform(-np.pi, np.pi, n_rays)
    el = rng.uniform(-0.6, 0.3, n_rays)
    d = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=1)
    lo, hi = ROOM
    with np.errstate(divide="ignore"):
        t = np.where(d > 0, (hi - origin) / d, (lo - origin) / d)
    depth = np.min(np.where(np.isfinite(t) & (t > 0), t, np.inf), axis=1)
    return (origin + depth[:, None] * d).astype(np.float32)


def synthetic_samples(n: int, config: Config, n_rays: int = 400, seed: int = 0) -> list[Sample]:
    """Samples of a sensor driving slowly through a box-shaped room (ego frame at t0)."""
    rng = np.random.default_rng(seed)
    h = config.horizon
    out = []
    for i in range(n):
        speed = 0.5 + 0.1 * (i % 3)
        t_in = np.array(h.input_times_s)
        t_out = np.array(h.output_times_s)
        o_in = np.stack([np.array([speed * t, 0.0, 0.0]) for t in t_in]).astype(np.float32)
        o_out = np.stack([np.array([speed * t, 0.0, 0.0]) for t in t_out]).astype(np.float32)
        pts_in = np.concatenate([np.c_[_cast_in_room(o, n_rays, rng), np.full(n_rays, k)]
                                 for k, o in enumerate(o_in)]).astype(np.float32)
        pts_out = np.concatenate([np.c_[_cast_in_room(o, n_rays, rng), np.full(n_rays, k)]
                                  for k, o in enumerate(o_out)]).astype(np.float32)
        T_out = np.repeat(np.eye(4)[None], len(t_out), axis=0)
        T_out[:, :3, 3] = o_out
        stamp = 10**9 * (i + 1)
        out.append(Sample(
            stamp_ns=stamp, input_points=pts_in, input_origins=o_in, output_points=pts_out,
            output_origins=o_out, T_ref_output=T_out, T_world_ref=np.eye(4),
            input_stamps_ns=(stamp + np.round(t_in * 1e9)).astype(np.int64),
            output_stamps_ns=(stamp + np.round(t_out * 1e9)).astype(np.int64)))
    return out


def test_one_batch_overfit_loss_falls_five_fold():
    from occ_forecast_ros.dataset import collate_samples
    from occ_forecast_ros.model import OccupancyNet
    from occ_forecast_ros.train import forward_loss

    torch.manual_seed(0)
    config = tiny_config()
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
    from occ_forecast_ros.checkpoint import load_checkpoint, read_checkpoint
    from occ_forecast_ros.plots import image_is_blank
    from occ_forecast_ros.train import TrainOptions, train

    config = tiny_config(epochs=2, rays=200)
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
import sys, pickle, torch
sys.path.insert(0, {test_dir!r})
torch.set_num_threads(1)
from test_train import tiny_config, synthetic_samples
from occ_forecast_ros.train import TrainOptions, train
config = tiny_config(epochs=3, rays=150)
samples = synthetic_samples(6, config, seed=2)
train(config, samples, [], {out!r}, TrainOptions(progress=False, resume=True,
      checkpoint_every=1, step_delay_s={delay}))
"""


def _run_trainer(out: Path, delay: float = 0.0) -> subprocess.Popen:
    code = _RUNNER.format(test_dir=str(Path(__file__).parent), out=str(out), delay=delay)
    return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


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

SHIPPED = Path(__file__).resolve().parents[1] / "models" / "cpu-1s.pt"


def test_fine_tuning_the_shipped_checkpoint_lowers_an_unseen_bags_validation_l1(tmp_path, capsys):
    """`occ-forecast train --init models/cpu-1s.pt` on a drive the checkpoint never saw (a
    new seed, an HDL-32E instead of the VLP-16 it was trained with): one epoch at the
    rate where the checkpoint's schedule ended lowers that drive's validation L1
    (measured 0.760 -> 0.729 m over the 1 s horizon)."""
    from occ_forecast_ros.cli import main as cli_main
    from occ_forecast_ros.config import load_config
    from occ_forecast_ros.sim.simulate import simulate

    bag = tmp_path / "unseen.mcap"
    simulate(bag, seed=11, duration_s=10.0, sensor="hdl32e", azimuth_count=600, progress=False)
    out = tmp_path / "ft"
    rc = cli_main(["train", "--init", str(SHIPPED), "--epochs", "1", "--val-fraction", "0.3",
                   "--threads", "2", "--no-progress", "--out", str(out), str(bag)])
    printed = capsys.readouterr().out
    assert rc == 0, printed
    assert f"initialised the weights from {SHIPPED}" in printed
    log = [json.loads(line) for line in (out / "train_log.jsonl").read_text().splitlines()]
    vals = [r["validation"] for r in log if "validation" in r]
    before, after = vals[0], vals[-1]
    assert before["step"] == 0 and after["step"] > 20
    assert after["near_field"]["mean"]["l1"] < before["near_field"]["mean"]["l1"] - 0.01, vals
    # The run took the checkpoint's config and its schedule's last learning rate.
    steps = [r for r in log if "loss" in r and "validation" not in r]
    assert steps[0]["lr"] == pytest.approx(5e-5)
    assert load_config(out / "config.yaml").grid.shape_zyx == (12, 200, 200)


def test_init_refuses_a_checkpoint_of_another_config(tmp_path, capsys):
    from occ_forecast_ros.cli import main as cli_main

    rc = cli_main(["train", "--init", str(SHIPPED), "--preset", "kitti-1s", "--out",
                   str(tmp_path / "o"), str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 2
    assert f"{SHIPPED}: --init needs a checkpoint of the same grid" in err
    assert "grid.x_range: [-40.0, 40.0] != [-70.0, 70.0]" in err
    missing = tmp_path / "none.pt"
    assert cli_main(["train", "--init", str(missing), "--out", str(tmp_path / "o"),
                     str(tmp_path)]) == 2
    assert f"{missing}: no such checkpoint file" in capsys.readouterr().err
