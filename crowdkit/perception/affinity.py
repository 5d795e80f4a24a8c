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

A gradient-boosted classifier (scikit-learn's ``HistGradientBoostingClassifier``, log-loss, 300
trees of depth at most 5) is fitted to the gated pairs of tracked HERMES robots, labelled by
the truth (:func:`fit_affinity`); its trees are kept as plain arrays (:class:`Affinity`, an ``.npz``
without pickles) and evaluated by a compiled kernel. With ``association="learned"`` the tracker
assigns by Hungarian on -ln p over the gated pairs with p >= ``affinity_min_p``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
from numba import njit

from crowdkit.errors import InputError

FEATURES = ("d2", "along_m", "across_m", "speed_mps", "misses", "hits", "single_leg", "crowd",
            "other_track_m", "other_detection_m", "rank_j", "rank_i", "margin_j", "margin_i",
            "last_innovation_m", "frames_since_pair")
_CAP_FRAMES, _CAP_M, _CAP_RANK, _UNGATED = 50.0, 9.0, 5.0, 99.0
_MAX_DEPTH = 10     # trees are evaluated as complete binary trees: 2^depth leaves each


@njit(cache=True)
def _smallest_two(a):
    """The smallest value of a (inf if empty), its index, and the smallest of the others."""
    first, second, at = np.inf, np.inf, -1
    for k in range(a.size):
        if a[k] < first:
            first, second, at = a[k], first, k
        elif a[k] < second:
            second = a[k]
    return first, at, second


@njit(cache=True)
def _pair_features(d2, y, v, misses, hits, single, z, pred, gate_chi2, last_innovation,
                   frames_since_pair, pi, pj):
    n, m = d2.shape
    dg = np.where(d2 <= gate_chi2, d2, _UNGATED)
    eu = np.empty((n, m))
    for i in range(n):
        for j in range(m):
            eu[i, j] = np.hypot(z[j, 0] - pred[i, 0], z[j, 1] - pred[i, 1])
    X = np.empty((pi.size, len(FEATURES)))
    for k in range(pi.size):
        i, j = pi[k], pj[k]
        speed = np.hypot(v[i, 0], v[i, 1])
        y0, y1 = y[i, j, 0], y[i, j, 1]
        if speed >= 0.1:
            u0, u1 = v[i, 0] / speed, v[i, 1] / speed
            along, across = y0 * u0 + y1 * u1, abs(y1 * u0 - y0 * u1)
        else:
            along, across = np.hypot(y0, y1), 0.0
        crowd = 0
        for jj in range(m):
            if jj != j and np.hypot(z[jj, 0] - z[j, 0], z[jj, 1] - z[j, 1]) < 0.5:
                crowd += 1
        f1, at, f2 = _smallest_two(eu[:, j])
        other_track = f2 if at == i else f1
        f1, at, f2 = _smallest_two(eu[i, :])
        other_detection = f2 if at == j else f1
        f1, at, f2 = _smallest_two(dg[i, :])
        best_j = f2 if at == j else f1
        f1, at, f2 = _smallest_two(dg[:, j])
        best_i = f2 if at == i else f1
        rank_j, rank_i, g = 0, 0, dg[i, j]
        for jj in range(m):           # stable ranks: ties go by index
            if dg[i, jj] < g or (dg[i, jj] == g and jj < j):
                rank_j += 1
        for ii in range(n):
            if dg[ii, j] < g or (dg[ii, j] == g and ii < i):
                rank_i += 1
        x = X[k]
        x[0], x[1], x[2], x[3] = d2[i, j], along, across, speed
        x[4], x[5], x[6], x[7] = misses[i], min(hits[i], _CAP_FRAMES), single[j], crowd
        x[8], x[9] = min(other_track, _CAP_M), min(other_detection, _CAP_M)
        x[10], x[11] = min(rank_j, _CAP_RANK), min(rank_i, _CAP_RANK)
        x[12], x[13] = g - min(best_j, _UNGATED), g - min(best_i, _UNGATED)
        x[14], x[15] = last_innovation[i], min(frames_since_pair[i], _CAP_FRAMES)
    return X


def pair_features(d2, y, v, misses, hits, single, z, pred, gate_chi2, last_innovation,
                  frames_since_pair, i, j) -> np.ndarray:
    """(k, len(FEATURES)) features of the pairs (i[k], j[k]) of tracks (n) x detections (m):
    d2 (n, m), innovations y (n, m, 2) m, velocities v (n, 2) m/s, misses and hits (n,),
    single-leg flags (m,), detections z (m, 2) and predictions pred (n, 2) m, the gate, and the
    tracks' memory last_innovation (n,) m and frames_since_pair (n,) (module docstring)."""
    f = np.asarray
    return _pair_features(f(d2, float), f(y, float), f(v, float), f(misses, float),
                          f(hits, float), f(single, float), f(z, float), f(pred, float),
                          float(gate_chi2), f(last_innovation, float),
                          f(frames_since_pair, float), f(i, np.int64), f(j, np.int64))


@njit(cache=True)
def _raw(X, feature, threshold, leaf, depth, init, rate):
    """Log-odds of each row of X: init + rate x the sum of the trees' leaf values (trees as
    complete binary trees of ``depth``: node k's children at 2k + 1 and 2k + 2)."""
    out = np.zeros(X.shape[0])
    inner = (1 << depth) - 1
    for t in range(feature.shape[0]):     # a tree at a time: its nodes stay in cache
        f, th, lv = feature[t], threshold[t], leaf[t]
        for r in range(X.shape[0]):
            k = 0
            for _ in range(depth):
                k = 2 * k + 1 + (X[r, f[k]] > th[k])
            out[r] += lv[k - inner]
    return init + rate * out


def _complete(left, right, feature, threshold, value, roots, depth):
    """The trees (node arrays) as complete binary trees of ``depth``: per tree its inner
    nodes' features and thresholds (a leaf above the bottom becomes nodes that all lead to
    its value) and its 2^depth leaf values."""
    n_trees, inner = roots.size - 1, (1 << depth) - 1
    feat = np.zeros((n_trees, inner), np.int64)
    thr = np.full((n_trees, inner), np.inf)
    leaf = np.zeros((n_trees, inner + 1))
    for t in range(n_trees):
        stack = [(int(roots[t]), 0, 0)]           # (node, place in the complete tree, level)
        while stack:
            k, h, level = stack.pop()
            if level == depth:
                leaf[t, h - inner] = value[k]
            elif left[k] < 0:
                stack += [(k, 2 * h + 1, level + 1), (k, 2 * h + 2, level + 1)]
            else:
                feat[t, h], thr[t, h] = feature[k], threshold[k]
                stack += [(int(left[k]), 2 * h + 1, level + 1),
                          (int(right[k]), 2 * h + 2, level + 1)]
    return feat, thr, leaf


def _depth(left, right, roots) -> int:
    """The largest depth of the trees (children after their parent: checked by load)."""
    level = np.zeros(left.size, np.int64)
    for k in range(left.size):
        if left[k] >= 0:
            level[left[k]] = level[right[k]] = level[k] + 1
    return int(level.max())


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

    @cached_property
    def _complete_trees(self):
        depth = _depth(self.left, self.right, self.roots)
        return (*_complete(self.left, self.right, self.feature, self.threshold, self.value,
                           self.roots, depth), depth)

    def probability(self, X: np.ndarray) -> np.ndarray:
        """p for features X (..., len(FEATURES))."""
        flat = np.ascontiguousarray(np.asarray(X, float).reshape(-1, len(FEATURES)))
        raw = _raw(flat, *self._complete_trees, self.init, self.rate)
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
        if ok:       # children inside their own tree
            end = a["roots"][np.searchsorted(a["roots"], below, side="right")]
            ok = (leaf | ((a["left"] < end) & (a["right"] < end))).all()
        if not ok:
            raise InputError(f"{path}: malformed trees (shapes, children or features out of "
                             "range)", argument="affinity_path")
        if (depth := _depth(a["left"], a["right"], a["roots"])) > _MAX_DEPTH:
            raise InputError(f"{path}: trees of depth {depth}, at most {_MAX_DEPTH} are read",
                             argument="affinity_path")
        return cls(feature=a["feature"].astype(np.int64), threshold=a["threshold"].astype(float),
                   left=a["left"].astype(np.int64), right=a["right"].astype(np.int64),
                   value=a["value"].astype(float), roots=a["roots"].astype(np.int64),
                   init=init, rate=rate, about=dict(meta.get("about", {})))


def fit_affinity(X: np.ndarray, same: np.ndarray, *, n_trees: int = 300, depth: int = 5,
                 seed: int = 0, about: dict | None = None) -> Affinity:
    """Fit :class:`Affinity` to pair features X (k, len(FEATURES)) labelled ``same`` (k,) bool
    (the detection is the track's person) with scikit-learn's HistGradientBoostingClassifier
    (log-loss, ``n_trees`` trees of depth <= ``depth``, learning rate 0.1, no early stop)."""
    from sklearn.ensemble import HistGradientBoostingClassifier

    X = np.asarray(X, float)
    same = np.asarray(same, bool)
    if X.ndim != 2 or X.shape[1] != len(FEATURES) or same.shape != (X.shape[0],):
        raise InputError(f"X must be (k, {len(FEATURES)}) with one label each, got {X.shape} "
                         f"and {same.shape}", argument="X")
    if not np.isfinite(X).all():
        raise InputError("X has non-finite features", argument="X")
    if same.all() or not same.any():
        raise InputError("same must hold both classes", argument="same")
    clf = HistGradientBoostingClassifier(max_iter=n_trees, max_depth=depth, learning_rate=0.1,
                                         early_stopping=False, random_state=seed)
    clf.fit(X, same)
    parts = {k: [] for k in ("feature", "threshold", "left", "right", "value")}
    roots = [0]
    # the fitted trees (leaf values include the rate); scikit-learn keeps them in private
    # attributes, so the export is checked against predict_proba below
    for (tree,) in clf._predictors:
        nodes, off = tree.nodes, roots[-1]
        leaf = nodes["is_leaf"].astype(bool)
        parts["feature"].append(np.where(leaf, 0, nodes["feature_idx"]))
        parts["threshold"].append(np.where(leaf, 0.0, nodes["num_threshold"]))
        parts["left"].append(np.where(leaf, -1, nodes["left"].astype(np.int64) + off))
        parts["right"].append(np.where(leaf, -1, nodes["right"].astype(np.int64) + off))
        parts["value"].append(nodes["value"])
        roots.append(off + nodes.size)
    a = Affinity(**{k: np.concatenate(v) for k, v in parts.items()},
                 roots=np.asarray(roots, np.int64),
                 init=float(np.ravel(clf._baseline_prediction)[0]), rate=1.0,
                 about=dict(about or {}))
    if not np.allclose(a.probability(X[:2000]), clf.predict_proba(X[:2000])[:, 1], atol=1e-9):
        raise RuntimeError("exported trees disagree with the fitted classifier")
    return a
