"""Community territories and the community-velocity map (D4.3 section 2.2.5.2,
Algorithm 1 lines 3-4).

Every cell x of the grid gets the label of a community c_k by a k-nearest-neighbour vote over the
agents (robot + detected), with the velocity-aligned Mahalanobis distance of each agent i

    d_i(x) = (x - x_i)^T Sigma_i^{-1} (x - x_i),
    Sigma_i = R_i diag(alpha |v_i| + beta, beta) R_i^T,   alpha = 0.2, beta = 0.1,

R_i the rotation to the heading of v_i. The cell also gets its community's velocity v_k (m/s), the
mean velocity of the community's members.

- ``rule="knn"`` (D4.3): majority vote of the k nearest agents (``k=1``; D4.3 gives none); a tie
  goes to the nearest of the tied agents. ``rule="kernel"`` (reference code): each agent adds
  exp(-d_M^2 / 2) with alpha|v|+beta used as a *standard deviation* (D4.3: an eigenvalue of
  Sigma, a variance); the cell takes the largest summed kernel.
- Agents slower than ``min_speed_mps`` (0.1 m/s; NaN counts as 0) use Sigma = beta I in both
  rules (the reference code leaves them out, which gives a standing group no territory).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from crowdkit.errors import InputError
from crowdkit.grid import Grid

__all__ = ["TerritoryParams", "Territories", "compute_territories", "territory_at",
           "community_velocities", "as_agent_arrays"]


@dataclass(frozen=True)
class TerritoryParams:
    """alpha, beta of Sigma_i; k of the k-NN vote; ``rule`` "knn" (D4.3) or "kernel" (reference)."""

    alpha: float = 0.2
    beta: float = 0.1
    k: int = 1
    rule: Literal["knn", "kernel"] = "knn"
    min_speed_mps: float = 0.1

    def __post_init__(self) -> None:
        if not (self.alpha >= 0 and self.beta > 0):
            raise InputError(f"territory needs alpha >= 0 and beta > 0, got {self}",
                             argument="alpha" if not self.alpha >= 0 else "beta")
        if self.k < 1:
            raise InputError(f"territory k must be >= 1, got {self.k}", argument="k")
        if self.rule not in ("knn", "kernel"):
            raise InputError(f"territory rule must be 'knn' or 'kernel', got {self.rule!r}",
                             argument="rule")


@dataclass(frozen=True, eq=False)   # holds arrays: compare fields, not records
class Territories:
    """labels (ny, nx): community of each cell; velocity (ny, nx, 2) m/s: that community's v_k.

    ``communities`` are the distinct labels (sorted) and ``community_velocity`` (K, 2) their v_k.
    """

    labels: np.ndarray
    velocity: np.ndarray
    communities: np.ndarray
    community_velocity: np.ndarray


def as_agent_arrays(xy, v, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Positions (n, 2) checked finite and velocities (n, 2) with NaN replaced by 0 (standing)."""
    p = np.asarray(xy, dtype=float)
    if p.size == 0:
        p = p.reshape(0, 2)
    if p.ndim != 2 or p.shape[1] != 2:
        raise InputError(f"{name}_xy must have shape (n, 2), got {p.shape}")
    if not np.isfinite(p).all():
        raise InputError(f"{name}_xy has non-finite positions")
    u = np.asarray(v, dtype=float)
    if u.size == 0:
        u = u.reshape(0, 2)
    if u.shape != p.shape:
        raise InputError(f"{name}_v must have the shape of {name}_xy {p.shape}, got {u.shape}")
    return p, np.where(np.isfinite(u), u, 0.0)


def community_velocities(*, agents_v: np.ndarray, community: np.ndarray
                         ) -> tuple[np.ndarray, np.ndarray]:
    """(labels, v_k): the distinct community labels and the mean velocity of each one's members."""
    labels, inverse = np.unique(community, return_inverse=True)
    v = np.where(np.isfinite(agents_v), agents_v, 0.0)
    sums = np.zeros((len(labels), 2))
    np.add.at(sums, inverse, v)
    counts = np.bincount(inverse, minlength=len(labels))
    return labels, sums / counts[:, None]


def _inverse_axes(agents_v: np.ndarray, params: TerritoryParams, *, as_std: bool):
    """Unit heading e_i (n, 2) and the two inverse variances along / across it."""
    speed = np.hypot(agents_v[:, 0], agents_v[:, 1])
    moving = speed >= params.min_speed_mps
    e = np.zeros_like(agents_v)
    e[:, 0] = 1.0
    e[moving] = agents_v[moving] / speed[moving, None]
    along = np.where(moving, params.alpha * speed + params.beta, params.beta)
    across = np.full_like(along, params.beta)
    if as_std:  # the reference code's kernel: alpha|v|+beta is a standard deviation
        along, across = along ** 2, across ** 2
    return e, 1.0 / along, 1.0 / across


def _mahalanobis(cx: np.ndarray, cy: np.ndarray, agents_xy, agents_v, params, *, as_std: bool):
    """d_i(x) for every agent and cell: array (n_agents, n_cells)."""
    e, inv_along, inv_across = _inverse_axes(agents_v, params, as_std=as_std)
    dx = cx[None, :] - agents_xy[:, 0, None]
    dy = cy[None, :] - agents_xy[:, 1, None]
    par = dx * e[:, 0, None] + dy * e[:, 1, None]
    perp = -dx * e[:, 1, None] + dy * e[:, 0, None]
    return par * par * inv_along[:, None] + perp * perp * inv_across[:, None]


def _knn_vote(d: np.ndarray, agent_label_idx: np.ndarray, n_labels: int, k: int) -> np.ndarray:
    """Community index per cell by majority of its k nearest agents; ties go to the nearest."""
    n_agents, n_cells = d.shape
    if k == 1 or n_agents == 1:
        return agent_label_idx[np.argmin(d, axis=0)]
    k = min(k, n_agents)
    nearest = np.argpartition(d, k - 1, axis=0)[:k]                    # (k, n_cells), unordered
    order = np.argsort(np.take_along_axis(d, nearest, axis=0), axis=0)
    nearest = np.take_along_axis(nearest, order, axis=0)               # sorted by distance
    votes = agent_label_idx[nearest]                                    # (k, n_cells)
    counts = np.zeros((n_labels, n_cells), dtype=np.int64)
    cells = np.arange(n_cells)
    for row in votes:
        np.add.at(counts, (row, cells), 1)
    best = counts.max(axis=0)
    # walk the neighbours from the nearest: the first whose community has the top count wins
    winner = np.full(n_cells, -1)
    for row in votes:
        take = (winner < 0) & (counts[row, cells] == best)
        winner[take] = row[take]
    return winner


def _check(agents_xy, agents_v, community):
    p, v = as_agent_arrays(agents_xy, agents_v, "agents")
    c = np.asarray(community)
    if len(p) == 0:
        raise InputError("territories need at least one agent (the robot)")
    if c.shape != (len(p),) or not np.issubdtype(c.dtype, np.integer):
        raise InputError(f"community must be ({len(p)},) integers, got {c.shape} {c.dtype}")
    return p, v, c


def _assign(cx, cy, p, v, label_idx, n_labels, params: TerritoryParams) -> np.ndarray:
    """Community index (into the sorted labels) of each point (cx, cy)."""
    out = np.empty(cx.size, dtype=np.int64)
    chunk = max(1, 2_000_000 // len(p))   # bounds the (n_agents, n_cells) temporaries
    for s in range(0, cx.size, chunk):
        d = _mahalanobis(cx[s:s + chunk], cy[s:s + chunk], p, v, params,
                         as_std=params.rule == "kernel")
        if params.rule == "knn":
            out[s:s + chunk] = _knn_vote(d, label_idx, n_labels, params.k)
        else:
            score = np.zeros((n_labels, d.shape[1]))
            np.add.at(score, label_idx, np.exp(-0.5 * d))
            out[s:s + chunk] = np.argmax(score, axis=0)
    return out


def compute_territories(*, grid: Grid, agents_xy, agents_v, community,
                        params: TerritoryParams = TerritoryParams()) -> Territories:
    """Territory label and community velocity of every cell (Algorithm 1 lines 3-4).

    ``agents_xy``/``agents_v`` (n, 2) in metres and m/s are the robot and the detected agents,
    ``community`` (n,) their integer community labels. Needs at least one agent.
    """
    p, v, c = _check(agents_xy, agents_v, community)
    labels, v_k = community_velocities(agents_v=v, community=c)
    cx, cy = (a.ravel() for a in grid.centers())
    idx = _assign(cx, cy, p, v, np.searchsorted(labels, c), len(labels),
                  params).reshape(grid.shape)
    return Territories(labels=labels[idx], velocity=v_k[idx], communities=labels,
                       community_velocity=v_k)


def territory_at(points_xy, *, agents_xy, agents_v, community,
                 params: TerritoryParams = TerritoryParams()) -> np.ndarray:
    """The community label of the territory at each point (k, 2) m: the rule of
    :func:`compute_territories` evaluated at the points instead of the cell centres."""
    p, v, c = _check(agents_xy, agents_v, community)
    q = np.asarray(points_xy, dtype=float).reshape(-1, 2)
    labels = np.unique(c)
    return labels[_assign(q[:, 0], q[:, 1], p, v, np.searchsorted(labels, c), len(labels),
                          params)]
