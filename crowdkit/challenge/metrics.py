"""Navigation metrics of one episode, and the "general" / "energetic" profiles per controller.

Every metric is read from the episode's canonical table (robot rows: ``is_robot``), over the
frames from 0 to the first frame inside the goal disk (all frames on failure); each frame counts
Δt = ``dt_s``.

Robot efficiency
    ``success`` (1 when within the goal tolerance before the time limit), ``time_to_goal_s`` and
    ``path_length_m`` up to the exact crossing of the goal circle (linear interpolation inside the
    last step), ``time_ratio`` = time_to_goal / (L_ref / v_max) and ``path_ratio`` =
    path_length / L_ref with L_ref the reference path to the goal disk (straight line or corridor
    centre line, minus the tolerance); NaN on failure. (In the corridor, switching waypoints
    0.6 m early cuts corners, so a path ratio slightly below 1 is possible there.)
Safety and comfort (clearance = centre distance − both radii, i.e. body to body)
    ``collisions``: contact onsets with people (clearance < 0; a person already touching at the
    first frame counts once); ``contact_time_s``: time with at least one person touching;
    ``min_distance_m``: the smallest clearance to a person; ``time_intimate_s`` /
    ``time_personal_s``: time with some person at a clearance < 0.45 m / < 1.2 m (cumulative:
    intimate is inside personal; Hall's distances as in HuNavSim/SEAN);
    ``obstacle_collisions`` / ``obstacle_contact_time_s``: the same against walls and pillars.
Smoothness and energy (finite differences of the robot's positions)
    ``jerk_ms`` = mean ‖d³x/dt³‖² (m²/s⁶), ``accel_ms`` = mean ‖d²x/dt²‖² (m²/s⁴),
    ``motion_energy`` = Σ ‖v‖² Δt (m²/s, SocNavBench's motion energy).
The crowd's disturbance, against the **same episode without the robot** (same seed; the
counterfactual isolates the robot's effect, whereas a deficit against the preferred speed would
also count the crowd's own congestion)
    ``crowd_speed_loss_mps``: mean over people of (mean speed without − with the robot);
    ``crowd_extra_path_m``: mean over people of the extra distance walked (Σ ‖v‖Δt, exact for the
    simulator's x ← x + vΔt and immune to the torus wrap); ``crowd_energy_loss_j``: mean over
    people of ½ m (⟨‖v‖²⟩ without − with), m = 80 kg. All over the (frame, person) pairs present
    in both runs. Zero when the crowd does not react to the robot.

Profiles (D4.3 Figures 35-36 show only their captions in our text; the ICRA paper's figures could
not be read, see umans.md §4): ``GENERAL_PROFILE`` gathers success, efficiency and safety,
``ENERGETIC_PROFILE`` the robot's smoothness and energy and the crowd's disturbance. Each figure
has one panel per metric with one bar (mean ± standard deviation over episodes) per controller.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from crowdkit import schema as S
from crowdkit.errors import InputError

INTIMATE_M = 0.45
PERSONAL_M = 1.2
PERSON_MASS_KG = 80.0

GENERAL_PROFILE = ("success", "time_ratio", "path_ratio", "collisions", "contact_time_s",
                   "min_distance_m", "time_intimate_s", "time_personal_s")
ENERGETIC_PROFILE = ("jerk_ms", "accel_ms", "motion_energy", "crowd_speed_loss_mps",
                     "crowd_extra_path_m", "crowd_energy_loss_j")
LABELS = {
    "success": "success rate", "time_ratio": "time / ideal time", "path_ratio": "path / reference",
    "collisions": "collisions per episode", "contact_time_s": "contact time (s)",
    "min_distance_m": "min clearance to people (m)", "time_intimate_s": "time < 0.45 m (s)",
    "time_personal_s": "time < 1.2 m (s)", "jerk_ms": "mean squared jerk (m²/s⁶)",
    "accel_ms": "mean squared accel. (m²/s⁴)", "motion_energy": "∫‖v‖² dt (m²/s)",
    "crowd_speed_loss_mps": "crowd speed loss (m/s)", "crowd_extra_path_m": "crowd extra path (m)",
    "crowd_energy_loss_j": "crowd kinetic energy loss (J)",
}


def _goal_crossing(xy: np.ndarray, goal: np.ndarray, tol: float) -> tuple[int | None, float]:
    """First index k with ‖x_k − g‖ ≤ tol, and s ∈ [0, 1] where segment k−1 → k enters the disk."""
    d = np.hypot(*(xy - goal).T)
    inside = np.flatnonzero(d <= tol)
    if inside.size == 0:
        return None, 1.0
    k = int(inside[0])
    if k == 0:
        return 0, 0.0
    a, b = xy[k - 1] - goal, xy[k] - xy[k - 1]
    # ‖a + s b‖ = tol, smallest root in [0, 1]
    qa, qb, qc = b @ b, 2 * a @ b, a @ a - tol * tol
    disc = max(qb * qb - 4 * qa * qc, 0.0)
    s = (-qb - np.sqrt(disc)) / (2 * qa) if qa > 0 else 1.0
    return k, float(np.clip(s, 0.0, 1.0))


def _onsets(frame: np.ndarray, agent: np.ndarray, on: np.ndarray) -> int:
    """Rising edges of ``on`` per agent (rows sorted by agent, frame): the previous row must be
    the same agent at the previous frame and already on, otherwise an "on" row starts a contact."""
    prev_same = np.r_[False, (agent[1:] == agent[:-1]) & (frame[1:] == frame[:-1] + 1)]
    prev_on = np.r_[False, on[:-1]]
    return int(np.count_nonzero(on & ~(prev_same & prev_on)))


def _seg_clearance(xy: np.ndarray, segs: np.ndarray) -> np.ndarray:
    a, b = segs[:, :2], segs[:, 2:]
    ab = b - a
    L2 = np.maximum(np.einsum("kd,kd->k", ab, ab), 1e-12)
    s = np.clip(np.einsum("nkd,kd->nk", xy[:, None] - a, ab) / L2, 0, 1)
    q = a + s[..., None] * ab
    return np.linalg.norm(xy[:, None] - q, axis=-1).min(axis=1)


def _speed(df: pd.DataFrame) -> np.ndarray:
    return np.hypot(df[S.VX].to_numpy(), df[S.VY].to_numpy())


def episode_metrics(traj: pd.DataFrame, *, goal, reference_length_m: float, robot_radius_m: float,
                    max_speed_mps: float, goal_tolerance_m: float,
                    person_radius_m: float | Mapping[int, float] = 0.24, segments=None,
                    torus: tuple[float, float] | None = None,
                    baseline: pd.DataFrame | None = None) -> dict[str, float]:
    """The metrics of the module docstring for one episode table (``is_robot`` marks the robot).

    ``baseline``: the crowd of the same episode without the robot (canonical table), for the
    disturbance metrics (NaN without it). ``torus``: (width, height) for nearest-image distances.
    """
    if S.IS_ROBOT not in traj.columns:
        raise InputError("episode table lacks the boolean column 'is_robot'")
    dt = float(traj.attrs.get(S.META_DT, np.nan))
    if not (np.isfinite(dt) and dt > 0):
        raise InputError("episode table needs attrs['dt_s'] > 0")
    if not reference_length_m > 0:
        raise InputError(f"reference_length_m must be > 0, got {reference_length_m}")
    is_r = traj[S.IS_ROBOT].to_numpy(bool)
    robot = traj[is_r].sort_values(S.FRAME)
    if robot[S.AGENT_ID].nunique() != 1:
        raise InputError("episode table must hold exactly one robot")
    rf = robot[S.FRAME].to_numpy(np.int64)
    if np.any(np.diff(rf) != 1):
        raise InputError("the robot's frames must be consecutive")
    rxy = robot[[S.X, S.Y]].to_numpy(np.float64)
    g = np.asarray(goal, dtype=np.float64)
    k, s = _goal_crossing(rxy, g, goal_tolerance_m)
    seg = np.hypot(*np.diff(rxy, axis=0).T)
    out: dict[str, float] = {}
    if k is None:
        last = len(rxy) - 1
        out.update(success=0.0, time_to_goal_s=np.nan, time_ratio=np.nan, path_ratio=np.nan,
                   path_length_m=float(seg.sum()))
    else:
        last = k
        length = float(seg[:k - 1].sum() + s * seg[k - 1]) if k > 0 else 0.0
        ttg = float((k - 1 + s) * dt) if k > 0 else 0.0
        out.update(success=1.0, time_to_goal_s=ttg, path_length_m=length,
                   time_ratio=ttg / (reference_length_m / max_speed_mps),
                   path_ratio=length / reference_length_m)
    frames = rf[:last + 1]
    out["duration_s"] = float(len(frames) * dt)

    # people: clearances to the robot, frame by frame
    people = traj[~is_r & traj[S.FRAME].isin(frames)].sort_values([S.AGENT_ID, S.FRAME])
    pf = people[S.FRAME].to_numpy(np.int64)
    pa = people[S.AGENT_ID].to_numpy(np.int64)
    rel = people[[S.X, S.Y]].to_numpy(np.float64) - rxy[pf - rf[0]]
    if torus is not None:
        size = np.asarray(torus, dtype=np.float64)
        rel -= size * np.round(rel / size)
    if isinstance(person_radius_m, Mapping):
        pr = pd.Series(pa).map(person_radius_m).to_numpy(np.float64)
        if np.isnan(pr).any():
            raise InputError("person_radius_m lacks some agent ids of the table")
    else:
        pr = np.full(len(pa), float(person_radius_m))
    clear = np.hypot(rel[:, 0], rel[:, 1]) - pr - robot_radius_m
    per_frame = np.full(len(frames), np.inf)
    np.minimum.at(per_frame, pf - rf[0], clear)
    out["collisions"] = float(_onsets(pf, pa, clear < 0))
    out["contact_time_s"] = float(np.count_nonzero(per_frame < 0) * dt)
    out["min_distance_m"] = float(per_frame.min()) if len(pa) else np.inf
    out["time_intimate_s"] = float(np.count_nonzero(per_frame < INTIMATE_M) * dt)
    out["time_personal_s"] = float(np.count_nonzero(per_frame < PERSONAL_M) * dt)
    segs = np.zeros((0, 4)) if segments is None else np.asarray(segments, np.float64).reshape(-1, 4)
    if len(segs):
        oc = _seg_clearance(rxy[:last + 1], segs) - robot_radius_m < 0
        out["obstacle_collisions"] = float(np.count_nonzero(oc & ~np.r_[False, oc[:-1]]))
        out["obstacle_contact_time_s"] = float(np.count_nonzero(oc) * dt)
    else:
        out["obstacle_collisions"] = out["obstacle_contact_time_s"] = 0.0

    # smoothness from the robot's positions
    p = rxy[:last + 1]
    v = np.diff(p, axis=0) / dt
    a = np.diff(p, n=2, axis=0) / dt ** 2
    j = np.diff(p, n=3, axis=0) / dt ** 3
    out["jerk_ms"] = float(np.mean(np.einsum("ij,ij->i", j, j))) if len(j) else np.nan
    out["accel_ms"] = float(np.mean(np.einsum("ij,ij->i", a, a))) if len(a) else np.nan
    out["motion_energy"] = float(np.einsum("ij,ij->", v, v) * dt)
    out.update(crowd_disturbance(traj[~is_r], baseline=baseline, frames=frames, dt_s=dt))
    return out


def crowd_disturbance(crowd: pd.DataFrame, *, baseline: pd.DataFrame | None, frames, dt_s: float
                      ) -> dict[str, float]:
    """Speed loss, extra path and kinetic-energy loss of the people against ``baseline``."""
    nan = dict(crowd_speed_loss_mps=np.nan, crowd_extra_path_m=np.nan, crowd_energy_loss_j=np.nan)
    if baseline is None:
        return nan
    cols = [S.FRAME, S.AGENT_ID, S.VX, S.VY]
    a = crowd.loc[crowd[S.FRAME].isin(frames), cols]
    b = baseline.loc[baseline[S.FRAME].isin(frames), cols]
    m = a.merge(b, on=[S.FRAME, S.AGENT_ID], suffixes=("", "_0"))
    m = m[np.isfinite(m[[S.VX, S.VY, "vx_0", "vy_0"]].to_numpy()).all(axis=1)]
    if len(m) == 0:
        return nan
    m = m.assign(s=np.hypot(m[S.VX], m[S.VY]), s0=np.hypot(m["vx_0"], m["vy_0"]))
    m = m.assign(s2=m["s"] ** 2, s02=m["s0"] ** 2)
    per = m.groupby(S.AGENT_ID)[["s", "s0", "s2", "s02"]].agg(["mean", "sum"])
    return dict(
        crowd_speed_loss_mps=float((per[("s0", "mean")] - per[("s", "mean")]).mean()),
        crowd_extra_path_m=float(((per[("s", "sum")] - per[("s0", "sum")]) * dt_s).mean()),
        crowd_energy_loss_j=float((0.5 * PERSON_MASS_KG
                                   * (per[("s02", "mean")] - per[("s2", "mean")])).mean()),
    )


def profile_table(metrics: pd.DataFrame, *, by: str = "controller",
                  columns=GENERAL_PROFILE + ENERGETIC_PROFILE) -> pd.DataFrame:
    """Mean, std and count per ``by`` of the profile metrics (NaNs, e.g. failures, skipped)."""
    missing = [c for c in (by, *columns) if c not in metrics.columns]
    if missing:
        raise InputError(f"metrics table lacks columns {missing}")
    return metrics.groupby(by, sort=False)[list(columns)].agg(["mean", "std", "count"])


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
    for ax, col in zip(axes, columns):
        g = metrics.groupby(by, sort=False)[col]
        mean, std = g.mean().reindex(groups), g.std().reindex(groups).fillna(0.0)
        ax.bar(range(len(groups)), mean.to_numpy(), yerr=std.to_numpy(), color=colours, capsize=3)
        ax.set_xticks(range(len(groups)), groups)
        ax.set_title(LABELS.get(col, col), fontsize=9)
    for ax in axes[len(columns):]:
        ax.set_visible(False)
    fig.suptitle(f"{title} ({len(metrics)} episodes)")
    return fig


def plot_general_profile(metrics: pd.DataFrame, *, by: str = "controller"):
    """Figure 35-like: success, efficiency and safety per controller → matplotlib Figure (Agg)."""
    return _plot_profile(metrics, GENERAL_PROFILE, by=by, title="General profiles")


def plot_energetic_profile(metrics: pd.DataFrame, *, by: str = "controller"):
    """Figure 36-like: robot smoothness/energy and crowd disturbance per controller → Figure."""
    return _plot_profile(metrics, ENERGETIC_PROFILE, by=by, title="Energetic profiles")
