"""
A pinhole depth camera: one ray per pixel, and depth images back to points.

The camera's frame follows REP 103 like every other frame here, not the optical
convention: x forward along the optical axis, y left, z up (io/viewpoints.view_pose
places it). Pixel (row v, column u) of a WIDTH x HEIGHT image, row 0 at the top and
column 0 at the left, looks through its centre:

    direction ~ (1, (cx - (u + 0.5)) / f, (cy - (v + 0.5)) / f),  cx = W / 2, cy = H / 2,
    f = (W / 2) / tan(fov / 2)   (fov: the horizontal field of view; square pixels)

A depth image holds, per pixel, the distance along that pixel's ray (the renderer's depth,
not the z-buffer depth along the optical axis); ``back_project`` turns it into points,
origin + depth * direction (core/rays.py).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from ..errors import OccForecastError
from . import rays

MAX_PIXELS = 4096 * 4096
MIN_FOV_DEG, MAX_FOV_DEG = 1.0, 170.0


class CameraError(OccForecastError, ValueError):
    """A camera that cannot be built; the message names the option and the value."""


@dataclass(frozen=True)
class PinholeCamera:
    """
    A WIDTH x HEIGHT pinhole camera with a horizontal field of view of fov_deg degrees.

    See the module docstring for the pixel and frame conventions.
    """

    width: int
    height: int
    fov_deg: float

    def __post_init__(self) -> None:
        if not (isinstance(self.width, int) and isinstance(self.height, int)
                and self.width >= 1 and self.height >= 1):
            raise CameraError(f"--camera {self.width}x{self.height}: width and height must be "
                              "whole numbers >= 1")
        if self.width * self.height > MAX_PIXELS:
            raise CameraError(f"--camera {self.width}x{self.height}: more than {MAX_PIXELS} "
                              "pixels")
        if not MIN_FOV_DEG <= self.fov_deg <= MAX_FOV_DEG:
            raise CameraError(f"--fov {self.fov_deg:g}: the horizontal field of view must be in "
                              f"[{MIN_FOV_DEG:g}, {MAX_FOV_DEG:g}] degrees")

    @classmethod
    def from_text(cls, size: str, fov_deg: float) -> "PinholeCamera":
        """Return the camera of ``--camera WIDTHxHEIGHT`` and ``--fov DEG``."""
        match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", size)
        if match is None:
            raise CameraError(f"--camera {size!r}: expected WIDTHxHEIGHT in pixels, e.g. 640x480")
        return cls(int(match.group(1)), int(match.group(2)), float(fov_deg))

    @property
    def focal_px(self) -> float:
        """Focal length in pixels."""
        return 0.5 * self.width / math.tan(math.radians(self.fov_deg) / 2)

    @property
    def vertical_fov_deg(self) -> float:
        """Vertical field of view (square pixels)."""
        return math.degrees(2 * math.atan(0.5 * self.height / self.focal_px))

    def directions(self) -> np.ndarray:
        """(H * W, 3) float64 unit ray directions in the camera frame, row by row."""
        f = self.focal_px
        u = np.arange(self.width) + 0.5
        v = np.arange(self.height) + 0.5
        uu, vv = np.meshgrid(u, v)  # (H, W): row v, column u
        d = np.stack([np.ones_like(uu), (0.5 * self.width - uu) / f,
                      (0.5 * self.height - vv) / f], axis=-1).reshape(-1, 3)
        return rays.unit_rows(d)[0]

    def origins(self) -> np.ndarray:
        """(H * W, 3) float64: every ray starts at the camera centre."""
        return np.zeros((self.width * self.height, 3))

    def image(self, per_ray: np.ndarray) -> np.ndarray:
        """Return (..., H * W) values of the rays as (..., H, W) images."""
        per_ray = np.asarray(per_ray)
        return per_ray.reshape(*per_ray.shape[:-1], self.height, self.width)

    def back_project(self, depth: np.ndarray, T_ref_camera: np.ndarray) -> np.ndarray:
        """
        Return the (H, W, 3) points of a depth image (H, W) seen from T_ref_camera (4, 4).

        Points are origin + depth * direction in the frame T_ref_camera is given in; a NaN
        depth gives a NaN point.
        """
        depth = np.asarray(depth, dtype=np.float64)
        if depth.shape != (self.height, self.width):
            raise ValueError(f"depth image has shape {depth.shape}, the camera is "
                             f"{self.height} x {self.width} (H x W)")
        T = np.asarray(T_ref_camera, dtype=np.float64)
        d = self.directions() @ T[:3, :3].T
        o = np.broadcast_to(T[:3, 3], d.shape)
        return rays.point_at_depth(o, d, depth.reshape(-1)).reshape(self.height, self.width, 3)
