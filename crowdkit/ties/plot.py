"""Figures of D4.3 section 2.2.5-2.2.6: tie histograms (Fig. 18), entropies (Fig. 22), a frame
with strong ties and communities (Fig. 19).

Every function returns a ``matplotlib.figure.Figure`` built without pyplot (no GUI backend, no
global state; save it with ``fig.savefig``). Polar plots are in the agent's frame with the
heading pointing up and angles counter-clockwise, so +90 deg (the agent's left) is on the left.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from crowdkit import schema
from crowdkit.errors import InputError
from crowdkit.ties.communities import community_velocities, find_communities, strong_pairs
from crowdkit.ties.histogram import TieHistograms


def plot_tie_histograms(*, histograms: Mapping[str, TieHistograms], style: str = "d43",
                        vmax_quantile: float = 0.99) -> Figure:
    """Figure 18: p(delta|tau=S,H) (left) and p(delta|tau=A,H) (right), one row per dataset.

    The colour scale of each panel runs from 0 to the ``vmax_quantile`` of its pdf, so that the
    small inner bins (whose density per m^2 is noisy) do not wash out the pattern.
    """
    if not histograms:
        raise InputError("histograms is empty: give at least one dataset")
    names = list(histograms)
    fig = Figure(figsize=(7.0, 3.2 * len(names)), layout="constrained")
    for row, name in enumerate(names):
        h = histograms[name]
        if not isinstance(h, TieHistograms):
            raise InputError(f"histograms[{name!r}] is a {type(h).__name__}, not TieHistograms")
        for col, kind in enumerate(("strong", "absent")):
            ax = fig.add_subplot(len(names), 2, 2 * row + col + 1, projection="polar")
            p = h.pdf(kind, style)
            vmax = float(np.quantile(p, vmax_quantile)) or 1.0
            th, rr = np.meshgrid(h.theta_edges, h.rho_edges)
            mesh = ax.pcolormesh(th, rr, p, cmap="viridis", vmin=0.0, vmax=vmax, shading="flat")
            ax.set_theta_zero_location("N")
            ax.set_theta_direction(1)
            ax.set_ylim(0, h.r_max_m)
            ax.tick_params(labelsize=6)
            count = h.n_strong if kind == "strong" else h.n_absent
            empty = " (empty)" if h.is_empty(kind) else ""
            ax.set_title(f"{name}: {kind}{empty}\nN = {count}", fontsize=8)
            fig.colorbar(mesh, ax=ax, shrink=0.7, pad=0.1).ax.tick_params(labelsize=6)
    return fig


def plot_entropy_bars(*, entropies: Mapping[str, tuple[float, float]] | pd.DataFrame) -> Figure:
    """Figure 22: normalised entropy H-bar of the strong and absent ties per dataset.

    entropies: {dataset: (H_strong, H_absent)} or a DataFrame indexed by dataset with columns
    "strong" and "absent". Lower means more structured.
    """
    if isinstance(entropies, pd.DataFrame):
        if not {"strong", "absent"} <= set(entropies.columns):
            raise InputError("entropies DataFrame needs columns 'strong' and 'absent'")
        items = [(str(k), (float(r["strong"]), float(r["absent"]))) for k,
                 r in entropies.iterrows()]
    else:
        items = [(str(k), (float(v[0]), float(v[1]))) for k, v in entropies.items()]
    if not items:
        raise InputError("entropies is empty: give at least one dataset")
    names = [k for k, _ in items]
    vals = np.array([v for _, v in items])
    fig = Figure(figsize=(max(4.0, 1.1 * len(names) + 1.5), 3.5), layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    x = np.arange(len(names))
    w = 0.38
    ax.bar(x - w / 2, vals[:, 0], w, label="strong ties", color="tab:green")
    ax.bar(x + w / 2, vals[:, 1], w, label="absent ties", color="tab:red")
    ax.axhline(1.0, color="0.4", lw=0.8, ls="--")
    ax.set_xticks(x, names, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel(r"normalised entropy $\bar H$")
    ax.legend(fontsize=8)
    return fig


def plot_tie_frame(*, traj: pd.DataFrame, ties: pd.DataFrame, frame: int,
                   show_absent: bool = False) -> Figure:
    """Figure 19-like: one frame with positions, velocity arrows, strong ties (green lines)
    and the communities (connected components of strong ties) as colours."""
    at = traj[traj[schema.FRAME].to_numpy() == frame]
    if len(at) == 0:
        raise InputError(f"no agent at frame {frame}")
    ids = at[schema.AGENT_ID].to_numpy(np.int64)
    xy = at[[schema.X, schema.Y]].to_numpy(float)
    v = at[[schema.VX, schema.VY]].to_numpy(float)
    tf = ties[ties["frame"].to_numpy() == frame]
    tf = tf[np.isin(tf["i"].to_numpy(), ids) & np.isin(tf["j"].to_numpy(), ids)]
    pairs = strong_pairs(tf, frame=frame)
    labels = find_communities(agent_ids=ids, strong_pairs=pairs)
    vk = community_velocities(labels=labels, velocities=v)

    fig = Figure(figsize=(8.0, 5.0), layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    pos = {int(a): p for a, p in zip(ids, xy)}
    if show_absent:
        ab = tf[tf["tie"].astype(str).to_numpy() == "absent"]
        for i, j in zip(ab["i"].to_numpy(), ab["j"].to_numpy()):
            if i < j:
                ax.plot(*np.column_stack([pos[i], pos[j]]), color="tab:red", lw=0.4, ls="--",
                        alpha=0.5)
    for i, j in pairs:
        ax.plot(*np.column_stack([pos[int(i)], pos[int(j)]]), color="tab:green", lw=1.2, zorder=2)
    cmap = _community_colours(labels.max() + 1)
    ax.scatter(xy[:, 0], xy[:, 1], c=cmap[labels], s=40, edgecolors="k", linewidths=0.5, zorder=3)
    ok = np.all(np.isfinite(v), axis=1)
    ax.quiver(xy[ok, 0], xy[ok, 1], v[ok, 0], v[ok, 1], angles="xy", scale_units="xy",
              scale=1.0, units="dots", width=1.5, headwidth=4, color="k", zorder=4)
    for k in range(labels.max() + 1):  # community velocity at its centroid
        c = xy[labels == k].mean(axis=0)
        if np.all(np.isfinite(vk[k])) and np.sum(labels == k) > 1:
            ax.annotate("", xy=c + vk[k], xytext=c,
                        arrowprops=dict(arrowstyle="->", color=cmap[k], lw=2.0))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"frame {frame}: {len(ids)} agents, {len(pairs)} strong ties, "
                 f"{labels.max() + 1} communities", fontsize=9)
    return fig


def _community_colours(k: int) -> np.ndarray:
    from matplotlib import colormaps
    base = colormaps["tab20"](np.arange(20))
    return base[np.arange(max(k, 1)) % 20]
