"""Figures of the imputation study: D4.3 Figure 23 (MSE vs local density) and Figure 24 (frames).

Both return a matplotlib Figure drawn with the Agg backend; nothing is shown or saved here.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure

from crowdkit.errors import InputError
from crowdkit.grid import Grid

__all__ = ["ImputationFrame", "plot_mse_vs_density", "plot_imputation_frames"]

METHOD_STYLE = {"ours": ("tab:red", "o"), "pcf": ("tab:green", "s"),
                "vanilla_mot": ("tab:blue", "^")}
_COLUMNS = ("dataset", "robot_id", "method", "mse", "density")


def plot_mse_vs_density(results: pd.DataFrame, *, methods: Sequence[str] | None = None) -> Figure:
    """Figure 23: per robot trajectory, mean MSE against mean local density, one panel per dataset.

    ``results`` has one row per (robot-frame, hypothesis) with columns dataset, robot_id, method,
    mse, density; each point averages one (dataset, robot_id, method), with a linear trend per
    method (drawn when the method has points at two or more densities).
    """
    missing = [c for c in _COLUMNS if c not in results.columns]
    if missing:
        raise InputError(f"results lacks columns {missing}")
    if results.empty:
        raise InputError("results is empty: nothing to plot")
    per_robot = (results.groupby(["dataset", "robot_id", "method"], sort=True, observed=True)
                 [["mse", "density"]].mean().reset_index())
    datasets = list(dict.fromkeys(results["dataset"].astype(str)))   # order of appearance
    methods = list(methods) if methods is not None else list(dict.fromkeys(results["method"]))
    fig = Figure(figsize=(4.5 * len(datasets), 3.8), layout="constrained")
    axes = fig.subplots(1, len(datasets), squeeze=False)[0]
    for ax, ds in zip(axes, datasets):
        part = per_robot[per_robot["dataset"].astype(str) == ds]
        for m in methods:
            pts = part[part["method"] == m].sort_values("density")
            if pts.empty:
                continue
            color, marker = METHOD_STYLE.get(m, (None, "o"))
            sc = ax.scatter(pts["density"], pts["mse"], s=16, marker=marker, color=color,
                            alpha=0.7, label=m)
            x, y = pts["density"].to_numpy(float), pts["mse"].to_numpy(float)
            if np.unique(x).size >= 2:
                a, b = np.polyfit(x, y, 1)
                xs = np.array([x.min(), x.max()])
                ax.plot(xs, a * xs + b, color=sc.get_facecolor()[0], lw=1.5)
        ax.set_title(ds)
        ax.set_xlabel("local density at the robot (1/m²)")
        ax.set_ylabel("occupancy MSE")
        ax.legend(fontsize=8)
    return fig


@dataclass(frozen=True, eq=False)   # holds arrays: compare fields, not records
class ImputationFrame:
    """What Figure 24 shows of one robot-frame; positions (n, 2) m, maps (ny, nx) on ``grid``."""

    grid: Grid
    robot_xy: np.ndarray
    truth_xy: np.ndarray
    detected_xy: np.ndarray
    blind: np.ndarray
    q: np.ndarray
    imputed_xy: np.ndarray
    title: str = ""


def plot_imputation_frames(frames: Sequence[ImputationFrame]) -> Figure:
    """Figure 24: per frame, q(x) over the blind spots, true crowd, detections, imputed agents."""
    if len(frames) == 0:
        raise InputError("plot_imputation_frames needs at least one frame")
    fig = Figure(figsize=(3.6 * len(frames), 6.0), layout="constrained")
    axes = fig.subplots(1, len(frames), squeeze=False)[0]
    for ax, f in zip(axes, frames):
        if np.shape(f.blind) != f.grid.shape or np.shape(f.q) != f.grid.shape:
            raise InputError(f"frame {f.title!r}: blind and q must have the grid's shape "
                             f"{f.grid.shape}")
        ext = f.grid.extent
        ax.imshow(np.where(f.blind, 0.85, 1.0), origin="lower", extent=ext, cmap="gray",
                  vmin=0, vmax=1, interpolation="nearest")
        qm = np.ma.masked_where(~np.asarray(f.blind) | (np.asarray(f.q) <= 0), f.q)
        positive = np.asarray(f.q)[np.asarray(f.blind) & (np.asarray(f.q) > 0)]
        norm = (LogNorm(vmin=positive.min(), vmax=positive.max())  # q spans decades
                if positive.size and positive.max() > 100 * positive.min() else None)
        im = ax.imshow(qm, origin="lower", extent=ext, cmap="viridis", alpha=0.8,
                       interpolation="nearest", norm=norm)
        fig.colorbar(im, ax=ax, label="q(x)", shrink=0.6)
        for xy, style in ((f.truth_xy, dict(s=60, facecolors="none", edgecolors="k", label="true")),
                          (f.detected_xy, dict(s=18, color="tab:blue", label="detected")),
                          (f.imputed_xy, dict(s=30, marker="x", color="tab:red", label="imputed"))):
            p = np.asarray(xy, float).reshape(-1, 2)
            ax.scatter(p[:, 0], p[:, 1], **style)
        r = np.asarray(f.robot_xy, float).reshape(2)
        ax.scatter([r[0]], [r[1]], marker="*", s=120, color="orange", edgecolors="k", label="robot")
        ax.set_xlim(ext[0], ext[1])
        ax.set_ylim(ext[2], ext[3])
        ax.set_aspect("equal")
        ax.set_title(f.title, fontsize=8)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=4, fontsize=8)
    return fig
