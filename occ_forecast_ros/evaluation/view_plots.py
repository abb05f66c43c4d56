"""
Pictures of novel views of a forecast (``occ-forecast render``; matplotlib, Agg backend).

* plot_depth_image: a camera's dense depth image, near dark and far bright, with the
  pixels that are no surface marked: escaped (the ray leaves the grid first) and outside
  (the ray never enters the grid).
* plot_cloud_bev: a rendered cloud from above, coloured by height, with the grid's
  outline and the viewpoint.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Patch, Rectangle  # noqa: E402

from ..core.views import ESCAPED, OUTSIDE, SURFACE  # noqa: E402

ESCAPED_RGB = (0.35, 0.75, 1.0)  # light blue: no surface before the grid boundary
OUTSIDE_RGB = (0.55, 0.55, 0.55)  # grey: the ray never enters the grid
DEPTH_CMAP = "magma"  # black (near) to pale yellow (far)


def plot_depth_image(depth: np.ndarray, status: np.ndarray, path: str | Path, title: str = "",
                     vmax: float | None = None) -> Path:
    """
    Draw a depth image (H, W) metres with its status (H, W) codes, near dark, far bright.

    vmax: the far end of the colour scale (default: the largest surface depth), so that
    several steps can share one scale.
    """
    path = Path(path)
    depth = np.asarray(depth, dtype=np.float64)
    status = np.asarray(status)
    surface = status == SURFACE
    if vmax is None:
        vmax = float(depth[surface].max()) if surface.any() else 1.0
    cmap = plt.get_cmap(DEPTH_CMAP)
    rgb = cmap(np.clip(np.nan_to_num(depth) / max(vmax, 1e-6), 0.0, 1.0))[..., :3]
    rgb[status == ESCAPED] = ESCAPED_RGB
    rgb[status == OUTSIDE] = OUTSIDE_RGB
    h, w = depth.shape
    width_in = 7.0
    fig, ax = plt.subplots(figsize=(width_in, width_in * h / w + 1.1))
    ax.imshow(rgb, interpolation="nearest")
    ax.set_xticks([])
    ax.set_yticks([])
    scale = plt.cm.ScalarMappable(norm=plt.Normalize(0.0, vmax), cmap=cmap)
    fig.colorbar(scale, ax=ax, orientation="horizontal", fraction=0.05, pad=0.02,
                 label="depth along the ray (m)")
    handles = [Patch(color=ESCAPED_RGB, label="escaped: no surface in the grid"),
               Patch(color=OUTSIDE_RGB, label="never enters the grid")]
    ax.legend(handles=handles, loc="upper right", fontsize=7, framealpha=0.8)
    return _save(fig, path, title)


def plot_cloud_bev(points: np.ndarray, grid, path: str | Path, title: str = "",
                   viewpoint: np.ndarray | None = None, margin_m: float = 2.0) -> Path:
    """
    Draw a cloud (N, 3) from above, coloured by height (z), in the grid's frame.

    viewpoint: (4, 4) the pose it was seen from, drawn as a triangle with its heading.
    """
    path = Path(path)
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    fig, ax = plt.subplots(figsize=(6.4, 6.0))
    lo, hi = (np.percentile(pts[:, 2], [2, 98]) if len(pts) else (0.0, 1.0))
    sc = ax.scatter(pts[:, 0], pts[:, 1], s=0.15, c=pts[:, 2], cmap="viridis", vmin=lo,
                    vmax=max(hi, lo + 1e-3), linewidths=0, rasterized=True)
    fig.colorbar(sc, ax=ax, fraction=0.046, pad=0.02, label="z (m)")
    ax.add_patch(Rectangle((grid.x_range[0], grid.y_range[0]),
                           grid.x_range[1] - grid.x_range[0], grid.y_range[1] - grid.y_range[0],
                           fill=False, ec="0.5", lw=0.8, ls="--"))
    if viewpoint is not None:
        T = np.asarray(viewpoint, dtype=np.float64)
        ax.plot(T[0, 3], T[1, 3], "r^", ms=6)
        ax.arrow(T[0, 3], T[1, 3], 4 * T[0, 0], 4 * T[1, 0], color="r", width=0.15)
    ax.set_xlim(grid.x_range[0] - margin_m, grid.x_range[1] + margin_m)
    ax.set_ylim(grid.y_range[0] - margin_m, grid.y_range[1] + margin_m)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return _save(fig, path, f"{title} ({len(pts)} points)" if title else f"{len(pts)} points")


def _save(fig, path: Path, title: str) -> Path:
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
