"""
SE(3) helpers: quaternions, 4x4 transforms from ROS messages, pose interpolation.

All matrices are float64 4x4 homogeneous transforms T_a_b (maps points from frame b to
frame a). Quaternions are (x, y, z, w), the ROS order. Message readers use duck typing
(position/orientation, translation/rotation), so rclpy and rosbags objects both work.

Written on numpy rather than scipy.spatial.transform because the package does not
otherwise depend on scipy and these few closed forms (Shepperd's quaternion extraction,
the SO(3)/SE(3) exponential and logarithm) are short.
"""
from __future__ import annotations

import bisect
from typing import Any

import numpy as np


class PoseLookupError(LookupError):
    """No pose can be given for a stamp (before the first pose, a gap, too far ahead)."""


def quat_to_matrix(q_xyzw) -> np.ndarray:
    """Convert a unit quaternion (x, y, z, w) -> (3, 3) rotation; the quaternion is normalised."""
    x, y, z, w = (float(c) for c in q_xyzw)
    n = x * x + y * y + z * z + w * w
    if not np.isfinite(n) or n < 1e-12:
        raise ValueError(f"quaternion {(x, y, z, w)} has no direction (norm {np.sqrt(n):g})")
    s = 2.0 / n
    return np.array([
        [1 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
        [s * (x * y + z * w), 1 - s * (x * x + z * z), s * (y * z - x * w)],
        [s * (x * z - y * w), s * (y * z + x * w), 1 - s * (x * x + y * y)],
    ])


def matrix_to_quat(R) -> np.ndarray:
    """(3, 3) rotation -> unit quaternion (x, y, z, w) with w >= 0 (Shepperd's method)."""
    R = np.asarray(R, dtype=np.float64)[:3, :3]
    trace = R[0, 0] + R[1, 1] + R[2, 2]
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = np.array([(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s,
                      (R[1, 0] - R[0, 1]) / s, 0.25 * s])
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = np.array([0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s,
                      (R[2, 1] - R[1, 2]) / s])
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = np.array([(R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s,
                      (R[0, 2] - R[2, 0]) / s])
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = np.array([(R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s,
                      (R[1, 0] - R[0, 1]) / s])
    q /= np.linalg.norm(q)
    return -q if q[3] < 0 else q


def make_transform(R=None, t=None) -> np.ndarray:
    """(4, 4) transform from a (3, 3) rotation (default identity) and a translation."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = np.asarray(R, dtype=np.float64)
    if t is not None:
        T[:3, 3] = np.asarray(t, dtype=np.float64).reshape(3)
    return T


def invert(T) -> np.ndarray:
    """Inverse of a rigid transform (R^T, -R^T t); exact for rotations, unlike np.linalg.inv."""
    T = np.asarray(T, dtype=np.float64)
    out = np.eye(4)
    R = T[:3, :3]
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ T[:3, 3]
    return out


def transform_points(T, pts) -> np.ndarray:
    """Apply T to (N, 3) points; computed in float64, returned in the points' float dtype."""
    pts = np.asarray(pts)
    T = np.asarray(T, dtype=np.float64)
    dtype = pts.dtype if np.issubdtype(pts.dtype, np.floating) else np.float64
    out = np.empty(pts.shape, dtype=dtype)
    # (3, 3) @ (3, N) rather than (N, 3) @ (3, 3): the latter takes numpy's slow path for a
    # tiny inner dimension (about 15x slower for a 120k-point scan here).
    out.T[...] = T[:3, :3] @ pts.T.astype(np.float64) + T[:3, 3:4]
    return out


def pose_to_matrix(pose: Any) -> np.ndarray:
    """geometry_msgs/Pose (position, orientation) -> (4, 4)."""
    p, q = pose.position, pose.orientation
    return make_transform(quat_to_matrix((q.x, q.y, q.z, q.w)), (p.x, p.y, p.z))


def transform_to_matrix(transform: Any) -> np.ndarray:
    """geometry_msgs/Transform (translation, rotation) -> (4, 4); a TransformStamped works too."""
    if hasattr(transform, "transform"):
        transform = transform.transform
    t, q = transform.translation, transform.rotation
    return make_transform(quat_to_matrix((q.x, q.y, q.z, q.w)), (t.x, t.y, t.z))


def odometry_to_matrix(odom: Any) -> np.ndarray:
    """nav_msgs/Odometry -> T_frame_child (4, 4), e.g. T_odom_base."""
    return pose_to_matrix(odom.pose.pose)


# --- SO(3) / SE(3) exponential and logarithm ------------------------------------------

def _skew(w) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def rotation_log(R) -> np.ndarray:
    """Rotation -> rotation vector (axis * angle, angle in [0, pi]); stable near 0 and pi."""
    q = matrix_to_quat(R)  # w >= 0: the shortest rotation
    v = q[:3]
    s = np.linalg.norm(v)
    if s < 1e-12:
        return 2.0 * v  # small-angle limit of axis * 2 atan2(s, w)
    return v / s * (2.0 * np.arctan2(s, q[3]))


def rotation_exp(w) -> np.ndarray:
    """Rotation vector -> (3, 3) rotation (Rodrigues)."""
    w = np.asarray(w, dtype=np.float64)
    theta = np.linalg.norm(w)
    K = _skew(w)
    if theta < 1e-9:
        return np.eye(3) + K + 0.5 * K @ K
    return (np.eye(3) + np.sin(theta) / theta * K
            + (1.0 - np.cos(theta)) / theta ** 2 * K @ K)


def _left_jacobian(w) -> np.ndarray:
    theta = np.linalg.norm(w)
    K = _skew(w)
    if theta < 1e-6:
        return np.eye(3) + 0.5 * K + K @ K / 6.0
    return (np.eye(3) + (1.0 - np.cos(theta)) / theta ** 2 * K
            + (theta - np.sin(theta)) / theta ** 3 * K @ K)


def se3_log(T) -> np.ndarray:
    """Rigid transform -> twist (v, w) (6,): T = exp of the twist (screw motion)."""
    T = np.asarray(T, dtype=np.float64)
    w = rotation_log(T[:3, :3])
    v = np.linalg.solve(_left_jacobian(w), T[:3, 3])
    return np.concatenate([v, w])


def se3_exp(xi) -> np.ndarray:
    """Twist (v, w) (6,) -> rigid transform."""
    xi = np.asarray(xi, dtype=np.float64)
    v, w = xi[:3], xi[3:]
    return make_transform(rotation_exp(w), _left_jacobian(w) @ v)


def interpolate_pose(T0, T1, alpha: float) -> np.ndarray:
    """
    Linear translation and slerp rotation between T0 (alpha 0) and T1 (alpha 1).

    alpha outside [0, 1] extrapolates with the same constant rates.
    """
    T0 = np.asarray(T0, dtype=np.float64)
    T1 = np.asarray(T1, dtype=np.float64)
    dR = T0[:3, :3].T @ T1[:3, :3]
    R = T0[:3, :3] @ rotation_exp(alpha * rotation_log(dR))
    t = T0[:3, 3] + alpha * (T1[:3, 3] - T0[:3, 3])
    return make_transform(R, t)


def extrapolate_constant_velocity(stamps_ns, poses, future_stamps_ns) -> np.ndarray:
    """
    Future poses (m, 4, 4) at constant linear and angular velocity.

    The velocity is the body-frame twist between the last two poses, so a turning
    vehicle keeps turning along its arc. With a single pose the vehicle stands still.
    """
    stamps = np.asarray(stamps_ns, dtype=np.int64).reshape(-1)
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 4, 4)
    future = np.asarray(future_stamps_ns, dtype=np.int64).reshape(-1)
    if len(stamps) != len(poses):
        raise ValueError(f"{len(stamps)} stamps but {len(poses)} poses")
    if len(poses) == 0:
        raise ValueError("need at least one pose to extrapolate from")
    if len(poses) == 1:
        return np.repeat(poses[-1:], len(future), axis=0)
    dt = int(stamps[-1] - stamps[-2])
    if dt <= 0:
        raise ValueError(f"stamps must increase: last two are {stamps[-2]} and {stamps[-1]} ns")
    xi = se3_log(invert(poses[-2]) @ poses[-1])
    alphas = (future - stamps[-1]).astype(np.float64) / dt
    return np.stack([poses[-1] @ se3_exp(a * xi) for a in alphas]) if len(future) else \
        np.zeros((0, 4, 4))


class PoseBuffer:
    """
    Time-ordered poses with interpolation and bounded extrapolation.

    lookup(stamp) interpolates (linear + slerp) between the poses around the stamp;
    within max_extrapolation_s before the first or after the last pose it extrapolates at
    the rate of the nearest two poses; beyond that, or across a gap between poses longer
    than max_gap_s, it raises PoseLookupError saying which. Poses older than max_age_s
    behind the newest are dropped as new ones arrive (bounded memory online).
    """

    def __init__(self, max_extrapolation_s: float = 0.1, max_age_s: float = 30.0,
                 max_gap_s: float = 1.0) -> None:
        for name, value in (("max_extrapolation_s", max_extrapolation_s),
                            ("max_age_s", max_age_s), ("max_gap_s", max_gap_s)):
            if not value >= 0:
                raise ValueError(f"{name} = {value!r} must be >= 0")
        self.max_extrapolation_ns = int(round(max_extrapolation_s * 1e9))
        self.max_age_ns = int(min(max_age_s, 1e9) * 1e9)
        self.max_gap_ns = int(min(max_gap_s, 1e9) * 1e9)
        self._stamps: list[int] = []
        self._poses: list[np.ndarray] = []

    def __len__(self) -> int:
        return len(self._stamps)

    def clear(self) -> None:
        self._stamps.clear()
        self._poses.clear()

    @property
    def stamps_ns(self) -> list[int]:
        return list(self._stamps)

    def add(self, stamp_ns: int, T) -> None:
        """Insert a pose (any order; a repeated stamp replaces the earlier pose)."""
        stamp_ns = int(stamp_ns)
        T = np.array(T, dtype=np.float64).reshape(4, 4)
        i = bisect.bisect_left(self._stamps, stamp_ns)
        if i < len(self._stamps) and self._stamps[i] == stamp_ns:
            self._poses[i] = T
        else:
            self._stamps.insert(i, stamp_ns)
            self._poses.insert(i, T)
        cutoff = self._stamps[-1] - self.max_age_ns
        drop = bisect.bisect_left(self._stamps, cutoff)
        if drop:
            del self._stamps[:drop]
            del self._poses[:drop]

    def lookup(self, stamp_ns: int) -> np.ndarray:
        stamp_ns = int(stamp_ns)
        stamps = self._stamps
        if not stamps:
            raise PoseLookupError(f"no pose yet for stamp {stamp_ns} ns")
        bound = self.max_extrapolation_ns / 1e9
        if stamp_ns < stamps[0]:
            ahead = stamps[0] - stamp_ns
            if ahead > self.max_extrapolation_ns:
                raise PoseLookupError(
                    f"stamp {stamp_ns} ns is before the first pose ({stamps[0]} ns) by "
                    f"{ahead / 1e9:.3f} s, more than max_extrapolation_s = {bound:g}")
            return self._extrapolate(0, 1, stamp_ns)
        if stamp_ns > stamps[-1]:
            behind = stamp_ns - stamps[-1]
            if behind > self.max_extrapolation_ns:
                raise PoseLookupError(
                    f"stamp {stamp_ns} ns is {behind / 1e9:.3f} s after the last pose "
                    f"({stamps[-1]} ns), beyond the extrapolation bound max_extrapolation_s "
                    f"= {bound:g}")
            return self._extrapolate(len(stamps) - 1, len(stamps) - 2, stamp_ns)
        i = bisect.bisect_left(stamps, stamp_ns)
        if stamps[i] == stamp_ns:
            return self._poses[i].copy()
        s0, s1 = stamps[i - 1], stamps[i]
        if s1 - s0 > self.max_gap_ns:
            raise PoseLookupError(
                f"stamp {stamp_ns} ns falls in a gap of {(s1 - s0) / 1e9:.3f} s between poses "
                f"({s0} and {s1} ns), longer than max_gap_s = {self.max_gap_ns / 1e9:g}")
        return interpolate_pose(self._poses[i - 1], self._poses[i], (stamp_ns - s0) / (s1 - s0))

    def _extrapolate(self, end: int, other: int, stamp_ns: int) -> np.ndarray:
        """Extrapolate from pose `end` using the rate between `other` and `end`."""
        if len(self._stamps) < 2:
            return self._poses[end].copy()
        s_end, s_other = self._stamps[end], self._stamps[other]
        alpha = (stamp_ns - s_other) / (s_end - s_other)
        return interpolate_pose(self._poses[other], self._poses[end], alpha)


def yaw_only(T: np.ndarray) -> np.ndarray:
    """Return the pose with roll and pitch removed (same translation, rotation about z only)."""
    yaw = np.arctan2(T[1, 0], T[0, 0])
    c, s = np.cos(yaw), np.sin(yaw)
    out = np.eye(4)
    out[:2, :2] = [[c, -s], [s, c]]
    out[:3, 3] = T[:3, 3]
    return out


def level_pose(T: np.ndarray, up: np.ndarray, yaw_offset_rad: float = 0.0) -> np.ndarray:
    """
    Return the pose with the given up direction: z along ``up``, x along T's heading.

    The heading is T's x projected onto the plane normal to ``up`` (a world-frame unit
    vector), then turned by yaw_offset_rad about ``up``; same translation. With up the
    world z and no offset this is ``yaw_only``.
    """
    T = np.asarray(T, dtype=np.float64)
    z = np.asarray(up, dtype=np.float64)
    z = z / np.linalg.norm(z)
    x = T[:3, 0] - (T[:3, 0] @ z) * z
    if np.linalg.norm(x) < 1e-9:  # T's x along up: its y gives the heading instead
        x = np.cross(T[:3, 1], z)
    x = x / np.linalg.norm(x)
    y = np.cross(z, x)
    c, s = np.cos(yaw_offset_rad), np.sin(yaw_offset_rad)
    out = np.eye(4)
    out[:3, 0], out[:3, 1], out[:3, 2] = c * x + s * y, c * y - s * x, z
    out[:3, 3] = T[:3, 3]
    return out
