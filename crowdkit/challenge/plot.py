"""Figures of the challenge: the general and energetic profiles per controller (D4.3 Figures
35-36, of which D4.3 gives the captions).

The general profile has the four outcome rates (bars with Wilson 95 % intervals) and the
efficiency and safety metrics, the energetic profile the robot's smoothness and energy and the
crowd's disturbance; metric bars are means with 95 % intervals of the mean (± 1.96 s/√n).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from crowdkit.challenge.metrics import (
    ENERGETIC_PROFILE,
    GENERAL_PROFILE,
    OUTCOMES,
    finite_values,
    wilson_interval,
)
from crowdkit.errors import InputError

LABELS = {
    "success": "success rate", "collision": "collision rate",
    "obstacle_collision": "obstacle collision rate", "timeout": "timeout rate",
    "time_ratio": "time / ideal time", "path_ratio": "path / reference",
    "collisions": "collisions per episode", "contact_time_s": "contact time (s)",
    "min_distance_m": "min clearance to people (m)", "discomfort_freq": "steps < 0.2 m (share)",
    "min_ttc_s": "min time to collision (s)", "path_irregularity_rad": "path irregularity (rad)",
    "goal_progress": "goal progress (1 − d_end/d_start)", "time_intimate_s": "time < 0.45 m (s)",
    "time_personal_s": "time < 1.2 m (s)", "jerk_ms": "mean squared jerk (m²/s⁶)",
    "accel_ms": "mean squared accel. (m²/s⁴)", "speed_sq_integral_m2ps": "∫‖v‖² dt (m²/s)",
    "crowd_speed_loss_mps": "crowd speed loss (m/s)", "crowd_extra_path_m": "crowd extra path (m)",
    "crowd_energy_loss_j": "crowd kinetic energy loss (J)",
}


def _plot_profile(metrics: pd.DataFrame, columns, *, by: str, title: str):
    from matplotlib.figure import Figure

    missing = [c for c in (by, *columns) if c not in metrics.columns]
    if missing:
        raise InputError(f"metrics table lacks columns {missing}")
    groups = list(dict.fromkeys(metrics[by]))
    if not groups:
        raise InputError("metrics table is empty")
    ncols = 4
    nrows = int(np.ceil(len(columns) / ncols))
    fig = Figure(figsize=(3.2 * ncols, 2.6 * nrows), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    colours = [f"C{i}" for i in range(len(groups))]
    fin = finite_values(metrics, columns)
    for ax, col in zip(axes, columns):
        g = fin.groupby(by, sort=False)[col]
        mean = g.mean().reindex(groups).to_numpy(float)
        if col in OUTCOMES:  # a rate: Wilson interval, inside [0, 1]
            lo, hi = wilson_interval(g.sum().reindex(groups), g.count().reindex(groups))
            err = np.clip(np.vstack([mean - lo, hi - mean]), 0.0, None)  # rounding at 0 and 1
            ax.set_ylim(0, 1.05)
        else:
            half = 1.96 * (g.std() / np.sqrt(g.count())).reindex(groups).fillna(0.0).to_numpy()
            err = np.vstack([half, half])
        ax.bar(range(len(groups)), np.nan_to_num(mean), yerr=np.nan_to_num(err), color=colours,
               capsize=3)
        ax.set_xticks(range(len(groups)), groups)
        ax.set_title(LABELS.get(col, col), fontsize=9)
    for ax in axes[len(columns):]:
        ax.set_visible(False)
    fig.suptitle(f"{title} ({len(metrics)} episodes; rates: Wilson 95 %, others: 95 % of the mean)")
    return fig


def plot_general_profile(metrics: pd.DataFrame, *, by: str = "controller"):
    """Figure 35-like: outcomes, efficiency and safety per controller → matplotlib Figure (Agg)."""
    return _plot_profile(metrics, GENERAL_PROFILE, by=by, title="General profiles")


def plot_energetic_profile(metrics: pd.DataFrame, *, by: str = "controller"):
    """Figure 36-like: robot smoothness/energy and crowd disturbance per controller → Figure."""
    return _plot_profile(metrics, ENERGETIC_PROFILE, by=by, title="Energetic profiles")


_RANK = {"success": 0, "timeout": 1, "obstacle_collision": 2, "collision": 3}


def best_and_worst(metrics: pd.DataFrame, n: int, *, by: str = "controller") -> pd.DataFrame:
    """The episodes to animate: per ``by``, its ⌈n/2⌉ best and ⌊n/2⌋ worst (ranked by outcome,
    success < timeout < obstacle collision < collision, then by time to goal or, for failures,
    the smallest clearance, larger first), as rows (episode, ``by``,
    ``rank``: "best k"/"worst k")."""
    if n < 1:
        raise InputError(f"animate must be ≥ 1 episodes, got {n!r}", argument="animate")
    rows = []
    for name, g in metrics.groupby(by, sort=False):
        key = pd.DataFrame({"o": g["outcome"].map(_RANK),
                            "t": g["time_to_goal_s"].fillna(np.inf),
                            "d": -g["min_distance_m"].astype(float), "e": g["episode"]})
        order = g.loc[key.sort_values(["o", "t", "d", "e"], kind="stable").index,
                      "episode"].tolist()
        n_best = min(len(order), -(-n // 2))
        n_worst = min(len(order) - n_best, n // 2)
        picks = [(e, f"best {k + 1}") for k, e in enumerate(order[:n_best])]
        picks += [(e, f"worst {k + 1}") for k, e in enumerate(order[::-1][:n_worst])]
        rows += [{"episode": e, by: name, "rank": r} for e, r in picks]
    return pd.DataFrame(rows, columns=["episode", by, "rank"])


def animate_episode(traj: pd.DataFrame, path, *, robot_radius_m: float, person_radius_m: float,
                    segments=None, goal=None, title: str = "", max_frames: int = 120) -> None:
    """An episode (canonical table, robot rows ``is_robot``) as a GIF at ``path``
    (matplotlib.animation, Pillow): people as circles of their body, the robot filled, its path
    so far, the goal, walls and pillars (``segments`` (k, 4)); at most ``max_frames`` frames,
    in real time."""
    from matplotlib import animation
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle

    from crowdkit import schema as S

    dt = float(traj.attrs.get(S.META_DT, 0.1))
    frames = np.sort(traj[S.FRAME].unique())
    step = max(1, int(np.ceil(len(frames) / max_frames)))
    shown = frames[::step]
    robot = traj[traj[S.IS_ROBOT]].set_index(S.FRAME)
    people = {f: g for f, g in traj[~traj[S.IS_ROBOT]].groupby(S.FRAME)}
    xy = traj[[S.X, S.Y]].to_numpy()
    lo, hi = xy.min(axis=0) - 1.0, xy.max(axis=0) + 1.0
    fig = Figure(figsize=(6, 6 * min(2.0, (hi[1] - lo[1]) / max(hi[0] - lo[0], 1e-9))))
    ax = fig.add_subplot()
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if segments is not None and len(segments):
        ax.add_collection(LineCollection(np.asarray(segments).reshape(-1, 2, 2), colors="k"))
    if goal is not None:
        ax.plot(*goal, marker="*", color="tab:red", markersize=14, linestyle="none")
    trail, = ax.plot([], [], color="tab:orange", lw=1)
    dots = []
    text = ax.set_title(title)

    def draw(f):
        for c in dots:
            c.remove()
        dots.clear()
        g = people.get(f)
        if g is not None:
            for x, y in g[[S.X, S.Y]].to_numpy():
                dots.append(ax.add_patch(Circle((x, y), person_radius_m, fill=False,
                                                color="tab:blue")))
        r = robot.loc[f]
        dots.append(ax.add_patch(Circle((r[S.X], r[S.Y]), robot_radius_m, color="tab:orange")))
        past = robot.loc[:f]
        trail.set_data(past[S.X], past[S.Y])
        text.set_text(f"{title}  t = {f * dt:.1f} s")
        return dots + [trail, text]

    anim = animation.FuncAnimation(fig, draw, frames=shown, interval=1000 * dt * step, blit=False)
    anim.save(str(path), writer=animation.PillowWriter(fps=max(1, round(1 / (dt * step)))))
