"""Figure 8-like plot: observed track, ground truth, constant velocity and K predicted samples.

D4.3 Figure 8 colours: observed in blue, ground truth in cyan, constant velocity in orange, the
128 samples of the predictive distribution as magenta points. The figure is drawn with the Agg
canvas directly (no pyplot state, safe in pipelines and tests).
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from crowdkit.errors import InputError


def plot_predictions(*, obs: np.ndarray, truth: np.ndarray, samples: np.ndarray, cv: np.ndarray | None = None,
                     title: str = "", figsize_in: tuple[float, float] = (6.0, 6.0)) -> Figure:
    """One panel: obs (N, n_obs, 2), truth (N, n_pred, 2), samples (K, N, n_pred, 2), cv (N, n_pred, 2) in m."""
    obs, truth, samples = (np.asarray(a, dtype=np.float64) for a in (obs, truth, samples))
    if obs.ndim != 3 or truth.ndim != 3 or samples.ndim != 4 or samples.shape[1:] != truth.shape \
            or obs.shape[0] != truth.shape[0]:
        raise InputError(f"shapes obs {obs.shape}, truth {truth.shape}, samples {samples.shape} do not match")
    if cv is not None and np.shape(cv) != truth.shape:
        raise InputError(f"cv must have the shape of truth {truth.shape}, got {np.shape(cv)}")
    fig = Figure(figsize=figsize_in)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    pts = samples.reshape(-1, 2)
    ax.scatter(pts[:, 0], pts[:, 1], s=2, c="magenta", alpha=0.3, linewidths=0,
               label=f"predicted samples (K={samples.shape[0]})")
    for i in range(obs.shape[0]):
        first = i == 0
        ax.plot(obs[i, :, 0], obs[i, :, 1], "-o", color="tab:blue", ms=2, label="observed" if first else None)
        gt = np.concatenate([obs[i, -1:], truth[i]])
        ax.plot(gt[:, 0], gt[:, 1], "-", color="cyan", lw=2, label="ground truth" if first else None)
        if cv is not None:
            c = np.concatenate([obs[i, -1:], np.asarray(cv)[i]])
            ax.plot(c[:, 0], c[:, 1], "--", color="orange", lw=1.5, label="constant velocity" if first else None)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if title:
        ax.set_title(title)
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    return fig
