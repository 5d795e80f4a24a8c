"""A plot of a canonical trajectory table (imported on its own: it needs matplotlib)."""

from __future__ import annotations

import pandas as pd

from crowdkit import schema as S


def plot_scene(traj: pd.DataFrame, *, title: str, max_agents: int = 400):
    """Every track (at most ``max_agents``, in (scene, agent_id) order) in metres, equal axes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 6))
    for i, (_, g) in enumerate(traj.groupby([S.SCENE, S.AGENT_ID], sort=True)):
        if i >= max_agents:
            break
        ax.plot(g[S.X].to_numpy(), g[S.Y].to_numpy(), lw=0.6, alpha=0.7)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{title}: {traj[S.AGENT_ID].nunique()} agents")
    fig.tight_layout()
    return fig
