"""Navigation metrics of one episode, and the outcome rates and profiles per controller (D4.3 §3.5).

:func:`episode_metrics` reads one episode's canonical table (robot rows: ``is_robot``; Δt =
``dt_s`` per frame) and returns one row: the outcome (exactly one of success, collision,
obstacle_collision, timeout, as CrowdNav and SocNavBench count it), efficiency (success only,
NaN otherwise), safety and comfort, smoothness and energy, CrowdNav's discounted reward and
danger counts, and the crowd's disturbance against the same episode without the robot. Contacts
come from a swept check: the smallest body-to-body clearance (centre distance − both radii, m)
over each step of linear motion x ← x + vΔt. Units are SI and in the names (``_s``, ``_m``,
``_mps``, ``_j``).

:func:`outcome_table` gives the rates per controller with Wilson 95 % score intervals and
CrowdNav's pooled danger frequency; :func:`profile_table` the general and energetic profiles'
means (plotted by :mod:`crowdkit.challenge.plot`).

Every metric's definition and owner (CrowdNav, SocNavBench, ours): docs/challenge.md, "Metrics".
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import pandas as pd
from numba import njit

from crowdkit import schema as S
from crowdkit.errors import InputError
from crowdkit.geometry import first_touch, seg_dist, swept_distance, time_to_collision

INTIMATE_M = 0.45
PERSONAL_M = 1.2
PERSON_MASS_KG = 80.0
DISCOMFORT_M = 0.2
COOLDOWN_S = 1.0
WALL_TOUCH_M = 1e-6
OUTCOMES = ("success", "collision", "obstacle_collision", "timeout")

GENERAL_PROFILE = OUTCOMES + ("time_ratio", "path_ratio", "min_distance_m", "discomfort_freq",
                              "min_ttc_s", "path_irregularity_rad", "goal_progress",
                              "time_personal_s")
ENERGETIC_PROFILE = ("jerk_ms", "accel_ms", "speed_sq_integral_m2ps", "crowd_speed_loss_mps",
                     "crowd_extra_path_m", "crowd_energy_loss_j")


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


def _xy(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Two columns as an (n, 2) array, column-major as ``df[[x, y]].to_numpy()`` gives it:
    numpy's reductions sum in memory order, so the layout is part of the result's last bits."""
    return np.stack([x, y]).T


def _wrap(d: np.ndarray, torus) -> np.ndarray:
    if torus is None:
        return d
    size = np.asarray(torus, dtype=np.float64)
    return d - size * np.round(d / size)


@njit(cache=True)
def _wrap1(d, size):
    """A coordinate difference's nearest image on a torus side ``size`` (0: no torus), as
    :func:`_wrap` computes it."""
    return d - size * np.rint(d / size) if size > 0.0 else d


@njit(cache=True)
def step_contact(p0, dp, q0, q1, radius, size) -> bool:
    """Does the robot (from p0 (2,), displacement dp) touch a person during one step: the
    swept clearance (:func:`swept_distance` of the relative motion, minus the summed radii
    ``radius`` (n,)) < 0 for some person moving from q0 (n, 2) to q1 (n, 2)? ``size``: the
    torus (width, height) in m for nearest images, or (0, 0)."""
    for j in range(q0.shape[0]):
        ax = _wrap1(q0[j, 0] - p0[0], size[0])
        ay = _wrap1(q0[j, 1] - p0[1], size[1])
        bx = _wrap1(q1[j, 0] - q0[j, 0], size[0]) - dp[0]
        by = _wrap1(q1[j, 1] - q0[j, 1], size[1]) - dp[1]
        bb = bx * bx + by * by
        s = 0.0
        if bb > 0.0:
            s = min(max(-(ax * bx + ay * by) / max(bb, 1e-300), 0.0), 1.0)
        if math.hypot(ax + s * bx, ay + s * by) - radius[j] < 0.0:
            return True
    return False


def _onsets_with_cooldown(steps: np.ndarray, cooldown: int) -> np.ndarray:
    """Counted contacts among the contact steps (sorted, unique): a step starts a contact when
    the step before it had none, and counts when ≥ ``cooldown`` steps after the last counted one."""
    steps = np.asarray(steps, dtype=np.int64)
    starts = steps[np.r_[True, np.diff(steps) > 1]] if len(steps) else steps
    out, last = [], None
    for j in starts:
        if last is None or j - last >= cooldown:
            out.append(j)
            last = j
    return np.asarray(out, dtype=np.int64)


def episode_metrics(traj: pd.DataFrame, *, goal, reference_length_m: float, robot_radius_m: float,
                    max_speed_mps: float, goal_tolerance_m: float,
                    person_radius_m: float | Mapping[int, float] = 0.24, segments=None,
                    torus: tuple[float, float] | None = None,
                    baseline: pd.DataFrame | None = None,
                    time_limit_s: float | None = None, time_convention: str = "exact") -> dict:
    """The metrics of the module docstring for one episode table (``is_robot`` marks the robot).

    ``baseline``: the crowd of the same episode without the robot (canonical table), for the
    disturbance metrics (NaN without it). ``torus``: (width, height) for nearest-image distances.
    ``time_limit_s`` is only recorded. ``time_convention`` "steps" counts the time to goal in whole
    steps, up to the end of the step that enters the goal disk (CrowdNav's); "exact" interpolates.
    """
    if S.IS_ROBOT not in traj.columns:
        raise InputError("episode table lacks the boolean column 'is_robot'")
    dt = float(traj.attrs.get(S.META_DT, np.nan))
    if not (np.isfinite(dt) and dt > 0):
        raise InputError("episode table needs attrs['dt_s'] > 0")
    if not reference_length_m > 0:
        raise InputError(f"reference_length_m must be > 0, got {reference_length_m}")
    is_r = traj[S.IS_ROBOT].to_numpy(bool)
    col = {c: traj[c].to_numpy(np.int64 if c in (S.FRAME, S.AGENT_ID) else np.float64)
           for c in (S.FRAME, S.AGENT_ID, S.X, S.Y, S.VX, S.VY)}
    ri = np.flatnonzero(is_r)
    ri = ri[np.argsort(col[S.FRAME][ri], kind="stable")]
    if len(np.unique(col[S.AGENT_ID][ri])) != 1:
        raise InputError("episode table must hold exactly one robot")
    rf = col[S.FRAME][ri]
    if np.any(np.diff(rf) != 1):
        raise InputError("the robot's frames must be consecutive")
    rxy = _xy(col[S.X][ri], col[S.Y][ri])
    rv = _xy(col[S.VX][ri], col[S.VY][ri])
    g = np.asarray(goal, dtype=np.float64)
    k_goal, s_goal = _goal_crossing(rxy, g, goal_tolerance_m)
    nf = len(rxy)

    # people: one row per (person, step) present at both of its frames, swept clearances
    pi = np.flatnonzero(~is_r)
    pi = pi[np.lexsort((col[S.FRAME][pi], col[S.AGENT_ID][pi]))]  # by person, then frame
    pi = pi[(col[S.FRAME][pi] >= rf[0]) & (col[S.FRAME][pi] < rf[0] + nf)]
    people = {c: v[pi] for c, v in col.items()}
    pf, pa = people[S.FRAME] - rf[0], people[S.AGENT_ID]
    pxy = np.stack([people[S.X], people[S.Y]], axis=1)
    pv = np.stack([people[S.VX], people[S.VY]], axis=1)
    if isinstance(person_radius_m, Mapping):
        ids = np.fromiter(person_radius_m.keys(), np.int64, len(person_radius_m))
        radii = np.fromiter(person_radius_m.values(), np.float64, len(person_radius_m))
        o = np.argsort(ids)
        k = np.minimum(np.searchsorted(ids[o], pa), max(len(ids) - 1, 0))
        if len(pa) and (len(ids) == 0 or np.any(ids[o][k] != pa)):
            raise InputError("person_radius_m lacks some agent ids of the table")
        pr = radii[o][k]
    else:
        pr = np.full(len(pa), float(person_radius_m))
    R = pr + robot_radius_m
    rel = _wrap(pxy - rxy[pf], torus)
    static = np.hypot(rel[:, 0], rel[:, 1]) - R  # clearance at each frame
    nxt = np.flatnonzero((pa[1:] == pa[:-1]) & (pf[1:] == pf[:-1] + 1))  # row i → row i + 1
    step = pf[nxt + 1]  # the step j moves frame j − 1 → j
    a = rel[nxt]
    b = _wrap(np.diff(pxy, axis=0)[nxt], torus) - np.diff(rxy, axis=0)[step - 1]
    swept, _ = swept_distance(a, b)
    swept = swept - R[nxt]
    s_touch = first_touch(a, b, R[nxt])
    contact = swept < 0
    # frame 0: someone already touching counts as a contact in step 0
    c_steps = np.unique(np.r_[step[contact], np.zeros(int((static[pf == 0] < 0).any()), np.int64)])
    segs = np.zeros((0, 4)) if segments is None else np.asarray(segments, np.float64).reshape(-1, 4)
    if len(segs):
        wall_on = seg_dist(rxy, segs).min(axis=1) - robot_radius_m <= WALL_TOUCH_M
        w_steps = np.flatnonzero(wall_on)
    else:
        wall_on = np.zeros(nf, dtype=bool)
        w_steps = np.zeros(0, np.int64)
    end = k_goal if k_goal is not None else nf - 1
    first_c = int(c_steps[0]) if len(c_steps) else None
    first_w = int(w_steps[0]) if len(w_steps) else None
    if first_c is not None and first_c <= end and (first_w is None or first_c <= first_w):
        outcome = "collision"
    elif first_w is not None and first_w <= end:
        outcome = "obstacle_collision"
    elif k_goal is not None:
        outcome = "success"
    else:
        outcome = "timeout"
    out: dict = {"outcome": outcome}
    for o in OUTCOMES:
        out[o] = float(outcome == o)
    seg = np.hypot(*np.diff(rxy, axis=0).T)
    if outcome == "success":
        length = float(seg[:k_goal - 1].sum() + s_goal * seg[k_goal - 1]) if k_goal > 0 else 0.0
        if time_convention == "steps":
            ttg = float(k_goal * dt)
        else:
            ttg = float((k_goal - 1 + s_goal) * dt) if k_goal > 0 else 0.0
        out.update(time_to_goal_s=ttg, path_length_m=length,
                   time_ratio=ttg / (reference_length_m / max_speed_mps),
                   path_ratio=length / reference_length_m)
    else:
        out.update(time_to_goal_s=np.nan, path_length_m=float(seg[:end].sum()),
                   time_ratio=np.nan, path_ratio=np.nan)  # the keys in the order above
    out["duration_s"] = float(end * dt)
    out["time_limit_s"] = np.nan if time_limit_s is None else float(time_limit_s)
    d_goal = np.hypot(*(rxy - g).T)
    ratio = float(d_goal[end] / d_goal[0]) if d_goal[0] > 0 else 0.0
    out["goal_traversal_ratio"] = ratio  # SocNavBench's
    out["goal_progress"] = 1.0 - ratio
    mv = seg[:end] > 1e-6
    if mv.any():
        dirs = np.diff(rxy[:end + 1], axis=0)[mv]
        to_g = (g - rxy[:end])[mv]
        ang = np.arctan2(dirs[:, 1], dirs[:, 0]) - np.arctan2(to_g[:, 1], to_g[:, 0])
        out["path_irregularity_rad"] = float(np.abs((ang + np.pi) % (2 * np.pi) - np.pi).mean())
    else:
        out["path_irregularity_rad"] = np.nan

    # safety, over steps 1..end (and frame 0)
    cooldown = max(1, int(round(COOLDOWN_S / dt)))
    on = _onsets_with_cooldown(c_steps[c_steps <= end], cooldown)
    out["collisions"] = float(len(on))
    out["contact_time_s"] = float(np.count_nonzero(c_steps <= end) * dt)
    per_step = np.full(end + 1, np.inf)
    in_ep = step <= end
    np.minimum.at(per_step, step[in_ep], swept[in_ep])
    f0 = pf == 0
    if f0.any():
        per_step[0] = min(per_step[0], static[f0].min())
    out["min_distance_m"] = float(per_step.min()) if len(pa) else np.inf
    out["discomfort_freq"] = (float(np.count_nonzero(per_step[1:] < DISCOMFORT_M) / end)
                              if end else 0.0)
    per_frame = np.full(end + 1, np.inf)
    fr = pf <= end
    np.minimum.at(per_frame, pf[fr], static[fr])
    out["time_intimate_s"] = float(np.count_nonzero(per_frame < INTIMATE_M) * dt)
    out["time_personal_s"] = float(np.count_nonzero(per_frame < PERSONAL_M) * dt)
    if fr.any():
        ttc = time_to_collision(-rel[fr], rv[pf[fr]] - pv[fr], R[fr])
        out["min_ttc_s"] = float(ttc.min())
    else:
        out["min_ttc_s"] = np.inf
    out["first_contact_by_robot"] = np.nan
    if first_c is not None and first_c <= end and first_c > 0:
        cand = np.flatnonzero(contact & (step == first_c))
        i = cand[np.argmin(s_touch[cand])]
        n_hat = a[i] / max(np.hypot(*a[i]), 1e-12)  # robot → person at the step's start
        v_robot = (rxy[first_c] - rxy[first_c - 1]) / dt
        v_person = _wrap(pxy[nxt[i] + 1] - pxy[nxt[i]], torus) / dt
        out["first_contact_by_robot"] = float(v_robot @ n_hat >= -(v_person @ n_hat))
    w = wall_on[:end + 1]
    out["obstacle_collisions"] = float(len(_onsets_with_cooldown(np.flatnonzero(w), cooldown)))
    out["obstacle_contact_time_s"] = float(np.count_nonzero(w) * dt)

    # smoothness from the robot's positions
    p = rxy[:end + 1]
    v = np.diff(p, axis=0) / dt
    acc = np.diff(p, n=2, axis=0) / dt ** 2
    j = np.diff(p, n=3, axis=0) / dt ** 3
    out["jerk_ms"] = float(np.mean(np.einsum("ij,ij->i", j, j))) if len(j) else np.nan
    out["accel_ms"] = float(np.mean(np.einsum("ij,ij->i", acc, acc))) if len(acc) else np.nan
    out["motion_energy"] = float(np.einsum("ij,ij->", v, v))  # SocNavBench's, no Δt
    out["speed_sq_integral_m2ps"] = float(np.einsum("ij,ij->", v, v) * dt)
    out.update(_crowdnav_reward(per_step, outcome, end, first_c, first_w, k_goal, dt,
                                max_speed_mps))
    out.update(dict(_NO_DISTURBANCE) if baseline is None else _disturbance(
        _keyed_speeds(people, rf[:end + 1]), _keyed_speeds(baseline, rf[:end + 1]), dt))
    return out


GAMMA = 0.9  # CrowdNav's discount
SUCCESS_REWARD, COLLISION_PENALTY, DISCOMFORT_FACTOR = 1.0, -0.25, 0.5


def _crowdnav_reward(per_step, outcome, end, first_c, first_w, k_goal, dt, v_pref) -> dict:
    """CrowdNav's discounted reward and danger counts (module docstring) from the steps' swept
    clearances ``per_step`` (index = step, 0 = the initial frame)."""
    last = {"success": k_goal, "collision": first_c,
            "obstacle_collision": first_w}.get(outcome, end)
    last = max(int(last), 0)
    d = per_step[1:last + 1]
    r = np.where(d < DISCOMFORT_M, (d - DISCOMFORT_M) * DISCOMFORT_FACTOR * dt, 0.0)
    danger = d[:-1] < DISCOMFORT_M  # the last step reports its outcome instead
    if last:
        r[-1] = {"success": SUCCESS_REWARD, "timeout": r[-1]}.get(outcome, COLLISION_PENALTY)
    disc = GAMMA ** (np.arange(last) * dt * v_pref)
    return {"discounted_reward": float(disc @ r), "danger_steps": float(danger.sum()),
            "n_steps": float(last),
            "danger_separation_m": float(d[:-1][danger].mean()) if danger.any() else np.nan}


def crowd_disturbance(crowd: pd.DataFrame, *, baseline: pd.DataFrame | None, frames, dt_s: float
                      ) -> dict[str, float]:
    """Speed loss, extra path and kinetic-energy loss of the people against ``baseline``."""
    if baseline is None:
        return dict(_NO_DISTURBANCE)
    return _disturbance(_keyed_speeds(crowd, frames), _keyed_speeds(baseline, frames), dt_s)


_NO_DISTURBANCE = dict(crowd_speed_loss_mps=np.nan, crowd_extra_path_m=np.nan,
                       crowd_energy_loss_j=np.nan)


def _keyed_speeds(col, frames) -> tuple[np.ndarray, np.ndarray]:
    """(key = agent·2³² + frame, speed) of the rows of ``col`` (a table, or its columns) in
    ``frames`` with a finite speed, by key."""
    f = np.asarray(col[S.FRAME], np.int64)
    a = np.asarray(col[S.AGENT_ID], np.int64)
    v = np.hypot(np.asarray(col[S.VX], np.float64), np.asarray(col[S.VY], np.float64))
    keep = np.isin(f, np.asarray(frames, dtype=np.int64)) & np.isfinite(v)
    key = (a[keep] << 32) + f[keep]
    if np.any(np.diff(key) < 0):
        o = np.argsort(key, kind="stable")
        return key[o], v[keep][o]
    return key, v[keep]


def _disturbance(with_robot, without, dt_s: float) -> dict[str, float]:
    """:func:`crowd_disturbance` of the (key, speed) rows of both runs (:func:`_keyed_speeds`),
    over the keys present in both."""
    (ka, sa), (kb, sb) = with_robot, without
    at = np.minimum(np.searchsorted(kb, ka), max(len(kb) - 1, 0))
    both = np.flatnonzero(kb[at] == ka) if len(kb) else np.zeros(0, np.int64)
    if len(both) == 0:
        return dict(_NO_DISTURBANCE)
    agent, s, s0 = ka[both] >> 32, sa[both], sb[at[both]]
    ids, inv = np.unique(agent, return_inverse=True)
    cnt = np.bincount(inv).astype(np.float64)

    def total(x):
        return np.bincount(inv, weights=x, minlength=len(ids))

    return dict(
        crowd_speed_loss_mps=float(((total(s0) - total(s)) / cnt).mean()),
        crowd_extra_path_m=float(((total(s) - total(s0)) * dt_s).mean()),
        crowd_energy_loss_j=float((0.5 * PERSON_MASS_KG * (total(s0 ** 2) - total(s ** 2))
                                   / cnt).mean()),
    )


def wilson_interval(k, n, z: float = 1.959964) -> tuple[np.ndarray, np.ndarray]:
    """Wilson score 95 % interval of a rate k/n (arrays broadcast); inside [0, 1]."""
    k = np.asarray(k, dtype=np.float64)
    n = np.asarray(n, dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        p = k / n
        den = 1 + z * z / n
        c = (p + z * z / (2 * n)) / den
        h = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return np.clip(c - h, 0.0, 1.0), np.clip(c + h, 0.0, 1.0)


def outcome_table(metrics: pd.DataFrame, *, by: str = "controller") -> pd.DataFrame:
    """Per ``by``: episodes n, each outcome's rate with its Wilson 95 % interval (``<o>_lo``,
    ``<o>_hi``), the mean time to goal over successes (s) and CrowdNav's figures: the mean
    discounted reward, the danger frequency and the average minimum separation in danger (m)."""
    missing = [c for c in (by, *OUTCOMES, "time_to_goal_s") if c not in metrics.columns]
    if missing:
        raise InputError(f"metrics table lacks columns {missing}")
    g = metrics.groupby(by, sort=False)
    n = g.size()
    out = pd.DataFrame({"n": n})
    for o in OUTCOMES:
        k = g[o].sum()
        lo, hi = wilson_interval(k, n)
        out[o] = k / n
        out[f"{o}_lo"], out[f"{o}_hi"] = lo, hi
    out["time_to_goal_s"] = g["time_to_goal_s"].mean()
    if {"danger_steps", "n_steps", "danger_separation_m", "discounted_reward"} <= set(metrics):
        sep = (metrics["danger_separation_m"].fillna(0.0) * metrics["danger_steps"]).groupby(
            metrics[by], sort=False).sum()
        out["discounted_reward"] = g["discounted_reward"].mean()
        out["danger_frequency"] = g["danger_steps"].sum() / g["n_steps"].sum()
        out["danger_min_separation_m"] = sep / g["danger_steps"].sum()
    return out


def finite_values(metrics: pd.DataFrame, columns) -> pd.DataFrame:
    return metrics.assign(**{c: metrics[c].where(np.isfinite(metrics[c].astype(float)))
                             for c in columns})


def profile_table(metrics: pd.DataFrame, *, by: str = "controller",
                  columns=GENERAL_PROFILE + ENERGETIC_PROFILE) -> pd.DataFrame:
    """Mean, std and count per ``by`` of the profile metrics (NaNs, e.g. failures, and infinite
    values, e.g. no time to collision, skipped)."""
    missing = [c for c in (by, *columns) if c not in metrics.columns]
    if missing:
        raise InputError(f"metrics table lacks columns {missing}")
    return finite_values(metrics, columns).groupby(by, sort=False)[list(columns)].agg(
        ["mean", "std", "count"])
