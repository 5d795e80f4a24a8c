"""The per-step state a policy sees: structure-of-arrays over the active agents, plus neighbours.

Neighbours are stored as CSR: the neighbours of agent i are ``nbr[indptr[i]:indptr[i+1]]`` with
relative positions ``rel[k] = x_j − x_i`` (minimal image in a toric world), so every cost kernel
loops over a short list instead of all pairs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from crowdkit.geometry import ObstacleVertices


@dataclass
class StepContext:
    """Arrays of the active agents (n of them) at the start of a step (SI units)."""

    pos: np.ndarray  # (n, 2) m
    vel: np.ndarray  # (n, 2) m/s, current velocity v_c
    vpref: np.ndarray  # (n, 2) m/s, preferred velocity v_p (0 at the goal)
    goal: np.ndarray  # (n, 2) m
    view: np.ndarray  # (n, 2) unit viewing direction
    rad: np.ndarray  # (n,) m
    pref_speed: np.ndarray  # (n,) m/s
    max_speed: np.ndarray  # (n,) m/s
    max_acc: np.ndarray  # (n,) m/s²
    indptr: np.ndarray  # (n + 1,) int64
    nbr: np.ndarray  # (m,) int64
    rel: np.ndarray  # (m, 2) m
    segs: np.ndarray  # (k, 4) obstacle edges a_x, a_y, b_x, b_y
    dt: float  # s
    rng: np.random.Generator
    tau: float = 0.0  # relaxation time of the policy being evaluated, s
    symmetry_breaking_mps: float = 0.0  # ε of the symmetry-breaking draw (see ``policy``), m/s
    obstacles: ObstacleVertices | None = None  # the polygons of ``segs``, for ORCA's obstacles

    def kernel_args(self) -> tuple:
        """The arrays in the order every numba cost kernel takes them after (sel, cand)."""
        return (self.pos, self.vel, self.vpref, self.rad, self.pref_speed, self.max_speed,
                self.goal, self.view, self.indptr, self.nbr, self.rel, self.segs)
