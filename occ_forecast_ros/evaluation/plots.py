"""
Figures for training and evaluation (matplotlib, Agg backend: no display needed).

* plot_training_curves: training loss per step (raw and smoothed) and validation
  near-field L1 per epoch.
* plot_bev_forecast: bird's-eye view of the forecast occupancy per future time (max over
  z of 1 - exp(-sigma)) beside the real future scan at that time.
* plot_rendered_vs_real: the rendered future point cloud (origin + depth * direction of
  each query ray) beside the real one, per future time, bird's-eye view.
* plot_ray_errors_bev: per-ray errors of a few methods at the rays' real end points,
  bird's-eye view, one panel per method, one colour scale (``evaluate --breakdown``).
* plot_scanline: the methods' depths and the real depth along one scan line, against
  azimuth (``evaluate --breakdown``).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _smooth(values: np.ndarray, window: int) -> np.ndarray:
    if len(values) < window or window < 2:
        return values
    kernel = np.ones(window) / window
    head = np.cumsum(values[:window - 1]) / np.arange(1, window)
    return np.concatenate([head, np.convolve(values, kernel, mode="valid")])


def plot_training_curves(history: Sequence[dict[str, Any]], val_history: Sequence[dict[str, Any]],
                         path: str | Path, title: str = "training") -> Path:
    """Loss per step (left) and validation near-field L1 per horizon per epoch (right)."""
    path = Path(path)
    fig, (ax_loss, ax_val) = plt.subplots(1, 2, figsize=(11, 4))
    if history:
        steps = np.array([r["step"] for r in history])
        loss = np.array([r["loss"] for r in history])
        ax_loss.plot(steps, loss, color="0.75", lw=0.8, label="per step")
        ax_loss.plot(steps, _smooth(loss, max(1, len(loss) // 50)), color="C0", lw=1.5,
                     label="smoothed")
    if val_history:
        ax_loss.plot([v["step"] for v in val_history], [v["loss"] for v in val_history],
                     "o-", color="C3", label="validation")
        keys = [k for k in val_history[0]["near_field"] if k != "mean"]
        epochs = [v["epoch"] for v in val_history]
        for i, key in enumerate(keys):
            ax_val.plot(epochs, [v["near_field"][key]["l1"] for v in val_history], "o-",
                        color=plt.cm.viridis(i / max(1, len(keys) - 1)), label=f"{key} s")
        ax_val.legend(title="horizon", fontsize=8)
    else:
        ax_val.text(0.5, 0.5, "no validation data", ha="center", va="center",
                    transform=ax_val.transAxes)
    ax_loss.set(xlabel="step", ylabel="depth loss (m)", title=title)
    ax_loss.legend(fontsize=8)
    ax_val.set(xlabel="epoch", ylabel="near-field L1 (m)", title="validation")
    for ax in (ax_loss, ax_val):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _limits(ax, grid) -> None:
    ax.set_xlim(*grid.x_range)
    ax.set_ylim(*grid.y_range)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def plot_bev_forecast(probability: np.ndarray, future_points: Sequence[np.ndarray],
                      origins: np.ndarray, grid, times_s: Sequence[float], path: str | Path,
                      title: str = "", z_min_m: float | None = None) -> Path:
    """
    Forecast occupancy (BEV, max over z) per horizon, above the real future scan.

    probability: [T, Z, Y, X] occupancy probability; future_points: per time (N_t, 3)
    real returns in the reference frame; origins: (T, 3) sensor origins. z_min_m: only
    voxels whose centre is above this height enter the max (the road would otherwise
    make every cell occupied); real points below it are left out too.
    """
    path = Path(path)
    n_t = len(times_s)
    levels = grid.z_centres > z_min_m if z_min_m is not None else np.ones(grid.shape_zyx[0], bool)
    if not levels.any():
        levels[:] = True
    fig, axes = plt.subplots(2, n_t, figsize=(3.2 * n_t, 6.4), squeeze=False)
    for t in range(n_t):
        bev = np.asarray(probability[t])[levels].max(axis=0)
        ax = axes[0, t]
        ax.imshow(bev, origin="lower", extent=grid.bev_extent, cmap="magma", vmin=0, vmax=1,
                  interpolation="nearest")
        ax.plot(*origins[t, :2], "c^", ms=5)
        ax.set_title(f"forecast +{times_s[t]:g} s")
        _limits(ax, grid)
        ax = axes[1, t]
        pts = np.asarray(future_points[t])
        if z_min_m is not None:
            pts = pts[pts[:, 2] > z_min_m]
        ax.scatter(pts[:, 0], pts[:, 1], s=0.2, c=pts[:, 2], cmap="viridis", linewidths=0)
        ax.plot(*origins[t, :2], "r^", ms=5)
        ax.set_title(f"real scan +{times_s[t]:g} s ({len(pts)} pts)")
        _limits(ax, grid)
    return _save(fig, path, title)


def plot_rendered_vs_real(rendered: Sequence[np.ndarray], real: Sequence[np.ndarray],
                          grid, times_s: Sequence[float], path: str | Path,
                          title: str = "", margin_m: float = 10.0) -> Path:
    """
    Plot the rendered future cloud beside the real one, BEV, coloured by height.

    The rendered cloud is on top, the real one at the bottom.
    """
    path = Path(path)
    n_t = len(times_s)
    fig, axes = plt.subplots(2, n_t, figsize=(3.2 * n_t, 6.4), squeeze=False)
    all_z = np.concatenate([np.asarray(p)[:, 2] for p in list(rendered) + list(real)] or [[0.0]])
    vmin, vmax = (np.percentile(all_z, [2, 98]) if all_z.size else (0.0, 1.0))
    for t in range(n_t):
        for row, (pts, label) in enumerate(((rendered[t], "rendered"), (real[t], "real"))):
            ax = axes[row, t]
            pts = np.asarray(pts)
            ax.scatter(pts[:, 0], pts[:, 1], s=0.2, c=pts[:, 2], cmap="viridis",
                       vmin=vmin, vmax=vmax, linewidths=0)
            ax.set_title(f"{label} +{times_s[t]:g} s")
            ax.set_xlim(grid.x_range[0] - margin_m, grid.x_range[1] + margin_m)
            ax.set_ylim(grid.y_range[0] - margin_m, grid.y_range[1] + margin_m)
            ax.set_aspect("equal")
            ax.add_patch(plt.Rectangle((grid.x_range[0], grid.y_range[0]),
                                       grid.x_range[1] - grid.x_range[0],
                                       grid.y_range[1] - grid.y_range[0],
                                       fill=False, ec="0.5", lw=0.8, ls="--"))
    return _save(fig, path, title)


def plot_ray_errors_bev(ends: np.ndarray, errors: dict[str, np.ndarray], origins: np.ndarray,
                        grid, path: str | Path, title: str = "", vmax: float | None = None
                        ) -> Path:
    """
    Per-ray error (m) of each method at its ray's real end point, bird's-eye view.

    ends: (n, 3) real returns; errors: {panel label: (n,) error, NaN where none};
    origins: (T, 3) future sensor origins. Every panel shares one colour scale, up to
    ``vmax`` (default: the 98th percentile of all errors, at least 0.5 m); the rays
    are drawn in order of error, the largest on top.
    """
    path = Path(path)
    ends = np.asarray(ends, dtype=np.float64).reshape(-1, 3)
    n = max(1, len(errors))
    fig, axes = plt.subplots(1, n, figsize=(5.6 * n + 1.0, 5.4), squeeze=False,
                             layout="constrained")
    finite = np.concatenate([e[np.isfinite(e)] for e in errors.values()] or [np.zeros(0)])
    if vmax is None:
        vmax = max(0.5, float(np.percentile(finite, 98))) if finite.size else 1.0
    image = None
    for ax, (label, err) in zip(axes[0], errors.items()):
        err = np.asarray(err, dtype=np.float64)
        ok = np.isfinite(err)
        order = np.argsort(err[ok], kind="stable")
        pts = ends[ok][order]
        image = ax.scatter(pts[:, 0], pts[:, 1], s=0.6, c=err[ok][order], cmap="inferno_r",
                           vmin=0.0, vmax=vmax, linewidths=0)
        ax.plot(*np.asarray(origins)[:, :2].T, "c^-", ms=4, lw=1)
        mean = float(err[ok].mean()) if ok.any() else float("nan")
        ax.set_title(f"{label}: mean {mean:.2f} m, {int(ok.sum())} rays", fontsize=10)
        _limits(ax, grid)
        ax.set_facecolor("0.85")
    if image is not None:
        fig.colorbar(image, ax=axes[0].tolist(), shrink=0.8, label="near-field L1 (m)")
    if title:
        fig.suptitle(title)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def plot_scanline(azimuth_deg: np.ndarray, real: np.ndarray, depths: dict[str, np.ndarray],
                  path: str | Path, exit_m: np.ndarray | None = None, title: str = "") -> Path:
    """
    Depth along one scan line against azimuth: the real depth and each method's.

    azimuth_deg, real: (n,) the rays' azimuth and real depth |OQ|; depths: {label: (n,)
    depth}; exit_m: (n,) where each ray leaves the volume (drawn dashed), or None.
    """
    path = Path(path)
    order = np.argsort(np.asarray(azimuth_deg), kind="stable")
    az = np.asarray(azimuth_deg)[order]
    fig, ax = plt.subplots(figsize=(12, 4.2))
    if exit_m is not None:
        ax.plot(az, np.asarray(exit_m)[order], "--", color="0.6", lw=0.8, label="volume boundary")
    ax.plot(az, np.asarray(real)[order], ".", color="k", ms=2.5, label="real")
    for i, (label, depth) in enumerate(depths.items()):
        ax.plot(az, np.asarray(depth)[order], ".", color=f"C{i}", ms=2.0, alpha=0.8,
                label=label)
    ax.set(xlabel="azimuth (deg)", ylabel="depth along the ray (m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, markerscale=4, loc="upper right")
    return _save(fig, path, title)


def _save(fig, path: str | Path, title: str | None) -> Path:
    """Give the figure its title, write it to ``path`` and close it."""
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
