"""
The forms real logs come in (convert/forms.py), and `make real-forms` on a few real sweeps.

A keyframe bag keeps every k-th cloud with its stamp and points; a thinned one about the
number of returns asked, one per occupied cube; base_link at the LiDAR keeps the sensor's
pose. tools/real_forms.py scores each shipped checkpoint on the forms of its rate and
gates a candidate on an earlier report.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from occ_forecast_ros.convert.forms import rewrite_bag
from occ_forecast_ros.core.thinning import voxel_thin
from occ_forecast_ros.io.bags import BagReader

from helpers.processes import REPO, load_tool

HELDOUT = REPO / "bags" / "sim_heldout.mcap"


def test_voxel_thin_keeps_one_return_per_cube_near_the_target():
    rng = np.random.default_rng(0)
    pts = rng.uniform(-30, 30, size=(60000, 3))
    keep = voxel_thin(pts, 8000)
    assert abs(len(keep) - 8000) <= 400 and np.all(np.diff(keep) > 0)
    assert np.array_equal(voxel_thin(pts[:100], 8000), np.arange(100))


def test_keyframes_thinned_and_base_link_at_the_lidar(tmp_path):
    whole = list(BagReader(HELDOUT).frames())[:20]
    out = rewrite_bag(HELDOUT, tmp_path / "keys.mcap", cloud_every=5, thin_to=3000,
                      base_yaw_deg=180.0, max_clouds=20, skip_topics=("/ground_truth/objects",))
    reader = BagReader(out)
    keys = list(reader.frames())
    assert [f.stamp_ns for f in keys] == [f.stamp_ns for f in whole[::5]]
    for key, frame in zip(keys, whole[::5]):
        assert abs(len(key.points) - 3000) <= 150
        # Each kept return is one of the sweep's own, and the sensor is where it was.
        assert np.isin(key.points.view("f4,f4,f4"), frame.points.view("f4,f4,f4")).all()
        np.testing.assert_allclose(key.T_world_sensor, frame.T_world_sensor, atol=1e-6)
    np.testing.assert_allclose(reader.T_base_lidar[:3, 3], 0.0, atol=1e-9)  # at the LiDAR
    np.testing.assert_allclose(reader.T_base_lidar[:3, 0], [-1.0, 0.0, 0.0], atol=1e-9)
    with pytest.raises(ValueError, match="cloud_every = 0"):
        rewrite_bag(HELDOUT, tmp_path / "none.mcap", cloud_every=0)


def test_every_form_scored_and_a_worse_candidate_stopped(shared_data, tmp_path, capsys):
    tool = load_tool("real_forms")
    out = tmp_path / "forms"
    # The 2 Hz checkpoint only (its forms cost a third of the 10 Hz ones); `make real-forms`
    # scores both.
    assert tool.main(["--scans", str(shared_data / "kitti_raw_drive_pcd"), "--out", str(out),
                      "--test", "60:85", "--max-samples", "1",
                      "--checkpoint", str(REPO / "models" / "cpu-2hz-1s.pt")]) == 0
    report = json.loads((out / "report.json").read_text())
    assert set(report["checkpoints"]) == {"cpu-2hz-1s"}
    assert tool.forms_of(0.2) == [f for f in tool.FORMS if f.startswith("10 Hz")]
    # The fast drive is a form of 10 Hz horizons only (22 sweeps hold no 2 Hz sample).
    assert tool.forms_of(0.2, fast_drive=True) == [*tool.forms_of(0.2), tool.FAST_FORM]
    assert tool.forms_of(0.5, fast_drive=True) == tool.forms_of(0.5)
    assert not (out / "fast.mcap").exists()  # converted only for a checkpoint scored on it
    assert list(report["checkpoints"]["cpu-2hz-1s"]["forms"]) == tool.forms_of(0.5)
    assert sorted(p.name for p in out.glob("form_*.mcap")) == [f"form_{k}.mcap" for k in (3, 4, 5)]
    for forms in report["checkpoints"].values():
        for got in forms["forms"].values():
            assert got["samples"] == 1
            assert all(got[m]["l1"] > 0 for m in tool.METHODS)
    assert "| `cpu-2hz-1s` | 2 Hz keyframes, thinned to ~13k | 1 |" in capsys.readouterr().out
    # The gate: the same figures pass; a candidate 3 % worse on one form fails, named.
    assert tool.gate(report, report) == []
    better = json.loads(json.dumps(report))
    form = tool.forms_of(0.5)[1]
    better["checkpoints"]["cpu-2hz-1s"]["forms"][form]["model"]["l1"] /= 1.03
    worse = tool.gate(report, better)
    assert len(worse) == 1 and worse[0].startswith(f"cpu-2hz-1s, {form}: network alone")
