"""Multi-target tracker: one Kalman filter per track, Hungarian association (D4.3 2.2.6.1).

State s = (x, y, vx, vy) (``motion_model="cv"``, default: F = [[1, dt], [0, 1]] per axis,
white acceleration Q = q [[dt^3/3, dt^2/2], [dt^2/2, dt]], q = ``accel_psd_m2_s3``) or with
(ax, ay) (``"ca"``, D4.3's constant acceleration, white jerk, q = ``jerk_psd_m2_s5``; Bar-Shalom,
Li & Kirubarajan 2001, 6.2-6.3), in m, m/s, m/s^2; measurement z = (x, y), sigma_z =
``measurement_sigma_m`` (``single_leg_sigma_m`` for a one-leg detection). Per step of dt s:

- predict s <- F s, P <- F P F^T + Q; gate y = z - H s, S = H P H^T + sigma_z^2 I, admissible
  when y^T S^-1 y <= ``gate_chi2`` (2 dof); Hungarian on y^T S^-1 y + ln det S, of all tracks at
  once (``association="joint"``) or confirmed tracks first (``"confirmed_first"``, SORT's
  cascade), or, with ``"learned"``, of all at once on -ln p over the gated pairs whose learned
  probability p of being the track's person is at least ``affinity_min_p``
  (:mod:`~crowdkit.perception.affinity`, the file ``affinity_path``); update K = P H^T S^-1,
  s <- s + K y, P <- (I - K H) P;
- birth: an unmatched detection farther than ``birth_separation_m`` from every confirmed track
  starts a tentative track (zero velocity, sigma ``init_speed_sigma_mps``), confirmed after
  ``birth_hits`` hits, deleted at its first miss;
- a confirmed track that misses coasts, kept while it coasted <= ``death_after_s`` and reported
  (the tracker's output, what MOT scores) while it coasted <= ``report_coast_s`` (and, with
  ``report_sigma_m``, its position sigma sqrt(max eig P_xy) is at most that);
- of two confirmed tracks closer than ``merge_m``, one coasting, the coasting one is deleted.

:func:`track_sequence` returns each track's internal history (predicted spans included) with
the ``reported`` flag. Defaults and their measurement: docs/perception.md; the main job
(conf/perception/default.yaml) takes them with ``association="learned"`` on the shipped
models/affinity/hermes.npz.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pandas as pd
from scipy.optimize import linear_sum_assignment

from crowdkit.errors import InputError
from crowdkit.perception.affinity import FEATURES, Affinity, pair_features

MOTION_MODELS = ("cv", "ca")
ASSOCIATIONS = ("joint", "confirmed_first", "learned")
_NO_MATCH = 1e12


@functools.lru_cache(maxsize=4)
def _load_affinity(path: str) -> Affinity:
    return Affinity.load(path)


def _number(v) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)


@dataclass(frozen=True)
class TrackerParams:
    """Kalman and track-management parameters (module docstring), SI units."""

    motion_model: Literal["cv", "ca"] = "cv"
    accel_psd_m2_s3: float = 0.1
    jerk_psd_m2_s5: float = 0.2
    measurement_sigma_m: float = 0.15
    single_leg_sigma_m: float | None = None
    init_speed_sigma_mps: float = 0.5
    init_accel_sigma_mps2: float = 1.0
    gate_chi2: float = 9.21
    association: Literal["joint", "confirmed_first", "learned"] = "joint"
    affinity_path: str | None = None
    affinity_min_p: float = 0.1
    birth_hits: int = 4
    death_after_s: float = 1.0
    report_coast_s: float = 0.25
    report_sigma_m: float | None = None
    birth_separation_m: float = 0.6
    merge_m: float = 0.15

    def __post_init__(self) -> None:
        if self.motion_model not in MOTION_MODELS:
            raise InputError(f"motion_model must be one of {MOTION_MODELS}, got "
                             f"{self.motion_model!r}", argument="motion_model")
        if self.association not in ASSOCIATIONS:
            raise InputError(f"association must be one of {ASSOCIATIONS}, got "
                             f"{self.association!r}", argument="association")
        positive = ["accel_psd_m2_s3", "jerk_psd_m2_s5", "measurement_sigma_m",
                    "init_speed_sigma_mps", "init_accel_sigma_mps2", "gate_chi2",
                    "death_after_s"]
        positive += [n for n in ("single_leg_sigma_m", "report_sigma_m")
                     if getattr(self, n) is not None]
        for name in positive:
            v = getattr(self, name)
            if not (_number(v) and np.isfinite(v) and v > 0):
                raise InputError(f"{name} must be a finite number > 0, got {v!r}", argument=name)
        for name in ("birth_separation_m", "merge_m", "report_coast_s"):
            v = getattr(self, name)
            if not (_number(v) and np.isfinite(v) and v >= 0):
                raise InputError(f"{name} must be a finite number >= 0, got {v!r}",
                                 argument=name)
        if self.report_coast_s > self.death_after_s:
            raise InputError(f"report_coast_s must be in [0, death_after_s = "
                             f"{self.death_after_s!r}] s (a track is reported only while "
                             f"it is kept), got {self.report_coast_s!r}",
                             argument="report_coast_s")
        if self.association == "learned" and not self.affinity_path:
            raise InputError("association 'learned' needs affinity_path, a file of "
                             "crowdkit.perception.affinity (models/affinity/)",
                             argument="affinity_path")
        v = self.affinity_min_p
        if not (_number(v) and 0 < v < 1):
            raise InputError(f"affinity_min_p must be a probability in (0, 1), got {v!r}",
                             argument="affinity_min_p")
        v = self.birth_hits
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise InputError(f"birth_hits must be an integer >= 1, got {v!r}",
                             argument="birth_hits")

    @property
    def n_axis(self) -> int:
        """State entries per axis: 2 (position, velocity) or 3 (and acceleration)."""
        return 2 if self.motion_model == "cv" else 3


@dataclass(frozen=True, eq=False)
class TrackFrame:
    """Confirmed tracks after one step: ids (n,), xy (n, 2) m, v (n, 2) m/s, matched (n,) bool
    (updated by a detection this step, else coasting), detection (n,) index or -1, reported (n,)
    bool (the tracker's output; the others are only kept), sigma_m (n,) position sigma."""

    ids: np.ndarray
    xy: np.ndarray
    v: np.ndarray
    matched: np.ndarray
    detection: np.ndarray
    reported: np.ndarray
    sigma_m: np.ndarray


def transition(dt: float, motion_model: str = "cv") -> tuple[np.ndarray, np.ndarray]:
    """F and the per-unit-q Q of the motion model, state order (x, y, vx, vy[, ax, ay])."""
    if motion_model == "cv":
        f1 = np.array([[1.0, dt], [0.0, 1.0]])
        q1 = np.array([[dt ** 3 / 3, dt ** 2 / 2], [dt ** 2 / 2, dt]])
    else:
        f1 = np.array([[1.0, dt, 0.5 * dt * dt], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
        q1 = np.array([[dt ** 5 / 20, dt ** 4 / 8, dt ** 3 / 6],
                       [dt ** 4 / 8, dt ** 3 / 3, dt ** 2 / 2],
                       [dt ** 3 / 6, dt ** 2 / 2, dt]])
    # per-axis blocks -> interleaved state (x, y, vx, vy, ...)
    return np.kron(f1, np.eye(2)), np.kron(q1, np.eye(2))


def _unused(m: int, det_of: np.ndarray) -> np.ndarray:
    """Indices 0..m-1 not in det_of (-1: none), ascending."""
    used = np.zeros(m + 1, bool)
    used[det_of] = True                            # -1 marks the extra last entry
    return np.flatnonzero(~used[:m])


def position_sigma(P: np.ndarray) -> np.ndarray:
    """sqrt of the largest eigenvalue of each 2 x 2 position block of P (n, d, d), m."""
    a, b, c = P[:, 0, 0], P[:, 0, 1], P[:, 1, 1]
    return np.sqrt(0.5 * (a + c) + np.sqrt(0.25 * (a - c) ** 2 + b * b))


class Tracker:
    """Tracks detections step by step; state of all tracks in stacked arrays."""

    labels_forbid = True   # step's labels forbid pairs of two persons (PairRecorder: only label)

    def __init__(self, params: TrackerParams = TrackerParams()):
        self.params = p = params
        d = 2 * p.n_axis
        self.s = np.zeros((0, d))
        self.P = np.zeros((0, d, d))
        self.ids = np.zeros(0, np.int64)
        self.hits = np.zeros(0, np.int64)
        self.misses = np.zeros(0, np.int64)
        self.coast_s = np.zeros(0)
        self.confirmed = np.zeros(0, bool)
        self.labels = np.zeros(0, np.int64)      # person of the last update (step's labels)
        self.last_innovation = np.zeros(0)       # m, |y| of the last update
        self.since_pair = np.zeros(0, np.int64)  # frames since a two-leg detection updated it
        self.affinity = (_load_affinity(p.affinity_path) if p.association == "learned"
                         else None)
        self._next_id = 0
        init = [p.measurement_sigma_m ** 2] * 2 + [p.init_speed_sigma_mps ** 2] * 2
        self._P0 = np.diag(init + [p.init_accel_sigma_mps2 ** 2] * (d - 4))
        self._F = None   # (dt, F, qQ) of the last step: HERMES steps are all alike

    def __len__(self) -> int:
        return int(self.ids.size)

    def _predict(self, dt: float) -> None:
        if self._F is None or self._F[0] != dt:
            F, Q = transition(dt, self.params.motion_model)
            q = (self.params.accel_psd_m2_s3 if self.params.motion_model == "cv"
                 else self.params.jerk_psd_m2_s5)
            self._F = (dt, F, q * Q)
        _, F, Q = self._F
        self.s = self.s @ F.T
        self.P = F @ self.P @ F.T + Q

    def step(self, detections_xy, *, dt: float, sigma_m=None, single=None, update_xy=None,
             labels=None) -> TrackFrame:
        """Predict by ``dt`` s, associate the detections (m, 2) in m, update, birth and death.

        ``sigma_m`` (m,): each detection's measurement sigma in m (default
        ``measurement_sigma_m`` for all); ``single`` (m,) bool: one-leg detections (learned
        association's features; default none). Two ways for a study to tell estimation from
        association (benchmarks/tune_tracker.py --ceilings): ``update_xy`` (m, 2), the positions
        the update and a birth take instead of the detections, which association still uses;
        ``labels`` (m,) int, the person each detection belongs to (-1: none), so that a track
        is associated only with unlabelled detections or those of the person whose detection
        last updated it (association told by the truth).
        """
        z = np.asarray(detections_xy, dtype=float).reshape(-1, 2)
        zu = z if update_xy is None else np.asarray(update_xy, dtype=float)
        if zu.size != z.size:
            raise InputError(f"update_xy must hold one position per detection ({z.shape[0]}), "
                             f"got shape {zu.shape}", argument="update_xy")
        zu = zu.reshape(z.shape)
        if not (np.isfinite(z).all() and np.isfinite(zu).all()):
            raise InputError("detections contain NaN or inf", argument="detections_xy")
        if not (np.isfinite(dt) and dt > 0):
            raise InputError(f"dt must be > 0 s, got {dt!r}", argument="dt")
        lab = np.full(z.shape[0], -1, np.int64) if labels is None \
            else np.asarray(labels, dtype=np.int64).reshape(-1)
        if lab.size != z.shape[0]:
            raise InputError(f"labels must hold one person per detection ({z.shape[0]}), got "
                             f"{lab.size}", argument="labels")
        one_leg = np.zeros(z.shape[0], bool) if single is None \
            else np.asarray(single, dtype=bool).reshape(-1)
        if one_leg.size != z.shape[0]:
            raise InputError(f"single must hold one flag per detection ({z.shape[0]}), got "
                             f"{one_leg.size}", argument="single")
        p = self.params
        m = z.shape[0]
        r2 = (np.full(m, p.measurement_sigma_m ** 2) if sigma_m is None
              else np.asarray(sigma_m, dtype=float).reshape(m) ** 2)
        n = len(self)
        det_of = np.full(n, -1, np.int64)
        if n:
            self._predict(float(dt))
        if n and m and p.association != "confirmed_first":
            det_of = self._associate(np.arange(n), z, r2, np.arange(m), zu, lab, one_leg)
        elif n and m:
            # confirmed tracks first; tentative ones get the detections that are left
            conf, tent = np.flatnonzero(self.confirmed), np.flatnonzero(~self.confirmed)
            if conf.size:
                det_of[conf] = self._associate(conf, z, r2, np.arange(m), zu, lab, one_leg)
            free = _unused(m, det_of[conf])
            if tent.size and free.size:
                det_of[tent] = self._associate(tent, z, r2, free, zu, lab, one_leg)
        hit = det_of >= 0
        self.hits[hit] += 1
        self.misses[hit] = 0
        self.coast_s[hit] = 0.0
        self.misses[~hit] += 1
        self.coast_s[~hit] += dt
        self.confirmed |= self.hits >= p.birth_hits
        alive = np.where(self.confirmed, self.coast_s <= p.death_after_s + 1e-9,
                         self.misses == 0)
        self._keep(alive)
        det_of = det_of[alive]
        if p.merge_m > 0:
            det_of = self._merge(det_of)
        new = _unused(m, det_of)
        if p.birth_separation_m > 0 and new.size and self.confirmed.any():
            # no new track on top of a live confirmed one (a second detection of one person)
            c = self.s[self.confirmed, :2]
            gap = np.hypot(z[new, None, 0] - c[None, :, 0], z[new, None, 1] - c[None, :, 1])
            new = new[~(gap < p.birth_separation_m).any(axis=1)]
        self._birth(zu[new], r2[new], lab[new])
        det_of = np.concatenate([det_of, new])
        out = self.confirmed
        sigma = position_sigma(self.P[out])
        reported = self.coast_s[out] <= p.report_coast_s + 1e-9
        if p.report_sigma_m is not None:
            reported &= sigma <= p.report_sigma_m
        return TrackFrame(ids=self.ids[out].copy(), xy=self.s[out, :2].copy(),
                          v=self.s[out, 2:4].copy(), matched=det_of[out] >= 0,
                          detection=det_of[out], reported=reported, sigma_m=sigma)

    def _innovations(self, rows, z, r2, cols):
        """S (n, m, 2, 2), det S, innovations y (n, m, 2) and y^T S^-1 y of tracks ``rows``
        against detections ``cols``."""
        S = self.P[rows, None, :2, :2] + r2[None, cols, None, None] * np.eye(2)
        a, b, c = S[..., 0, 0], S[..., 0, 1], S[..., 1, 1]
        det = a * c - b * b
        y = z[None, cols, :] - self.s[rows, None, :2]
        d2 = (c * y[..., 0] ** 2 - 2 * b * y[..., 0] * y[..., 1] + a * y[..., 1] ** 2) / det
        return S, det, y, d2

    def pair_features(self, rows, z, cols, single, y, d2, i, j) -> np.ndarray:
        """:func:`~crowdkit.perception.affinity.pair_features` of the pairs (rows[i], cols[j])
        of tracks ``rows`` x detections ``cols`` (innovations y and d2 from
        :meth:`_innovations`)."""
        return pair_features(d2, y, self.s[rows, 2:4], self.misses[rows], self.hits[rows],
                             single[cols], z[cols], self.s[rows, :2], self.params.gate_chi2,
                             self.last_innovation[rows], self.since_pair[rows], i, j)

    def _associate(self, rows: np.ndarray, z: np.ndarray, r2: np.ndarray,
                   cols: np.ndarray, zu: np.ndarray, lab: np.ndarray,
                   single: np.ndarray) -> np.ndarray:
        """Gate tracks ``rows`` against detections ``cols``, assign (Hungarian on the negative
        log-likelihood, or on -ln p of the learned affinity) and update them in place with
        ``zu``; returns each row's detection or -1. Labels ``lab`` (:meth:`step`) forbid pairs of
        two different persons."""
        p = self.params
        S, det, y, d2 = self._innovations(rows, z, r2, cols)
        if self.affinity is None:
            cost = np.where(d2 <= p.gate_chi2, d2 + np.log(det), _NO_MATCH)
        else:
            gated = d2 <= p.gate_chi2
            prob = np.zeros(d2.shape)
            if gated.any():       # features and trees only for the gated pairs
                prob[gated] = self.affinity.probability(
                    self.pair_features(rows, z, cols, single, y, d2, *np.nonzero(gated)))
            ok = gated & (prob >= p.affinity_min_p)
            cost = np.where(ok, -np.log(np.maximum(prob, 1e-300)), _NO_MATCH)
        if self.labels_forbid:
            tl, dl = self.labels[rows, None], lab[None, cols]
            cost[(tl >= 0) & (dl >= 0) & (tl != dl)] = _NO_MATCH
        i, j = linear_sum_assignment(cost)
        ok = cost[i, j] < _NO_MATCH
        i, j = i[ok], j[ok]
        out = np.full(rows.size, -1, np.int64)
        self.since_pair[rows] += 1
        if not i.size:
            return out
        out[i] = cols[j]
        k = rows[i]
        self.last_innovation[k] = np.hypot(y[i, j, 0], y[i, j, 1])
        self.since_pair[k[~single[cols[j]]]] = 0
        self.labels[k] = np.where(lab[cols[j]] >= 0, lab[cols[j]], self.labels[k])
        Sk, dk = S[i, j], det[i, j]
        Si = np.stack([np.stack([Sk[:, 1, 1], -Sk[:, 0, 1]], -1),
                       np.stack([-Sk[:, 1, 0], Sk[:, 0, 0]], -1)], -2) / dk[:, None, None]
        P = self.P[k]
        K = P[:, :, :2] @ Si                                            # (k, d, 2)
        self.s[k] += np.einsum("kij,kj->ki", K, zu[cols[j]] - self.s[k, :2])
        P = P - K @ P[:, :2, :]
        self.P[k] = 0.5 * (P + P.transpose(0, 2, 1))
        return out

    def _merge(self, det_of: np.ndarray) -> np.ndarray:
        """Of two confirmed tracks closer than merge_m, one of them coasting, delete the weaker
        (coasting before matched, then fewer hits, then the younger id); two matched tracks
        are two persons side by side. Returns det_of of the tracks kept."""
        conf = np.flatnonzero(self.confirmed)
        if conf.size < 2:
            return det_of
        xy = self.s[conf, :2]
        coasting = det_of[conf] < 0
        d = np.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1])
        close = np.triu(d < self.params.merge_m, 1) & (coasting[:, None] | coasting[None, :])
        i, j = np.nonzero(close)
        if not i.size:
            return det_of
        keep = np.ones(len(self), bool)
        rank = np.empty(conf.size, np.int64)       # 0 = strongest
        rank[np.lexsort((self.ids[conf], -self.hits[conf], coasting))] = np.arange(conf.size)
        for a, b in sorted(zip(i.tolist(), j.tolist()),
                           key=lambda ab: min(rank[ab[0]], rank[ab[1]])):
            if keep[conf[a]] and keep[conf[b]]:
                keep[conf[b] if rank[a] < rank[b] else conf[a]] = False
        self._keep(keep)
        return det_of[keep]

    def _keep(self, mask: np.ndarray) -> None:
        for name in ("s", "P", "ids", "hits", "misses", "coast_s", "confirmed", "labels",
                     "last_innovation", "since_pair"):
            setattr(self, name, getattr(self, name)[mask])

    def _birth(self, z: np.ndarray, r2: np.ndarray, lab: np.ndarray) -> None:
        k = z.shape[0]
        if k == 0:
            return
        d = self.s.shape[1]
        s = np.zeros((k, d))
        s[:, :2] = z
        P = np.repeat(self._P0[None], k, axis=0)
        P[:, 0, 0] = P[:, 1, 1] = r2
        self.s = np.vstack([self.s, s])
        self.P = np.concatenate([self.P, P])
        self.ids = np.concatenate([self.ids, self._next_id + np.arange(k)])
        self._next_id += k
        self.hits = np.concatenate([self.hits, np.ones(k, np.int64)])
        self.misses = np.concatenate([self.misses, np.zeros(k, np.int64)])
        self.coast_s = np.concatenate([self.coast_s, np.zeros(k)])
        self.confirmed = np.concatenate([self.confirmed, np.full(k, self.params.birth_hits <= 1)])
        self.labels = np.concatenate([self.labels, lab])
        self.last_innovation = np.concatenate([self.last_innovation, np.zeros(k)])
        self.since_pair = np.concatenate([self.since_pair, np.zeros(k, np.int64)])


class PairRecorder(Tracker):
    """The tracker of ``params`` (its association unchanged), recording for each gated pair
    (track, detection) whose track has followed someone its :meth:`Tracker.pair_features` and
    whether the detection is that person's; :meth:`step` must be given ``labels`` (the
    person of each detection, -1: none), which here only label, never forbid, a pair."""

    labels_forbid = False

    def __init__(self, params: TrackerParams = TrackerParams()):
        super().__init__(params)
        self.pairs: list[tuple[np.ndarray, np.ndarray]] = []

    def recorded(self) -> tuple[np.ndarray, np.ndarray]:
        """Features (k, len(FEATURES)) and labels (k,) bool of every recorded pair."""
        if not self.pairs:
            return np.zeros((0, len(FEATURES))), np.zeros(0, bool)
        return (np.concatenate([x for x, _ in self.pairs]),
                np.concatenate([s for _, s in self.pairs]))

    def _associate(self, rows, z, r2, cols, zu, lab, single):
        _, _, y, d2 = self._innovations(rows, z, r2, cols)
        who = self.labels[rows]
        i, j = np.nonzero((d2 <= self.params.gate_chi2) & (who[:, None] >= 0))
        self.pairs.append((self.pair_features(rows, z, cols, single, y, d2, i, j),
                           lab[cols][j] == who[i]))
        return super()._associate(rows, z, r2, cols, zu, lab, single)


TRACK_COLUMNS = ("frame", "t", "track_id", "x", "y", "vx", "vy", "matched", "detection",
                 "reported", "sigma_m")


def track_sequence(frames, times, detections, params: TrackerParams = TrackerParams(),
                   sigmas=None, single=None, update_xy=None, labels=None) -> pd.DataFrame:
    """Track a sequence: ``detections[k]`` (m_k, 2) at frame ``frames[k]``, time ``times[k]`` (s),
    with measurement sigmas ``sigmas[k]`` (m_k,) m (None: ``measurement_sigma_m``), one-leg
    flags ``single[k]`` (m_k,) bool, and, with
    ``update_xy[k]`` (m_k, 2), other positions for the update, and with ``labels[k]`` (m_k,),
    each detection's person (:meth:`Tracker.step`).

    Returns one row per confirmed track and frame (columns ``TRACK_COLUMNS``; ``detection``:
    the index in ``detections[k]`` that updated it, -1 while coasting), reported or only kept;
    the first step uses dt = the median time step (1 s for a single frame).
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
        tf = tracker.step(z, dt=dt0 if k == 0 else t[k] - t[k - 1],
                          sigma_m=None if sigmas is None else sigmas[k],
                          single=None if single is None else single[k],
                          update_xy=None if update_xy is None else update_xy[k],
                          labels=None if labels is None else labels[k])
        cols["frame"].append(np.full(tf.ids.size, int(f), np.int64))
        cols["t"].append(np.full(tf.ids.size, t[k]))
        cols["track_id"].append(tf.ids)
        cols["x"].append(tf.xy[:, 0])
        cols["y"].append(tf.xy[:, 1])
        cols["vx"].append(tf.v[:, 0])
        cols["vy"].append(tf.v[:, 1])
        cols["matched"].append(tf.matched)
        cols["detection"].append(tf.detection)
        cols["reported"].append(tf.reported)
        cols["sigma_m"].append(tf.sigma_m)
    empty = {"frame": np.int64, "track_id": np.int64, "matched": bool, "detection": np.int64,
             "reported": bool}
    return pd.DataFrame({c: np.concatenate(v) if v else np.zeros(0, empty.get(c, float))
                         for c, v in cols.items()})
