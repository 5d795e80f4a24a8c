"""Prediction figures: D4.3 Figure 8 (samples on ETH/UCY) and the toy study's Figures 9, 12, 13.

Figure 8 colours: observed in blue, ground truth in cyan, constant velocity in orange, the
predicted samples as magenta points. Figures are drawn on the Agg canvas directly (no pyplot
state, safe in pipelines and tests).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from crowdkit.errors import InputError
from crowdkit.prediction.toy.data import ToySet
from crowdkit.prediction.toy.train import VARIANT_LABELS


def _new_figure(figsize_in) -> Figure:
    fig = Figure(figsize=figsize_in)
    FigureCanvasAgg(fig)
    return fig


def turning_agent(ws) -> int:
    """Index of the walking agent (> 1 m observed, > 2 m predicted) of a WindowSet whose heading
    turns most between the observation and the future: Figure 8's kind of example."""
    d_obs = ws.obs[:, -1] - ws.obs[:, 0]
    d_fut = ws.fut[:, -1] - ws.fut[:, 0]
    turn = np.abs(np.angle(np.exp(1j * (np.arctan2(d_fut[:, 1], d_fut[:, 0])
                                        - np.arctan2(d_obs[:, 1], d_obs[:, 0])))))
    walking = (np.hypot(*d_obs.T) > 1.0) & (np.hypot(*d_fut.T) > 2.0)
    return int(np.argmax(np.where(walking, turn, -1.0)))


def plot_predictions(*, obs: np.ndarray, truth: np.ndarray, samples: np.ndarray, cv: np.ndarray
                     | None = None,
                     title: str = "", figsize_in: tuple[float, float] = (6.0, 6.0)) -> Figure:
    """One panel: obs (N, n_obs, 2), truth (N, n_pred, 2), samples (K, N, n_pred,
    2), cv (N, n_pred, 2) in m."""
    obs, truth, samples = (np.asarray(a, dtype=np.float64) for a in (obs, truth, samples))
    if obs.ndim != 3 or truth.ndim != 3 or samples.ndim != 4 or samples.shape[1:] != truth.shape \
            or obs.shape[0] != truth.shape[0]:
        raise InputError(f"shapes obs {obs.shape}, truth {truth.shape}, samples {samples.shape} do "
                         "not match")
    if cv is not None and np.shape(cv) != truth.shape:
        raise InputError(f"cv must have the shape of truth {truth.shape}, got {np.shape(cv)}")
    fig = _new_figure(figsize_in)
    ax = fig.add_subplot(1, 1, 1)
    pts = samples.reshape(-1, 2)
    ax.scatter(pts[:, 0], pts[:, 1], s=2, c="magenta", alpha=0.3, linewidths=0,
               label=f"predicted samples (K={samples.shape[0]})")
    for i in range(obs.shape[0]):
        first = i == 0
        ax.plot(obs[i, :, 0], obs[i, :, 1], "-o", color="tab:blue", ms=2, label="observed" if first
                else None)
        gt = np.concatenate([obs[i, -1:], truth[i]])
        ax.plot(gt[:, 0], gt[:, 1], "-", color="cyan", lw=2, label="ground truth" if first
                else None)
        if cv is not None:
            c = np.concatenate([obs[i, -1:], np.asarray(cv)[i]])
            ax.plot(c[:, 0], c[:, 1], "--", color="orange", lw=1.5, label="constant velocity"
                    if first else None)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if title:
        ax.set_title(title)
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    return fig


def _draw_toy(ax, toy: ToySet, *, futures: bool = True, lw: float = 0.8) -> None:
    obs = toy.condition_obs()
    for o in obs:
        ax.plot(o[:, 0], o[:, 1], "-", color="tab:blue", lw=1.5)
    ax.scatter(obs[:, 0, 0], obs[:, 0, 1], s=25, color="tab:blue", zorder=3)
    if futures:
        for o, f in zip(toy.obs, toy.fut):
            track = np.concatenate([o[-1:], f])
            ax.plot(track[:, 0], track[:, 1], "-", color="tab:red", lw=lw, alpha=0.5)
        ax.scatter(toy.fut[:, -1, 0], toy.fut[:, -1, 1], s=6, color="tab:green", zorder=3)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def plot_toy(toy: ToySet, *, figsize_in: tuple[float, float] = (5.0, 5.0)):
    """Figure 9: observed parts (blue, starts as dots), predicted parts (red), endpoints (green)."""
    fig = _new_figure(figsize_in)
    ax = fig.add_subplot(1, 1, 1)
    _draw_toy(ax, toy)
    p = toy.params
    ax.set_title(f"toy set: {p.n_conditions} conditions x {p.n_modes} modes, N = {len(toy)}")
    fig.tight_layout()
    return fig


def plot_toy_samples(toy: ToySet, samples: Mapping[str, Mapping[int, np.ndarray]], *,
                     panel_in: float = 1.9):
    """Figure 12: rows = variants, columns = iterations; generated samples (C, K, n_pred, 2) in
    magenta over the observed conditions (blue) and the real endpoints (green)."""
    variants = list(samples)
    if not variants:
        raise InputError("no samples to plot")
    its = sorted({it for v in variants for it in samples[v]})
    fig = _new_figure((panel_in * len(its) + 1.2, panel_in * len(variants)))
    for r, v in enumerate(variants):
        for c, it in enumerate(its):
            ax = fig.add_subplot(len(variants), len(its), r * len(its) + c + 1)
            _draw_toy(ax, toy, futures=False)
            ax.scatter(toy.fut[:, -1, 0], toy.fut[:, -1, 1], s=3, color="tab:green", zorder=2)
            if it in samples[v]:
                s = np.asarray(samples[v][it])
                last = toy.condition_obs()[:, -1][:, None, None]  # (C, 1, 1, 2)
                tracks = np.concatenate([np.broadcast_to(last, (*s.shape[:2], 1, 2)), s], axis=2)
                for tr in tracks.reshape(-1, tracks.shape[2], 2):
                    ax.plot(tr[:, 0], tr[:, 1], "-", color="magenta", lw=0.4, alpha=0.5)
                ax.scatter(s[:, :, -1, 0].ravel(), s[:, :, -1, 1].ravel(), s=2, color="magenta",
                           zorder=4)
            if r == 0:
                ax.set_title(f"iteration {it}", fontsize="small")
            if c == 0:
                ax.set_ylabel(VARIANT_LABELS.get(v, v), fontsize="small")
            ax.set_xlim(-1.1, 1.1)
            ax.set_ylim(-1.1, 1.1)
    fig.tight_layout()
    return fig


def plot_toy_curves(curves, *, spread: str = "minmax",
                    figsize_in: tuple[float, float] = (7.5, 7.0)):
    """Figure 13: 1-NN accuracy (%, 50 ideal) and EMD (m) over iterations, per variant.

    ``curves``: a DataFrame with columns variant, seed, iteration, nn_acc (fraction), emd. The
    line is the mean over seeds, the band its ``spread``: "minmax" or "std" (+- 1 sd).
    """
    if spread not in ("minmax", "std"):
        raise InputError(f"spread={spread!r} is not 'minmax' or 'std'")
    missing = {"variant", "seed", "iteration", "nn_acc", "emd"} - set(curves.columns)
    if missing:
        raise InputError(f"curves lack columns {sorted(missing)}")
    fig = _new_figure(figsize_in)
    axes = [fig.add_subplot(2, 1, 1), fig.add_subplot(2, 1, 2)]
    for v, g in curves.groupby("variant", sort=False):
        for ax, col, scale in ((axes[0], "nn_acc", 100.0), (axes[1], "emd", 1.0)):
            st = g.groupby("iteration")[col].agg(["mean", "min", "max", "std"]).sort_index()
            x = st.index.to_numpy()
            (line,) = ax.plot(x, st["mean"] * scale, "-", lw=1.4, label=VARIANT_LABELS.get(v, v))
            if spread == "minmax":
                lo, hi = st["min"], st["max"]
            else:
                sd = st["std"].fillna(0.0)
                lo, hi = st["mean"] - sd, st["mean"] + sd
            ax.fill_between(x, lo * scale, hi * scale, color=line.get_color(), alpha=0.15, lw=0)
    axes[0].axhline(50.0, color="k", lw=0.8, ls=":")
    axes[0].set_ylabel("1-NN accuracy (%)")
    axes[1].set_ylabel("EMD (m, mean Euclidean ground metric)")
    axes[1].set_xlabel("iteration")
    axes[0].legend(fontsize="x-small", ncol=2)
    n_seeds = curves.groupby("variant")["seed"].nunique().max()
    axes[0].set_title(f"mean over {n_seeds} seed(s), band: "
                      f"{'min-max' if spread == 'minmax' else '1 sd'}",
                      fontsize="small")
    fig.tight_layout()
    return fig
