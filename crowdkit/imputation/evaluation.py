"""Occupancy-map evaluation of imputation (D4.3 section 2.2.6.4.3) and local crowd density.

- ``occupancy_map``: pi(x) = sum_a N(x; x_a, sigma^2 I), sigma = 0.5 m, at the cell centres. By
  default a proper 2D Gaussian density (normaliser 1 / (2 pi sigma^2)): on a grid that covers the
  agents with margin, pi sums to the number of agents times 1 / cell area.
  ``normaliser="1d"`` is the reference code's 1 / (sqrt(2 pi) sigma), which is not a unit-mass
  2D density. The kernel is separable, so the map is one (ny, n) x (n, nx) matrix product.
- ``occupancy_mse``: the mean over cells of (pi_true - pi_pred)^2.
- ``local_density``: OpenTraj's local density at a query point x_j,
  rho_j = 1/(2 pi) sum_i (lambda d_i)^-2 exp(-|x_j - x_i|^2 / (2 (lambda d_i)^2)), lambda = 1,
  d_i the distance from agent i to its nearest neighbour. Choice: the query point (the robot,
  which replaced a pedestrian) counts as a neighbour for d_i but is not itself a term of the sum.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from scipy.spatial import cKDTree

from crowdkit.errors import InputError
from crowdkit.grid import Grid

__all__ = ["occupancy_map", "occupancy_mse", "local_density"]


def _points(xy, name: str) -> np.ndarray:
    p = np.asarray(xy, dtype=float)
    if p.size == 0:
        return np.empty((0, 2))
    if p.ndim != 2 or p.shape[1] != 2:
        raise InputError(f"{name} must have shape (n, 2), got {p.shape}")
    if not np.isfinite(p).all():
        raise InputError(f"{name} has non-finite positions")
    return p


def occupancy_map(*, grid: Grid, agents_xy, sigma_m: float = 0.5,
                  normaliser: Literal["2d", "1d"] = "2d") -> np.ndarray:
    """pi(x) at the cell centres, shape (ny, nx), from agent positions (n, 2) in metres."""
    if not sigma_m > 0:
        raise InputError(f"sigma_m must be > 0, got {sigma_m}")
    if normaliser not in ("2d", "1d"):
        raise InputError(f"normaliser must be '2d' or '1d', got {normaliser!r}")
    p = _points(agents_xy, "agents_xy")
    xs = grid.x_min_m + (np.arange(grid.nx) + 0.5) * grid.cell_m
    ys = grid.y_min_m + (np.arange(grid.ny) + 0.5) * grid.cell_m
    gx = np.exp(-((xs[None, :] - p[:, 0, None]) ** 2) / (2 * sigma_m ** 2))   # (n, nx)
    gy = np.exp(-((ys[None, :] - p[:, 1, None]) ** 2) / (2 * sigma_m ** 2))   # (n, ny)
    norm = 1.0 / (2 * np.pi * sigma_m ** 2) if normaliser == "2d" else 1.0 / (np.sqrt(2 * np.pi) * sigma_m)
    return norm * (gy.T @ gx)


def occupancy_mse(*, truth: np.ndarray, predicted: np.ndarray) -> float:
    """Mean over cells of (pi_true - pi_pred)^2."""
    t, p = np.asarray(truth, dtype=float), np.asarray(predicted, dtype=float)
    if t.shape != p.shape or t.size == 0:
        raise InputError(f"truth and predicted must be non-empty maps of one shape, "
                         f"got {t.shape} and {p.shape}")
    return float(np.mean((t - p) ** 2))


def local_density(*, at_xy, agents_xy, lam: float = 1.0) -> np.ndarray | float:
    """rho_j (1/m^2) at query points ``at_xy`` ((2,) or (k, 2)) from the agents (n, 2).

    For a query point j, d_i is the distance of agent i to its nearest neighbour among the other
    agents and x_j. Fewer than one agent gives 0.
    """
    if not lam > 0:
        raise InputError(f"lam must be > 0, got {lam}")
    single = np.ndim(at_xy) == 1
    q = _points(np.reshape(at_xy, (-1, 2)), "at_xy")
    p = _points(agents_xy, "agents_xy")
    out = np.zeros(len(q))
    if len(p) == 0:
        return float(out[0]) if single else out
    tree = cKDTree(p)
    nn_agents = tree.query(p, k=2)[0][:, 1] if len(p) > 1 else np.full(1, np.inf)
    for j, xj in enumerate(q):
        d_to_j = np.hypot(*(p - xj).T)
        d_nn = np.minimum(nn_agents, d_to_j)
        s = lam * d_nn
        ok = s > 0   # an agent exactly at x_j has no defined scale; it is left out
        out[j] = np.sum(np.exp(-d_to_j[ok] ** 2 / (2 * s[ok] ** 2)) / s[ok] ** 2) / (2 * np.pi)
    return float(out[0]) if single else out
