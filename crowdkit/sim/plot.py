"""A Figure 27-like comparison (D4.3 §3.3.3.1.1): one scenario, several policies, one panel each."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from crowdkit import schema as S
from crowdkit.errors import InputError
from crowdkit.sim.model import Scenario
from crowdkit.sim.policy import Policy
from crowdkit.sim.scenario import with_policy
from crowdkit.sim.simulation import Simulation, SimulationResult


def compare_policies(*, scenario: Scenario, policies: Mapping[str, Policy],
                     n_steps: int | None = None, seed: int = 0) -> dict[str, SimulationResult]:
    """Run ``scenario`` once per policy (every agent on that policy), in the given order."""
    if not policies:
        raise InputError("compare_policies needs at least one policy")
    return {name: Simulation(with_policy(scenario, p), seed=seed).run(n_steps=n_steps)
            for name, p in policies.items()}


def plot_policy_comparison(*, trajectories: Mapping[str, pd.DataFrame], obstacles=(),
                           ncols: int = 4, title: str | None = None):
    """Small multiples of trajectories (x, y in m), one panel per policy → matplotlib Figure (Agg).

    Each agent is a line coloured by its id, its final position a dot; obstacles are grey
    polygons; all panels share the axis limits so policies compare at a glance.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    if not trajectories:
        raise InputError("plot_policy_comparison needs at least one trajectory table")
    n = len(trajectories)
    ncols = max(1, min(ncols, n))
    nrows = int(np.ceil(n / ncols))
    fig = Figure(figsize=(3.2 * ncols, 3.2 * nrows), constrained_layout=True)
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=True, sharey=True)
    allxy = np.concatenate([df[[S.X, S.Y]].to_numpy() for df in trajectories.values()] or [np.zeros((0, 2))])
    for ax, (name, df) in zip(axes.flat, trajectories.items()):
        ids = np.unique(df[S.AGENT_ID].to_numpy())
        cmap = matplotlib.colormaps["hsv"]
        for k, (aid, g) in enumerate(df.groupby(S.AGENT_ID, sort=True)):
            c = cmap(k / max(len(ids), 1))
            ax.plot(g[S.X], g[S.Y], lw=0.8, color=c)
            ax.plot(g[S.X].iloc[-1], g[S.Y].iloc[-1], "o", ms=2.5, color=c)
        for poly in obstacles:
            p = np.asarray(poly).reshape(-1, 2)
            ax.fill(p[:, 0], p[:, 1], color="0.6")
        ax.set_title(name, fontsize=10)
        ax.set_aspect("equal")
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    if allxy.size:
        lo = allxy.min(axis=0) - 1
        hi = allxy.max(axis=0) + 1
        axes.flat[0].set_xlim(lo[0], hi[0])
        axes.flat[0].set_ylim(lo[1], hi[1])
    for ax in axes[-1]:
        ax.set_xlabel("x (m)")
    for ax in axes[:, 0]:
        ax.set_ylabel("y (m)")
    if title:
        fig.suptitle(title)
    return fig
