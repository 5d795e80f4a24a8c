"""Local crowd density at query points (OpenTraj's indicator, used to bin robot-frames).

rho_j = 1/(2 pi) sum_i (lambda d_i)^-2 exp(-|x_j - x_i|^2 / (2 (lambda d_i)^2)) in 1/m^2,
lambda = 1, d_i the distance from agent i to its nearest neighbour (OpenTraj
``toolkit/indicators/crowd_density.py``). Choice: the query point (the robot, which replaced a
pedestrian) counts as a neighbour for d_i but is not itself a term of the sum.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from crowdkit.errors import InputError
from crowdkit.geometry import as_points

__all__ = ["local_density"]


def local_density(*, at_xy, agents_xy, lam: float = 1.0) -> np.ndarray | float:
    """rho_j (1/m^2) at query points ``at_xy`` ((2,) or (k, 2)) from the agents (n, 2).

    For a query point j, d_i is the distance of agent i to its nearest neighbour among the other
    agents and x_j. Fewer than one agent gives 0.
    """
    if not lam > 0:
        raise InputError(f"lam must be > 0, got {lam}")
    single = np.ndim(at_xy) == 1
    q = as_points(np.reshape(at_xy, (-1, 2)), "at_xy")
    p = as_points(agents_xy, "agents_xy")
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
