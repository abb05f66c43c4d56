"""
Pose files of a folder of sweeps: KITTI (3x4 matrices) and TUM (stamped quaternions).

One pose per sweep, in the sweeps' order; the format is told by the column count:
  KITTI   12 numbers a line: the 3x4 matrix [R | t] row by row
  TUM     8 numbers a line: ``timestamp tx ty tz qx qy qz qw`` (seconds, metres, a unit
          quaternion in ROS order x, y, z, w)
Blank lines and lines starting with '#' are skipped in both.

Each pose is read as T_odom_lidar: the pose of that sweep's LiDAR (the frame its points
are in) in the odometry frame, e.g. the output of a LiDAR odometry or SLAM run on the
same sweeps. A KITTI odometry ``poses.txt`` is not that: it gives camera 0, and the LiDAR
pose is ``inv(Tr) @ P @ Tr`` with Tr from the sequence's calib.txt (``convert kitti``
does this). Rotations are checked (orthonormal, determinant +1, to 1e-4) and projected
onto the nearest rotation through the quaternion, so that printed rounding leaves no
shear.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..errors import OccForecastError
from .transforms import make_transform, matrix_to_quat, quat_to_matrix

KITTI_COLUMNS = 12
TUM_COLUMNS = 8
ROTATION_TOLERANCE = 1e-4  # |R^T R - I| and |det R - 1|; KITTI prints 7 significant digits
QUATERNION_TOLERANCE = 1e-3  # ||q| - 1|


class PoseFileError(OccForecastError, ValueError):
    """A pose file cannot be read; the message names the file, the line and the problem."""


def text_rows(path: Path, error: type[Exception], what: str, separators: str = r"\s+"
              ) -> list[tuple[int, list[str]]]:
    """
    Return (line number, words) of each line of a text table, comments (#) left out.

    ``error`` is raised naming ``path`` and ``what`` it is ("pose file") when the file is
    missing or unreadable; words are split at the regular expression ``separators``.
    """
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise error(f"{path}: no such {what}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{path}: cannot read the {what}: {exc}") from None
    rows = []
    for number, line in enumerate(text.splitlines(), start=1):
        line = line.split("#", 1)[0].strip()
        if line:
            rows.append((number, [w for w in re.split(separators, line) if w]))
    return rows


def _numbers(path: Path, number: int, words: list[str]) -> np.ndarray:
    try:
        values = np.array([float(w) for w in words], dtype=np.float64)
    except ValueError:
        bad = next(w for w in words if not _is_number(w))
        raise PoseFileError(f"{path}:{number}: not a number: {bad!r}") from None
    if not np.isfinite(values).all():
        raise PoseFileError(f"{path}:{number}: not finite: {' '.join(words)}")
    return values


def _is_number(word: str) -> bool:
    try:
        float(word)
    except ValueError:
        return False
    return True


def _kitti_pose(path: Path, number: int, values: np.ndarray) -> np.ndarray:
    m = values.reshape(3, 4)
    R = m[:, :3]
    orthonormality = float(np.abs(R.T @ R - np.eye(3)).max())
    det = float(np.linalg.det(R))
    if orthonormality > ROTATION_TOLERANCE or abs(det - 1.0) > ROTATION_TOLERANCE:
        raise PoseFileError(f"{path}:{number}: not a rotation (|R^T R - I| = "
                            f"{orthonormality:.3g}, det R = {det:.6g})")
    return make_transform(quat_to_matrix(matrix_to_quat(R)), m[:, 3])


def _tum_pose(path: Path, number: int, values: np.ndarray) -> np.ndarray:
    q = values[4:8]
    norm = float(np.linalg.norm(q))
    if abs(norm - 1.0) > QUATERNION_TOLERANCE:
        raise PoseFileError(f"{path}:{number}: not a rotation: quaternion (qx qy qz qw) "
                            f"has norm {norm:.6g}, not 1")
    return make_transform(quat_to_matrix(q), values[1:4])


def read_pose_file(path: str | Path, n_expected: int | None = None
                   ) -> tuple[np.ndarray, np.ndarray | None]:
    """
    Read a KITTI or TUM pose file: (n, 4, 4) T_odom_lidar and, for TUM, (n,) stamps in s.

    The format is told by the column count of the first pose line (12: KITTI, 8: TUM)
    and every line must have the same. TUM stamps must increase. n_expected: the number
    of sweeps the poses belong to; another count raises PoseFileError. KITTI odometry's
    poses.txt is camera 0's pose, not the LiDAR's (see the module docstring).
    """
    path = Path(path)
    rows = text_rows(path, PoseFileError, "pose file")
    if not rows:
        raise PoseFileError(f"{path}: no poses (only blank or '#' lines)")
    first_number, first_words = rows[0]
    columns = len(first_words)
    if columns not in (KITTI_COLUMNS, TUM_COLUMNS):
        raise PoseFileError(f"{path}:{first_number}: {columns} columns; a KITTI pose file has "
                            f"{KITTI_COLUMNS} (a 3x4 matrix row by row), a TUM file "
                            f"{TUM_COLUMNS} (timestamp tx ty tz qx qy qz qw)")
    kind = "KITTI" if columns == KITTI_COLUMNS else "TUM"
    poses = np.empty((len(rows), 4, 4))
    stamps = np.empty(len(rows)) if kind == "TUM" else None
    for i, (number, words) in enumerate(rows):
        if len(words) != columns:
            raise PoseFileError(f"{path}:{number}: {len(words)} columns, expected {columns} "
                                f"like the first pose line ({kind} format)")
        values = _numbers(path, number, words)
        if stamps is None:
            poses[i] = _kitti_pose(path, number, values)
            continue
        poses[i] = _tum_pose(path, number, values)
        stamps[i] = values[0]
        if i and stamps[i] <= stamps[i - 1]:
            raise PoseFileError(f"{path}:{number}: timestamp {words[0]} is not after the "
                                f"previous line's {rows[i - 1][1][0]}")
    if n_expected is not None and len(rows) != n_expected:
        raise PoseFileError(f"{path}: {len(rows)} poses for {n_expected} sweeps (one pose "
                            "per sweep, in the sweeps' order)")
    return poses, stamps
