"""Social ties delta_ij and their strong/absent classification (D4.3 section 2.2.5).

The social tie from agent i to agent j at time t is the displacement of j in i's frame

    delta(x_i, x_j) = R_i^T (x_j - x_i),      R_i = rotation by theta_i = atan2(v_i),

in polar form rho_ij = ||x_j - x_i|| (m) and phi_ij = wrap(atan2(x_j - x_i) - theta_i) (rad):
phi = 0 is straight ahead of i, +pi/2 on i's left. Ties are directed: (i, j) and (j, i) are both
returned. Classification (D4.3 2.2.5.1, hyper-parameters 2.2.6.2), over the last t_c = 1 s:

    (1) rho_ij < r_max = 5 m at every sample of the window,
    (2) max rho - min rho < eps_l = 0.5 m over the window (the distance "remains fixed"),
    (3) |wrap(theta_i - theta_j)| < eps_theta = 45 deg at the current sample;

strong if (1), (2), (3) hold, absent if (1) holds and (2) or (3) fails, no tie if (1) fails.
:func:`compute_ties` takes a canonical trajectory table and returns one row per classified tie;
a window in which either agent lacks a sample is not classified. Several (dataset, scene)
groups are processed independently. The window length, the reference code's windows and
bearing bound (named options of :class:`TieParams`), undefined headings and gaps:
docs/ties.md.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from crowdkit import schema
from crowdkit.errors import InputError

TIE_CATEGORIES = ("strong", "absent")
TIE_COLUMNS = ("dataset", "scene", "frame", "i", "j", "rho_m", "phi_rad", "dx", "dy", "tie")

# Eligible rows per KD-tree chunk: bounds memory on long, dense recordings.
_CHUNK_ROWS = 200_000


@dataclass(frozen=True)
class TieParams:
    """Hyper-parameters of the tie classification (D4.3 2.2.6.2 defaults, SI units)."""

    r_max_m: float = 5.0
    t_c_s: float = 1.0
    eps_l_m: float = 0.5
    eps_theta_deg: float = 45.0
    bearing_tol_deg: float | None = None
    window: Literal["tc", "fps_half", "fps_quarter"] = "tc"
    min_speed_mps: float = 0.0

    def __post_init__(self) -> None:
        for name in ("r_max_m", "t_c_s", "eps_l_m", "eps_theta_deg"):
            v = getattr(self, name)
            if not (isinstance(v, numbers.Real) and not isinstance(v, bool)
                    and math.isfinite(v) and v > 0):
                raise InputError(f"TieParams.{name} must be a finite number > 0, got {v!r}",
                                 argument=name)
        if self.bearing_tol_deg is not None and not (
                math.isfinite(self.bearing_tol_deg) and self.bearing_tol_deg > 0):
            raise InputError("TieParams.bearing_tol_deg must be None or > 0, got "
                             f"{self.bearing_tol_deg!r}",
                             argument="bearing_tol_deg")
        if self.window not in ("tc", "fps_half", "fps_quarter"):
            raise InputError("TieParams.window must be 'tc', 'fps_half' or 'fps_quarter', got "
                             f"{self.window!r}",
                             argument="window")
        if not (math.isfinite(self.min_speed_mps) and self.min_speed_mps >= 0):
            raise InputError(f"TieParams.min_speed_mps must be >= 0, got {self.min_speed_mps!r}",
                             argument="min_speed_mps")

    @classmethod
    def reference(cls) -> TieParams:
        """The reference code's offline learning rules: fps//2 endpoints and the 22.5 deg bound."""
        return cls(bearing_tol_deg=22.5, window="fps_half")

    def lag_samples(self, rate_hz: float) -> int:
        """Samples between the oldest and the newest sample of the window (W - 1)."""
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise InputError(f"frame rate must be a finite number > 0 Hz, got {rate_hz!r}")
        if self.window == "tc":
            return max(2, math.ceil(self.t_c_s * rate_hz - 1e-9)) - 1
        fps = int(round(rate_hz))  # Python rounds half to even: 2.5 Hz -> 2, as the reference
        prev_t = fps // 2 if self.window == "fps_half" else int(0.25 * fps)
        return max(1, prev_t) - 1


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Wrap angles (rad) to [-pi, pi)."""
    return np.mod(np.asarray(a, dtype=float) + np.pi, 2.0 * np.pi) - np.pi


def _frame_step(traj: pd.DataFrame, frames: np.ndarray) -> float:
    """Frame-number step between consecutive annotated samples (fps * dt_s, else the mode)."""
    fps = traj.attrs.get(schema.META_FPS)
    dt = traj.attrs.get(schema.META_DT)
    if fps is not None and dt is not None and float(fps) * float(dt) > 0:
        return float(fps) * float(dt)
    d = np.diff(np.unique(frames))
    if d.size == 0:
        return 1.0
    vals, cnt = np.unique(d, return_counts=True)
    return float(vals[np.argmax(cnt)])


def _sample_index(frame: np.ndarray, step: float) -> np.ndarray:
    """Sample number of each frame: jumps between distinct frames rounded to whole steps."""
    u = np.unique(frame)
    inc = np.maximum(1, np.rint(np.diff(u) / step)).astype(np.int64)
    su = np.concatenate([[0], np.cumsum(inc)])
    return su[np.searchsorted(u, frame)]


def _empty_ties() -> pd.DataFrame:
    df = pd.DataFrame({
        "dataset": pd.Categorical([]), "scene": pd.Categorical([]),
        "frame": pd.Series([], dtype="int64"), "i": pd.Series([], dtype="int64"),
        "j": pd.Series([], dtype="int64"),
        **{c: pd.Series([], dtype="float64") for c in ("rho_m", "phi_rad", "dx", "dy")},
        "tie": pd.Categorical([], categories=TIE_CATEGORIES),
    })
    return df


def compute_ties(traj: pd.DataFrame, *, params: TieParams = TieParams(),
                 frames=None, agent_ids=None, rate_hz: float | None = None) -> pd.DataFrame:
    """Directed social ties delta_ij of a canonical trajectory table, classified strong/absent.

    traj: canonical table (crowdkit.schema); its rate is ``frame_rate(traj)`` = 1/dt_s unless
    ``rate_hz`` is given. frames: only these frame numbers are returned (history from earlier
    frames is still used). agent_ids: only ties among these agents (their full history is used).
    Returns one row per directed tie with columns dataset, scene, frame, i, j, rho_m,
    phi_rad (bearing of j in i's frame, [-pi, pi)), dx, dy (delta_ij in i's frame, m) and
    tie (category "strong"/"absent"), sorted by (dataset, scene, frame, i, j).
    """
    if not isinstance(traj, pd.DataFrame):
        raise InputError(f"traj must be a pandas DataFrame, got {type(traj).__name__}")
    if not isinstance(params, TieParams):
        raise InputError(f"params must be a TieParams, got {type(params).__name__}")
    schema.validate_trajectories(traj)
    rate = schema.frame_rate(traj) if rate_hz is None else float(rate_hz)
    lag = params.lag_samples(rate)
    if len(traj) == 0:
        return _empty_ties()

    frame_sel = None if frames is None else np.unique(np.asarray(frames, dtype=np.int64).ravel())
    id_sel = None if agent_ids is None else np.unique(np.asarray(agent_ids, dtype=np.int64).ravel())

    out, names = [], []
    for (ds, sc), g in traj.groupby([schema.DATASET, schema.SCENE], sort=True, observed=True):
        if id_sel is not None:
            g = g[np.isin(g[schema.AGENT_ID].to_numpy(), id_sel)]
        if len(g) == 0:
            continue
        res = _ties_one_scene(g, traj=traj, params=params, lag=lag, frame_sel=frame_sel)
        if res is not None:
            out.append(res)
            names.append((str(ds), str(sc)))
    if not out:
        return _empty_ties()
    # dataset/scene as categoricals: one code per row instead of millions of strings.
    ds_cats = sorted({d for d, _ in names})
    sc_cats = sorted({s for _, s in names})
    ds_codes = np.concatenate([np.full(len(r), ds_cats.index(d), np.int32)
                               for r, (d, _) in zip(out, names)])
    sc_codes = np.concatenate([np.full(len(r), sc_cats.index(s), np.int32)
                               for r, (_, s) in zip(out, names)])
    df = pd.concat(out, ignore_index=True)  # groups come sorted, each sorted inside
    df.insert(0, "scene", pd.Categorical.from_codes(sc_codes, categories=sc_cats))
    df.insert(0, "dataset", pd.Categorical.from_codes(ds_codes, categories=ds_cats))
    return df


def _agent_order(g: pd.DataFrame, traj: pd.DataFrame, lag: int):
    """Rows of one scene sorted by (agent, sample): order, agent, sample, frame, and win_ok,
    True where the agent has every sample of the window ending there."""
    frame = g[schema.FRAME].to_numpy(np.int64)
    sample = _sample_index(frame, _frame_step(traj, frame))
    agent = g[schema.AGENT_ID].to_numpy(np.int64)
    order = np.lexsort((sample, agent))
    agent, sample, frame = agent[order], sample[order], frame[order]
    n = len(agent)
    # Complete window: the row lag rows earlier is the same agent exactly lag samples earlier
    # (rows are unique per (agent, sample), so every sample in between is present).
    win_ok = np.zeros(n, dtype=bool)
    if lag < n:
        back = np.arange(lag, n) - lag
        win_ok[lag:] = (agent[back] == agent[lag:]) & (sample[lag:] - sample[back] == lag)
    return order, agent, sample, frame, win_ok


def complete_windows(traj: pd.DataFrame, *, params: TieParams = TieParams(),
                     rate_hz: float | None = None) -> pd.DataFrame:
    """(frame, agent_id) of every row whose tie window is complete: the agent has each sample
    of the last t_c there, so its ties can be classified. A tie from or to an agent without a
    complete window (a track younger than t_c, a person seen again after a gap) is unknown:
    :func:`compute_ties` gives it no row."""
    schema.validate_trajectories(traj)
    rate = schema.frame_rate(traj) if rate_hz is None else float(rate_hz)
    lag = params.lag_samples(rate)
    parts = []
    for _, g in traj.groupby([schema.DATASET, schema.SCENE], sort=True, observed=True):
        _, agent, _, frame, win_ok = _agent_order(g, traj, lag)
        parts.append(pd.DataFrame({schema.FRAME: frame[win_ok], schema.AGENT_ID: agent[win_ok]}))
    if not parts:
        return pd.DataFrame({schema.FRAME: np.zeros(0, np.int64),
                             schema.AGENT_ID: np.zeros(0, np.int64)})
    return pd.concat(parts, ignore_index=True)


def _ties_one_scene(g: pd.DataFrame, *, traj: pd.DataFrame, params: TieParams, lag: int,
                    frame_sel: np.ndarray | None) -> pd.DataFrame | None:
    order, agent, sample, frame, win_ok = _agent_order(g, traj, lag)
    x = g[schema.X].to_numpy(float)[order]
    y = g[schema.Y].to_numpy(float)[order]
    vx = g[schema.VX].to_numpy(float)[order]
    vy = g[schema.VY].to_numpy(float)[order]
    n = len(agent)
    rows = np.arange(n)

    # Heading: last defined heading of the agent within the window (rule in the docstring).
    speed = np.hypot(vx, vy)
    valid = np.isfinite(speed) & (speed > params.min_speed_mps)
    theta_raw = np.arctan2(vy, vx)
    last = np.maximum.accumulate(np.where(valid, rows, -1))
    head_ok = (last >= 0) & (last >= rows - lag) & win_ok
    theta = np.where(head_ok, theta_raw[np.maximum(last, 0)], np.nan)
    # Heading of every row with the same look-back, needed at the oldest sample (bearing bound).
    own_ok = (last >= 0) & (last >= rows - lag) & (agent[np.maximum(last, 0)] == agent)
    theta_any = np.where(own_ok, theta_raw[np.maximum(last, 0)], np.nan)

    elig = head_ok
    if frame_sel is not None:
        elig &= np.isin(frame, frame_sel)
    cand = np.flatnonzero(elig)
    if cand.size == 0:
        return None
    # Chunk candidate rows by sample so that each KD-tree holds whole frames.
    cand = cand[np.argsort(sample[cand], kind="stable")]
    cuts = _chunk_bounds(sample[cand], _CHUNK_ROWS)
    pieces = []
    for lo, hi in cuts:
        c = cand[lo:hi]
        ra, rb = _candidate_pairs(x[c], y[c], sample[c], params.r_max_m)
        if ra.size == 0:
            continue
        piece = _classify(c[ra], c[rb], ra, rb, x=x, y=y, theta=theta, theta_any=theta_any,
                          frame=frame, agent=agent, lag=lag, params=params)
        # c is in (sample, agent) order, so sorting by the position pair (pos_i, pos_j) in c
        # sorts by (frame, i, j): one int64 key instead of a three-key lexsort.
        order = np.argsort(piece.pop("pos_i") * np.int64(c.size) + piece.pop("pos_j"))
        pieces.append({k: v[order] for k, v in piece.items()})
    if not pieces:
        return None
    cols = {k: np.concatenate([p[k] for p in pieces]) for k in pieces[0]}
    codes = cols.pop("tie_code")
    df = pd.DataFrame(cols)
    df["tie"] = pd.Categorical.from_codes(codes, categories=TIE_CATEGORIES)
    return df


def _chunk_bounds(sorted_samples: np.ndarray, max_rows: int) -> list[tuple[int, int]]:
    """[lo, hi) index ranges of at most ~max_rows rows that never split a sample."""
    n = sorted_samples.size
    bounds, lo = [], 0
    while lo < n:
        hi = min(lo + max_rows, n)
        if hi < n:  # extend to the end of the sample at hi - 1
            hi = int(np.searchsorted(sorted_samples, sorted_samples[hi - 1], side="right"))
        bounds.append((lo, hi))
        lo = hi
    return bounds


def _candidate_pairs(x, y, sample, r_max_m):
    """Unordered pairs (a, b), a < b, of rows in the same sample with distance <= r_max."""
    # The sample index as a third coordinate spaced 3 r_max apart: no pair spans two samples.
    pts = np.column_stack([x, y, sample.astype(float) * (3.0 * r_max_m)])
    pairs = cKDTree(pts).query_pairs(r=r_max_m, output_type="ndarray")
    if pairs.size == 0:
        return np.empty(0, np.int64), np.empty(0, np.int64)
    return pairs[:, 0].astype(np.int64), pairs[:, 1].astype(np.int64)


def _classify(a, b, pa, pb, *, x, y, theta, theta_any, frame, agent, lag,
              params: TieParams) -> dict:
    """Window tests for unordered row pairs (a, b) at their newest sample; both directions out.

    pa, pb: positions of a, b in the chunk (carried for sorting only).
    """
    ddx, ddy = x[b] - x[a], y[b] - y[a]
    rho = np.hypot(ddx, ddy)
    if params.window == "tc":
        # Squared distances inside the loop (no sqrt per lag); min/max commute with sqrt.
        r2_max = params.r_max_m ** 2
        d2 = ddx * ddx + ddy * ddy
        near = d2 < r2_max
        d2_min, d2_max = d2.copy(), d2.copy()
        for k in range(1, lag + 1):  # loop over lags, vectorised over all pairs of all frames
            ak, bk = a - k, b - k
            ex = x[bk] - x[ak]
            ey = y[bk] - y[ak]
            dk = ex * ex + ey * ey
            near &= dk < r2_max
            np.minimum(d2_min, dk, out=d2_min)
            np.maximum(d2_max, dk, out=d2_max)
        dist_ok = (np.sqrt(d2_max) - np.sqrt(d2_min)) < params.eps_l_m
    else:
        near = rho < params.r_max_m
        r_old = np.hypot(x[b - lag] - x[a - lag], y[b - lag] - y[a - lag])
        dist_ok = np.abs(rho - r_old) < params.eps_l_m
    orient_ok = np.abs(wrap_angle(theta[a] - theta[b])) < np.deg2rad(params.eps_theta_deg)
    sym_strong = dist_ok & orient_ok

    keep = near
    a, b, pa, pb = a[keep], b[keep], pa[keep], pb[keep]
    ddx, ddy, rho, sym_strong = ddx[keep], ddy[keep], rho[keep], sym_strong[keep]

    # Both directions: i -> j uses R_i^T (x_j - x_i).
    ii = np.concatenate([a, b])
    jj = np.concatenate([b, a])
    gx = np.concatenate([ddx, -ddx])
    gy = np.concatenate([ddy, -ddy])
    th = theta[ii]
    c, s = np.cos(th), np.sin(th)
    dx = c * gx + s * gy
    dy = -s * gx + c * gy
    phi = wrap_angle(np.arctan2(gy, gx) - th)
    strong = np.concatenate([sym_strong, sym_strong])
    if params.bearing_tol_deg is not None:
        io, jo = ii - lag, jj - lag
        th_old = np.where(np.isfinite(theta_any[io]), theta_any[io], th)
        phi_old = np.arctan2(y[jo] - y[io], x[jo] - x[io]) - th_old
        strong &= np.abs(wrap_angle(phi - phi_old)) < np.deg2rad(params.bearing_tol_deg)

    return {
        "frame": frame[ii], "i": agent[ii], "j": agent[jj],
        "rho_m": np.concatenate([rho, rho]), "phi_rad": phi, "dx": dx, "dy": dy,
        "tie_code": np.where(strong, 0, 1).astype(np.int8),
        "pos_i": np.concatenate([pa, pb]), "pos_j": np.concatenate([pb, pa]),
    }
