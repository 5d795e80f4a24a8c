"""Learned association affinity: the probability that detection j is the person of track i.

The tracker's default association scores a pair (track i, detection j) by the Kalman
likelihood alone. Told by the truth whose detection is whose, association would avoid most of
the ID switches on HERMES (benchmarks/tune_tracker.py --ceilings), but a neighbour's
detection is too close to be told by its innovation (docs/perception.md). What else the robot
has about a pair, every feature in m, m/s or frames (``FEATURES``):

- ``d2``: y^T S^-1 y, y = z_j - H s_i the innovation, S = H P_i H^T + sigma_j^2 I;
- ``along_m``, ``across_m``: y in the heading frame of the track's velocity v_i (where
  |v_i| < 0.1 m/s, along the innovation itself: along = |y|, across = 0); ``speed_mps`` |v_i|;
- ``misses``, ``hits``: frames track i has coasted and has been updated (capped at 50);
- ``single_leg``: detection j is one leg; ``crowd``: other detections within 0.5 m of z_j;
- ``other_track_m``: distance from z_j to the nearest other track's prediction;
  ``other_detection_m``: from track i's prediction to the nearest other detection (9 m cap);
- ``rank_j``, ``rank_i``: rank of j among track i's detections and of i among detection j's
  tracks by d2 (gated ones first, capped at 5); ``margin_j``, ``margin_i``: d2 minus the best
  d2 of track i with another detection, of detection j with another track (ungated: 99);
- ``last_innovation_m``: |y| of the track's last update; ``frames_since_pair``: frames since a
  two-leg detection last updated it (capped at 50).

A gradient-boosted classifier (scikit-learn's ``GradientBoostingClassifier``, log-loss, 300
regression trees of depth 5) is fitted to the gated pairs of tracked HERMES robots, labelled by
the truth (:func:`fit_affinity`); its trees are kept as plain arrays (:class:`Affinity`, an ``.npz``
without pickles) and evaluated by a compiled kernel. With ``association="learned"`` the tracker
assigns by Hungarian on -ln p over the gated pairs with p >= ``affinity_min_p``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from crowdkit.errors import InputError

FEATURES = ("d2", "along_m", "across_m", "speed_mps", "misses", "hits", "single_leg", "crowd",
            "other_track_m", "other_detection_m", "rank_j", "rank_i", "margin_j", "margin_i",
            "last_innovation_m", "frames_since_pair")
_CAP_FRAMES, _CAP_M, _CAP_RANK, _UNGATED = 50.0, 9.0, 5.0, 99.0


def _smallest_of_others(a: np.ndarray, axis: int) -> np.ndarray:
    """Per entry, the smallest value of its row (axis=1) or column (axis=0) among the others."""
    k = a.shape[axis]
    if k < 2:
        return np.full(a.shape, np.inf)
    part = np.partition(a, 1, axis=axis)
    first, second = np.take(part, [0], axis=axis), np.take(part, [1], axis=axis)
    return np.where(a <= first, second, first)


def _ranks(a: np.ndarray, axis: int) -> np.ndarray:
    return np.argsort(np.argsort(a, axis=axis, kind="stable"), axis=axis, kind="stable")


def pair_features(d2, y, v, misses, hits, single, z, pred, gate_chi2, last_innovation,
                  frames_since_pair) -> np.ndarray:
    """(n, m, len(FEATURES)) features of tracks (n) x detections (m): d2 (n, m), innovations y
    (n, m, 2) m, velocities v (n, 2) m/s, misses and hits (n,), single-leg flags (m,),
    detections z (m, 2) and predictions pred (n, 2) m, the gate, and the tracks' memory
    last_innovation (n,) m and frames_since_pair (n,) (module docstring)."""
    n, m = d2.shape
    speed = np.hypot(v[:, 0], v[:, 1])
    moving = speed >= 0.1
    u = np.where(moving[:, None], v / np.maximum(speed, 1e-9)[:, None], 0.0)
    along = np.where(moving[:, None], y[..., 0] * u[:, None, 0] + y[..., 1] * u[:, None, 1],
                     np.hypot(y[..., 0], y[..., 1]))
    cross = y[..., 1] * u[:, None, 0] - y[..., 0] * u[:, None, 1]
    across = np.where(moving[:, None], np.abs(cross), 0.0)
    gap_zz = np.hypot(z[:, None, 0] - z[None, :, 0], z[:, None, 1] - z[None, :, 1])
    crowd = (gap_zz < 0.5).sum(axis=1) - 1
    eu = np.hypot(z[None, :, 0] - pred[:, None, 0], z[None, :, 1] - pred[:, None, 1])
    dg = np.where(d2 <= gate_chi2, d2, _UNGATED)
    cols = [d2, along, across, np.broadcast_to(speed[:, None], (n, m)),
            np.broadcast_to(np.asarray(misses, float)[:, None], (n, m)),
            np.broadcast_to(np.minimum(hits, _CAP_FRAMES)[:, None], (n, m)),
            np.broadcast_to(np.asarray(single, float)[None, :], (n, m)),
            np.broadcast_to(crowd[None, :].astype(float), (n, m)),
            np.minimum(_smallest_of_others(eu, 0), _CAP_M),
            np.minimum(_smallest_of_others(eu, 1), _CAP_M),
            np.minimum(_ranks(dg, 1), _CAP_RANK), np.minimum(_ranks(dg, 0), _CAP_RANK),
            dg - np.minimum(_smallest_of_others(dg, 1), _UNGATED),
            dg - np.minimum(_smallest_of_others(dg, 0), _UNGATED),
            np.broadcast_to(np.asarray(last_innovation, float)[:, None], (n, m)),
            np.broadcast_to(np.minimum(frames_since_pair, _CAP_FRAMES)[:, None], (n, m))]
    return np.stack([np.asarray(c, float) for c in cols], axis=-1)


@njit(cache=True)
def _raw(X, feature, threshold, left, right, value, roots, init, rate):
    """Log-odds of each row of X: init + rate x the sum of the trees' leaf values."""
    out = np.full(X.shape[0], init)
    for r in range(X.shape[0]):
        acc = 0.0
        for t in range(roots.size - 1):
            k = roots[t]
            while left[k] >= 0:
                k = left[k] if X[r, feature[k]] <= threshold[k] else right[k]
            acc += value[k]
        out[r] += rate * acc
    return out


@dataclass(frozen=True, eq=False)
class Affinity:
    """A fitted classifier as arrays: per node (all trees concatenated, tree t at
    roots[t]..roots[t + 1]) its feature, threshold, children (absolute, -1 at a leaf) and leaf
    value; p = sigmoid(init + rate x sum of leaf values). ``about``: how it was fitted."""

    feature: np.ndarray
    threshold: np.ndarray
    left: np.ndarray
    right: np.ndarray
    value: np.ndarray
    roots: np.ndarray
    init: float
    rate: float
    about: dict

    def probability(self, X: np.ndarray) -> np.ndarray:
        """p for features X (..., len(FEATURES))."""
        # float32 as scikit-learn's trees compare, so that a value at a threshold goes the same way
        flat = np.asarray(X, np.float32).reshape(-1, len(FEATURES)).astype(float)
        raw = _raw(flat, self.feature, self.threshold, self.left, self.right, self.value,
                   self.roots, self.init, self.rate)
        return (1.0 / (1.0 + np.exp(-raw))).reshape(np.shape(X)[:-1])

    def save(self, path: str | Path) -> None:
        """An ``.npz`` of the arrays, and ``about``, ``init``, ``rate``, ``FEATURES`` as JSON."""
        meta = {"about": self.about, "init": self.init, "rate": self.rate,
                "features": list(FEATURES)}
        path = Path(path)
        tmp = path.with_name(path.name + ".tmp.npz")
        np.savez(tmp, feature=self.feature, threshold=self.threshold, left=self.left,
                 right=self.right, value=self.value, roots=self.roots,
                 meta=np.array(json.dumps(meta, sort_keys=True)))
        tmp.replace(path)

    @classmethod
    def load(cls, path: str | Path) -> Affinity:
        """Read :meth:`save`'s file; refused, naming the file, when it is not one."""
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as f:
                arrays = {k: f[k] for k in ("feature", "threshold", "left", "right", "value",
                                            "roots", "meta")}
            meta = json.loads(str(arrays.pop("meta")))
            init, rate = float(meta["init"]), float(meta["rate"])
        except (OSError, ValueError, KeyError, TypeError) as e:
            raise InputError(f"{path}: not an association affinity file ({e})",
                             argument="affinity_path") from e
        if meta.get("features") != list(FEATURES):
            raise InputError(f"{path}: fitted on features {meta.get('features')}, this tracker "
                             f"computes {list(FEATURES)}", argument="affinity_path")
        nodes = arrays["feature"].size
        a = {k: np.ascontiguousarray(v) for k, v in arrays.items()}
        below = np.arange(nodes)
        leaf = a["left"] == -1 if a["left"].shape == (nodes,) else None
        ok = leaf is not None \
            and all(a[k].shape == (nodes,) for k in ("threshold", "right", "value")) \
            and a["roots"].ndim == 1 and a["roots"].size >= 2 and a["roots"][0] == 0 \
            and a["roots"][-1] == nodes and (np.diff(a["roots"]) > 0).all() \
            and np.isfinite(a["threshold"]).all() and np.isfinite(a["value"]).all() \
            and (leaf == (a["right"] == -1)).all() \
            and (leaf | ((a["left"] > below) & (a["left"] < nodes))).all() \
            and (leaf | ((a["right"] > below) & (a["right"] < nodes))).all() \
            and (leaf | ((a["feature"] >= 0) & (a["feature"] < len(FEATURES)))).all()
        if not ok:
            raise InputError(f"{path}: malformed trees (shapes, children or features out of "
                             "range)", argument="affinity_path")
        return cls(feature=a["feature"].astype(np.int64), threshold=a["threshold"].astype(float),
                   left=a["left"].astype(np.int64), right=a["right"].astype(np.int64),
                   value=a["value"].astype(float), roots=a["roots"].astype(np.int64),
                   init=init, rate=rate, about=dict(meta.get("about", {})))


def fit_affinity(X: np.ndarray, same: np.ndarray, *, n_trees: int = 300, depth: int = 5,
                 seed: int = 0, about: dict | None = None) -> Affinity:
    """Fit :class:`Affinity` to pair features X (k, len(FEATURES)) labelled ``same`` (k,) bool
    (the detection is the track's person) with scikit-learn's GradientBoostingClassifier."""
    from sklearn.ensemble import GradientBoostingClassifier

    X = np.asarray(X, float)
    same = np.asarray(same, bool)
    if X.ndim != 2 or X.shape[1] != len(FEATURES) or same.shape != (X.shape[0],):
        raise InputError(f"X must be (k, {len(FEATURES)}) with one label each, got {X.shape} "
                         f"and {same.shape}", argument="X")
    if not np.isfinite(X).all():
        raise InputError("X has non-finite features", argument="X")
    if same.all() or not same.any():
        raise InputError("same must hold both classes", argument="same")
    clf = GradientBoostingClassifier(n_estimators=n_trees, max_depth=depth, random_state=seed)
    clf.fit(X, same)
    parts = {k: [] for k in ("feature", "threshold", "left", "right", "value")}
    roots = [0]
    for est in clf.estimators_[:, 0]:
        t = est.tree_
        leaf = t.children_left < 0
        off = roots[-1]
        parts["feature"].append(np.where(leaf, 0, t.feature))
        parts["threshold"].append(np.where(leaf, 0.0, t.threshold))
        parts["left"].append(np.where(leaf, -1, t.children_left + off))
        parts["right"].append(np.where(leaf, -1, t.children_right + off))
        parts["value"].append(t.value[:, 0, 0])
        roots.append(off + t.node_count)
    prior = same.mean()
    a = Affinity(**{k: np.concatenate(v) for k, v in parts.items()},
                 roots=np.asarray(roots, np.int64), init=float(np.log(prior / (1 - prior))),
                 rate=float(clf.learning_rate), about=dict(about or {}))
    raw = a.probability(X[:2000])
    want = 1.0 / (1.0 + np.exp(-clf.decision_function(X[:2000])))
    if not np.allclose(raw, want, atol=1e-9):   # the export must be the fitted classifier
        raise RuntimeError("exported trees disagree with the fitted classifier")
    return a
