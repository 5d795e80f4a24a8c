"""Communities: connected components of the strong-tie graph (D4.3 2.2.5.2).

A community c_k is a set of agents linked directly or indirectly by strong ties; an agent with
no strong tie is a community of one. Ties are directed, but a community uses weak connectivity
(one strong tie in either direction links the two agents), as the reference code's
``connected_components`` on a directed graph with its default connection='weak'.
Labels are 0..K-1, numbered in the order of each community's first member in ``agent_ids``.
Community velocity v_k = mean of its members' velocities; members with a NaN velocity are left
out, and a community whose members all have NaN velocity gets NaN.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from crowdkit.errors import InputError


def find_communities(*, agent_ids, strong_pairs) -> np.ndarray:
    """Community label (int64, 0..K-1) of each agent in ``agent_ids``, in that order.

    strong_pairs: (n, 2) agent ids (i, j) of strong ties; ids not in ``agent_ids`` are an error.
    """
    ids = np.asarray(agent_ids, dtype=np.int64).ravel()
    if np.unique(ids).size != ids.size:
        raise InputError("agent_ids contains duplicates")
    pairs = np.asarray(strong_pairs, dtype=np.int64)
    if pairs.size == 0:
        pairs = pairs.reshape(0, 2)
    if pairs.ndim != 2 or pairs.shape[1] != 2:
        raise InputError(f"strong_pairs must have shape (n, 2), got {pairs.shape}")
    n = ids.size
    if n == 0:
        return np.empty(0, dtype=np.int64)
    order = np.argsort(ids)
    pos = np.searchsorted(ids[order], pairs.ravel())
    pos = np.clip(pos, 0, n - 1)
    found = ids[order][pos] == pairs.ravel()
    if not found.all():
        bad = np.unique(pairs.ravel()[~found])[:5].tolist()
        raise InputError(f"strong_pairs names agents not in agent_ids: {bad}")
    idx = order[pos].reshape(-1, 2)
    graph = coo_matrix((np.ones(len(idx)), (idx[:, 0], idx[:, 1])), shape=(n, n)).tocsr()
    _, raw = connected_components(graph, directed=True, connection="weak")
    # Renumber by first appearance so labels do not depend on scipy's traversal order.
    _, first = np.unique(raw, return_index=True)  # scipy labels are 0..K-1
    remap = np.argsort(np.argsort(first)).astype(np.int64)
    return remap[raw]


def community_velocities(*, labels, velocities) -> np.ndarray:
    """(K, 2) mean velocity (m/s) of each community k = 0..K-1; NaN members are left out."""
    lab = np.asarray(labels, dtype=np.int64).ravel()
    v = np.asarray(velocities, dtype=float)
    if v.shape != (lab.size, 2):
        raise InputError(f"velocities must have shape ({lab.size}, 2), got {v.shape}")
    if lab.size == 0:
        return np.empty((0, 2))
    if lab.min() < 0:
        raise InputError("labels must be >= 0")
    k = int(lab.max()) + 1
    ok = np.all(np.isfinite(v), axis=1)
    cnt = np.bincount(lab[ok], minlength=k).astype(float)
    sx = np.bincount(lab[ok], weights=v[ok, 0], minlength=k)
    sy = np.bincount(lab[ok], weights=v[ok, 1], minlength=k)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.column_stack([sx / cnt, sy / cnt])


def strong_pairs(ties: pd.DataFrame, *, frame: int) -> np.ndarray:
    """(n, 2) agent ids (i, j) of the strong ties of ``ties`` (from compute_ties) at ``frame``."""
    missing = [c for c in ("frame", "i", "j", "tie") if c not in ties.columns]
    if missing:
        raise InputError(f"ties table lacks columns {missing}; make it with compute_ties")
    at = ties[ties["frame"].to_numpy() == frame]
    m = at["tie"].astype(str).to_numpy() == "strong"
    return np.column_stack([at["i"].to_numpy(np.int64)[m], at["j"].to_numpy(np.int64)[m]])


def strong_pairs_by_frame(ties: pd.DataFrame) -> dict[int, np.ndarray]:
    """frame -> (n, 2) agent ids (i, j) of the strong ties of ``ties`` (from compute_ties).

    A pair's class depends only on the two agents' histories, so the ties among any subset of
    the agents of a frame (e.g. those a robot detects) are a subset of these."""
    missing = [c for c in ("frame", "i", "j", "tie") if c not in ties.columns]
    if missing:
        raise InputError(f"ties table lacks columns {missing}; make it with compute_ties",
                         argument="ties")
    strong = (ties["tie"] == "strong").to_numpy(bool)        # categorical: compares codes
    frame = ties["frame"].to_numpy(np.int64)[strong]
    pairs = np.column_stack([ties["i"].to_numpy(np.int64)[strong],
                             ties["j"].to_numpy(np.int64)[strong]])
    order = np.argsort(frame, kind="stable")
    frame, pairs = frame[order], pairs[order]
    starts = np.flatnonzero(np.r_[True, frame[1:] != frame[:-1]]) if frame.size else []
    return {int(frame[a]): pairs[a:b] for a, b in zip(starts, [*starts[1:], frame.size])}
