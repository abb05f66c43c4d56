"""
Viewpoints for novel views of a forecast: a pose from x, y, z, yaw, pitch, and trajectory files.

A viewpoint is given in the reference frame of the forecast: the grid's frame at t0
(config.grid.frame; for the CPU presets x along base_link's heading at t0, y left, z up
from the road under the LiDAR, origin on the road below the LiDAR). ``view_pose(x, y, z,
yaw, pitch)`` is the pose T_ref_view of a viewer there: yaw (degrees) turns it about z,
positive to the left; pitch (degrees) tilts it about its own y axis, positive looking
down (REP 103: a positive rotation about y, which points left, turns x towards -z). The
viewer's own axes are x forward (the optical axis of a camera, the spin plane's zero
azimuth of a LiDAR), y left, z up.

A trajectory file is text: '#' starts a comment, values are separated by spaces or
commas, and the first line that is not blank or a comment names the columns, ``x y z
yaw`` in any order, optionally ``pitch`` (default 0) and ``t``:
  without t   one row per future step, in order: row k is the viewpoint of step k;
  with t      t is seconds after t0, increasing; each future step's viewpoint is
              interpolated linearly between the rows around its time (x, y, z, yaw and
              pitch as written: write yaw continuously, 179 then 181, not -179), and a
              step outside the rows' time span is an error.
Every problem raises ``ViewpointError`` naming the file, the line and the value.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from ..errors import OccForecastError
from .pose_files import text_rows

POSE_COLUMNS = ("x", "y", "z", "yaw", "pitch")
TIME_COLUMN = "t"
MAX_PITCH_DEG = 90.0


class ViewpointError(OccForecastError, ValueError):
    """A viewpoint or trajectory file that cannot be used; the message says which and why."""


def view_pose(x: float, y: float, z: float, yaw_deg: float, pitch_deg: float = 0.0
              ) -> np.ndarray:
    """Return the (4, 4) pose T_ref_view: Rz(yaw) @ Ry(pitch), positive pitch looking down."""
    if not abs(pitch_deg) <= MAX_PITCH_DEG:
        raise ViewpointError(f"pitch {pitch_deg:g} deg is outside [-{MAX_PITCH_DEG:g}, "
                             f"{MAX_PITCH_DEG:g}] deg")
    cy, sy = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    cp, sp = math.cos(math.radians(pitch_deg)), math.sin(math.radians(pitch_deg))
    yaw = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    pitch = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    T = np.eye(4)
    T[:3, :3] = yaw @ pitch
    T[:3, 3] = (x, y, z)
    return T


def parse_pose(text: str) -> np.ndarray:
    """Return T_ref_view of ``--pose`` text "x,y,z,yaw[,pitch]" (metres, degrees)."""
    words = [w for w in re.split(r"[,\s]+", text.strip()) if w]
    if len(words) not in (4, 5):
        raise ViewpointError(f"--pose {text!r}: expected x,y,z,yaw[,pitch] (metres, degrees), "
                             f"got {len(words)} values")
    return view_pose(*_finite_numbers(POSE_COLUMNS, words, f"--pose {text!r}"))


def _finite_numbers(names, words: list[str], where: str) -> list[float]:
    """Return the words as floats; ViewpointError names ``where`` and the first bad one."""
    values = []
    for name, word in zip(names, words):
        try:
            value = float(word)
        except ValueError:
            value = math.nan
        if not math.isfinite(value):
            raise ViewpointError(f"{where}: {name} = {word!r} is not a finite number")
        values.append(value)
    return values


def read_trajectory(path: str | Path, step_times_s) -> np.ndarray:
    """
    Return the (T, 4, 4) viewpoints T_ref_view of the future steps at ``step_times_s``.

    step_times_s: (T,) seconds after t0 of the forecast's steps. See the module docstring
    for the file format.
    """
    path = Path(path)
    step_times = np.asarray(step_times_s, dtype=np.float64).reshape(-1)
    rows = text_rows(path, ViewpointError, "trajectory file", r"[,\s]+")
    if not rows:
        raise ViewpointError(f"{path}: empty trajectory file (expected a header line naming "
                             f"the columns x y z yaw [pitch] [t])")
    header_line, header = rows[0]
    known = POSE_COLUMNS + (TIME_COLUMN,)
    for name in header:
        if name not in known:
            raise ViewpointError(f"{path}:{header_line}: unknown column {name!r} in the header "
                                 f"(columns: {' '.join(known)})")
    if len(set(header)) != len(header):
        raise ViewpointError(f"{path}:{header_line}: a column is named twice in the header")
    missing = [c for c in ("x", "y", "z", "yaw") if c not in header]
    if missing:
        raise ViewpointError(f"{path}:{header_line}: the header has no column "
                             f"{', '.join(missing)} (it needs x y z yaw, optionally pitch and t)")
    table = []
    for number, words in rows[1:]:
        if len(words) != len(header):
            raise ViewpointError(f"{path}:{number}: {len(words)} values, the header names "
                                 f"{len(header)} ({' '.join(header)})")
        record = dict(zip(header, _finite_numbers(header, words, f"{path}:{number}")))
        record.setdefault("pitch", 0.0)
        if not abs(record["pitch"]) <= MAX_PITCH_DEG:
            raise ViewpointError(f"{path}:{number}: pitch {record['pitch']:g} deg is outside "
                                 f"[-{MAX_PITCH_DEG:g}, {MAX_PITCH_DEG:g}] deg")
        table.append((number, record))
    if TIME_COLUMN not in header:
        if len(table) != len(step_times):
            raise ViewpointError(f"{path}: {len(table)} poses without a t column; the forecast "
                                 f"has {len(step_times)} future steps, one pose each (or add "
                                 f"a t column to interpolate)")
        return np.stack([view_pose(*(r[c] for c in POSE_COLUMNS)) for _, r in table])
    return _interpolated(path, table, step_times)


def _interpolated(path: Path, table: list[tuple[int, dict]], step_times: np.ndarray) -> np.ndarray:
    """Viewpoints at step_times, linear in x, y, z, yaw and pitch between timed rows."""
    if not table:
        raise ViewpointError(f"{path}: no poses after the header")
    times = np.array([r[TIME_COLUMN] for _, r in table])
    for (number, _), before, after in zip(table[1:], times[:-1], times[1:]):
        if not after > before:
            raise ViewpointError(f"{path}:{number}: t = {after:g} s does not increase "
                                 f"(the row before has {before:g} s)")
    for t in step_times:
        if not times[0] - 1e-9 <= t <= times[-1] + 1e-9:
            raise ViewpointError(f"{path}: the future step at t = {t:g} s lies outside the "
                                 f"trajectory's times {times[0]:g} .. {times[-1]:g} s")
    columns = {c: np.array([r[c] for _, r in table]) for c in POSE_COLUMNS}
    at = {c: np.interp(step_times, times, v) for c, v in columns.items()}
    return np.stack([view_pose(*(at[c][k] for c in POSE_COLUMNS)) for k in range(len(step_times))])
