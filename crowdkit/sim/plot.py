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


BEHAVIOUR_COLUMNS = ("agents", "reached_goal", "last_arrival_s", "travel_speed_mps",
                     "min_clearance_m", "overlap_events")


def behaviour_table(results: Mapping[str, SimulationResult]) -> pd.DataFrame:
    """One row per policy: agents, agents that reached their goal, time of the last arrival (s),
    mean speed on the way to the goal (m/s), minimum clearance d − r_i − r_j (m, < 0: overlap)
    and overlap count (pair-steps overlapping > 1 cm), from each run's metrics (``Simulation``)."""
    rows = {name: [r.metrics[c] for c in BEHAVIOUR_COLUMNS] for name, r in results.items()}
    df = pd.DataFrame.from_dict(rows, orient="index", columns=list(BEHAVIOUR_COLUMNS))
    for c in ("agents", "reached_goal", "overlap_events"):
        df[c] = df[c].astype("int64")
    df.index.name = "policy"
    return df


def plot_policy_comparison(*, trajectories: Mapping[str, pd.DataFrame], obstacles=(),
                           goals: Mapping[int, tuple[float, float]] | None = None,
                           radii: Mapping[int, float] | None = None,
                           table: pd.DataFrame | None = None, ncols: int = 4,
                           title: str | None = None):
    """Small multiples of whole trajectories (x, y in m), one panel per policy → Figure (Agg).

    Each agent is a thin line coloured by its id; its final position a disk of its radius
    (``radii``, default 0.3 m), outlined in black when it has not reached its goal (``goals``,
    within one radius, as the engine counts); goals are small crosses; obstacles grey polygons.
    With ``table`` (:func:`behaviour_table`), each title carries agents at goal, last arrival
    and overlap count. All panels share the axis limits so policies compare at a glance.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle

    if not trajectories:
        raise InputError("plot_policy_comparison needs at least one trajectory table")
    n = len(trajectories)
    ncols = max(1, min(ncols, n))
    nrows = int(np.ceil(n / ncols))
    fig = Figure(figsize=(3.4 * ncols, 3.6 * nrows), constrained_layout=True)
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=True, sharey=True)
    allxy = np.concatenate([df[[S.X, S.Y]].to_numpy() for df in trajectories.values()]
                           or [np.zeros((0, 2))])
    cmap = matplotlib.colormaps["hsv"]
    for ax, (name, df) in zip(axes.flat, trajectories.items()):
        ids = np.unique(df[S.AGENT_ID].to_numpy())
        for k, (aid, g) in enumerate(df.groupby(S.AGENT_ID, sort=True)):
            c = cmap(k / max(len(ids), 1))
            r = (radii or {}).get(int(aid), 0.3)
            ax.plot(g[S.X], g[S.Y], lw=0.6, color=c, alpha=0.7)
            end = (float(g[S.X].iloc[-1]), float(g[S.Y].iloc[-1]))
            at_goal = True
            if goals and int(aid) in goals:
                gx, gy = goals[int(aid)]
                ax.plot(gx, gy, "x", ms=3, color=c, mew=0.8)
                at_goal = np.hypot(end[0] - gx, end[1] - gy) <= r
            ax.add_patch(Circle(end, r, facecolor=c, alpha=0.85,
                                edgecolor="none" if at_goal else "black", lw=1.0))
        for poly in obstacles:
            p = np.asarray(poly).reshape(-1, 2)
            ax.fill(p[:, 0], p[:, 1], color="0.6")
        label = name
        if table is not None and name in table.index:
            row = table.loc[name]
            last = row["last_arrival_s"]
            label += (f"\n{int(row['reached_goal'])}/{int(row['agents'])} at goal"
                      + (f", last {last:.1f} s" if np.isfinite(last) else "")
                      + f", {int(row['overlap_events'])} overlaps")
        ax.set_title(label, fontsize=9)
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
