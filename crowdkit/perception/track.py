"""Multi-target tracker: one constant-acceleration Kalman filter per track (D4.3 2.2.6.1).

State s = (x, y, vx, vy, ax, ay) in m, m/s, m/s^2; measurement z = (x, y) of a detection.
Per step of dt seconds (all tracks at once, as stacked arrays):

- predict: s <- F s, P <- F P F^T + Q, with per axis F = [[1, dt, dt^2/2], [0, 1, dt], [0, 0, 1]]
  and the white-jerk process noise Q = q [[dt^5/20, dt^4/8, dt^3/6], [dt^4/8, dt^3/3, dt^2/2],
  [dt^3/6, dt^2/2, dt]] (q = ``jerk_psd_m2_s5``);
- gating: innovation y = z - H s, S = H P H^T + R (R = sigma_z^2 I, sigma_z =
  ``measurement_sigma_m``); a pair (track, detection) is admissible when y^T S^-1 y <=
  ``gate_chi2`` (chi-square, 2 degrees of freedom; 9.21 is the 99 % gate);
- association: Hungarian assignment (scipy ``linear_sum_assignment``) of the admissible pairs;
- update of the matched tracks: K = P H^T S^-1, s <- s + K y, P <- (I - K H) P;
- association cost: the negative log-likelihood y^T S^-1 y + ln det S, so that an uncertain
  (coasting) track does not take a detection from a well-localised one;
- birth: every unmatched detection farther than ``birth_separation_m`` from every confirmed
  track starts a tentative track at z with zero velocity and acceleration (standard deviations
  ``init_speed_sigma_mps``, ``init_accel_sigma_mps2``); a tentative track is confirmed after n =
  ``birth_hits`` hits and deleted at its first miss;
- death: a confirmed track is deleted after m consecutive misses, m = ceil(death_after_s / dt)
  for the step's dt (a duration, so that one setting serves a 2.5 Hz and a 16 Hz recording);
  until then it coasts on its prediction and is still reported.

:meth:`Tracker.step` returns the confirmed tracks after the step: their own ids, estimated
positions and velocities; :func:`track_sequence` runs a whole sequence into a table, which is
each track's history.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import linear_sum_assignment

from crowdkit.errors import InputError

_NO_MATCH = 1e12


@dataclass(frozen=True)
class TrackerParams:
    """Kalman and track-management parameters (module docstring), SI units."""

    jerk_psd_m2_s5: float = 0.2
    measurement_sigma_m: float = 0.15
    init_speed_sigma_mps: float = 1.5
    init_accel_sigma_mps2: float = 1.0
    gate_chi2: float = 9.21
    birth_hits: int = 3
    death_after_s: float = 1.25
    birth_separation_m: float = 0.4

    def __post_init__(self) -> None:
        for name in ("jerk_psd_m2_s5", "measurement_sigma_m", "init_speed_sigma_mps",
                     "init_accel_sigma_mps2", "gate_chi2", "death_after_s"):
            v = getattr(self, name)
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise InputError(f"{name} must be finite and > 0, got {v!r}", argument=name)
        v = self.birth_separation_m
        if isinstance(v, bool) or not (isinstance(v, (int, float)) and v >= 0):
            raise InputError(f"birth_separation_m must be >= 0 m, got {v!r}",
                             argument="birth_separation_m")
        v = self.birth_hits
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise InputError(f"birth_hits must be an integer >= 1, got {v!r}", argument="birth_hits")

    def death_misses(self, dt: float) -> int:
        """m: consecutive misses after which a confirmed track dies, at a step of dt seconds."""
        return max(1, int(np.ceil(self.death_after_s / dt - 1e-9)))


@dataclass(frozen=True, eq=False)
class TrackFrame:
    """Confirmed tracks after one step: ids (n,), xy (n, 2) m, v (n, 2) m/s, matched (n,) bool
    (updated by a detection this step, else coasting), detection (n,) index or -1."""

    ids: np.ndarray
    xy: np.ndarray
    v: np.ndarray
    matched: np.ndarray
    detection: np.ndarray


def _transition(dt: float) -> tuple[np.ndarray, np.ndarray]:
    """F and the per-unit-q Q of the constant-acceleration model, state order (x, y, vx, vy, ax, ay)."""
    f1 = np.array([[1.0, dt, 0.5 * dt * dt], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    q1 = np.array([[dt ** 5 / 20, dt ** 4 / 8, dt ** 3 / 6],
                   [dt ** 4 / 8, dt ** 3 / 3, dt ** 2 / 2],
                   [dt ** 3 / 6, dt ** 2 / 2, dt]])
    # per-axis blocks -> interleaved state (x, y, vx, vy, ax, ay)
    return np.kron(f1, np.eye(2)), np.kron(q1, np.eye(2))


class Tracker:
    """Tracks detections step by step; state of all tracks in stacked arrays."""

    def __init__(self, params: TrackerParams = TrackerParams()):
        self.params = params
        self.s = np.zeros((0, 6))
        self.P = np.zeros((0, 6, 6))
        self.ids = np.zeros(0, np.int64)
        self.hits = np.zeros(0, np.int64)
        self.misses = np.zeros(0, np.int64)
        self.confirmed = np.zeros(0, bool)
        self._next_id = 0
        p = params
        self._P0 = np.diag([p.measurement_sigma_m ** 2] * 2 + [p.init_speed_sigma_mps ** 2] * 2
                           + [p.init_accel_sigma_mps2 ** 2] * 2)
        self._R = p.measurement_sigma_m ** 2

    def __len__(self) -> int:
        return int(self.ids.size)

    def _predict(self, dt: float) -> None:
        F, Q = _transition(dt)
        self.s = self.s @ F.T
        self.P = F @ self.P @ F.T + self.params.jerk_psd_m2_s5 * Q

    def _innovation(self, z: np.ndarray):
        """Innovations (N, M, 2), inverse innovation covariances (N, 2, 2), squared distances."""
        S = self.P[:, :2, :2] + self._R * np.eye(2)
        det = S[:, 0, 0] * S[:, 1, 1] - S[:, 0, 1] * S[:, 1, 0]
        Si = np.stack([np.stack([S[:, 1, 1], -S[:, 0, 1]], -1),
                       np.stack([-S[:, 1, 0], S[:, 0, 0]], -1)], -2) / det[:, None, None]
        y = z[None, :, :] - self.s[:, None, :2]
        d2 = np.einsum("nmi,nij,nmj->nm", y, Si, y)
        return y, Si, d2, np.log(det)

    def step(self, detections_xy, *, dt: float) -> TrackFrame:
        """Predict by ``dt`` s, associate the detections (m, 2) in m, update, birth and death."""
        z = np.asarray(detections_xy, dtype=float).reshape(-1, 2)
        if not np.isfinite(z).all():
            raise InputError("detections contain NaN or inf", argument="detections_xy")
        if not (np.isfinite(dt) and dt > 0):
            raise InputError(f"dt must be > 0 s, got {dt!r}", argument="dt")
        p = self.params
        n, m = len(self), z.shape[0]
        det_of = np.full(n, -1, np.int64)
        if n:
            self._predict(float(dt))
        if n and m:
            y, Si, d2, logdet = self._innovation(z)
            # negative log-likelihood (up to a constant): an uncertain, coasting track does not
            # take a detection from a well-localised one
            cost = np.where(d2 <= p.gate_chi2, d2 + logdet[:, None], _NO_MATCH)
            rows, cols = linear_sum_assignment(cost)
            ok = cost[rows, cols] < _NO_MATCH
            rows, cols = rows[ok], cols[ok]
            det_of[rows] = cols
            if rows.size:
                P = self.P[rows]
                K = P[:, :, :2] @ Si[rows]                           # (k, 6, 2)
                self.s[rows] += np.einsum("kij,kj->ki", K, y[rows, cols])
                P = P - K @ P[:, :2, :]
                self.P[rows] = 0.5 * (P + P.transpose(0, 2, 1))
        hit = det_of >= 0
        self.hits[hit] += 1
        self.misses[hit] = 0
        self.misses[~hit] += 1
        self.confirmed |= self.hits >= p.birth_hits
        alive = np.where(self.confirmed, self.misses < p.death_misses(dt), self.misses == 0)
        self._keep(alive)
        det_of = det_of[alive]
        new = np.setdiff1d(np.arange(m), det_of)
        if p.birth_separation_m > 0 and new.size and len(self):
            # no new track on top of a live confirmed one (a second detection of one person)
            gap = np.hypot(*(z[new, None, :] - self.s[None, self.confirmed, :2]).transpose(2, 0, 1))
            new = new[~(gap < p.birth_separation_m).any(axis=1)] if gap.size else new
        self._birth(z[new])
        det_of = np.concatenate([det_of, new])
        out = self.confirmed
        return TrackFrame(ids=self.ids[out].copy(), xy=self.s[out, :2].copy(),
                          v=self.s[out, 2:4].copy(), matched=det_of[out] >= 0,
                          detection=det_of[out])

    def _keep(self, mask: np.ndarray) -> None:
        for name in ("s", "P", "ids", "hits", "misses", "confirmed"):
            setattr(self, name, getattr(self, name)[mask])

    def _birth(self, z: np.ndarray) -> None:
        k = z.shape[0]
        if k == 0:
            return
        s = np.zeros((k, 6))
        s[:, :2] = z
        self.s = np.vstack([self.s, s])
        self.P = np.concatenate([self.P, np.broadcast_to(self._P0, (k, 6, 6))])
        self.ids = np.concatenate([self.ids, self._next_id + np.arange(k)])
        self._next_id += k
        self.hits = np.concatenate([self.hits, np.ones(k, np.int64)])
        self.misses = np.concatenate([self.misses, np.zeros(k, np.int64)])
        self.confirmed = np.concatenate([self.confirmed, np.full(k, self.params.birth_hits <= 1)])


TRACK_COLUMNS = ("frame", "t", "track_id", "x", "y", "vx", "vy", "matched")


def track_sequence(frames, times, detections, params: TrackerParams = TrackerParams()
                   ) -> pd.DataFrame:
    """Track a sequence: ``detections[k]`` (m_k, 2) at frame ``frames[k]``, time ``times[k]`` (s).

    Returns one row per confirmed track and frame (columns ``TRACK_COLUMNS``); the first step
    uses dt = the median time step of the sequence (1 s for a single frame).
    """
    t = np.asarray(times, dtype=float)
    if len(frames) != t.size or len(detections) != t.size:
        raise InputError("frames, times and detections must have the same length",
                         argument="detections")
    if t.size > 1 and not (np.diff(t) > 0).all():
        raise InputError("times must increase strictly", argument="times")
    dt0 = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    tracker = Tracker(params)
    cols: dict[str, list] = {c: [] for c in TRACK_COLUMNS}
    for k, (f, z) in enumerate(zip(frames, detections)):
        tf = tracker.step(z, dt=dt0 if k == 0 else t[k] - t[k - 1])
        cols["frame"].append(np.full(tf.ids.size, int(f), np.int64))
        cols["t"].append(np.full(tf.ids.size, t[k]))
        cols["track_id"].append(tf.ids)
        cols["x"].append(tf.xy[:, 0])
        cols["y"].append(tf.xy[:, 1])
        cols["vx"].append(tf.v[:, 0])
        cols["vy"].append(tf.v[:, 1])
        cols["matched"].append(tf.matched)
    empty = {"frame": np.int64, "track_id": np.int64, "matched": bool}
    return pd.DataFrame({c: np.concatenate(v) if v else np.zeros(0, empty.get(c, float))
                         for c, v in cols.items()})
