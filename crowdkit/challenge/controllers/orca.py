"""ORCA, optimal reciprocal collision avoidance (van den Berg, Guy, Lin & Manocha 2011, ISRR),
the robot's side of the simulator's linear program (:mod:`crowdkit.sim.costs.orca`).

CrowdNav's settings (Chen et al. 2019, ``crowd_sim/envs/policy/orca.py``): neighbours within
10 m, at most the 10 nearest, time horizon τ = 5 s, every radius + 0.01 m. Walls and pillars,
which CrowdNav and UMANS ignore, enter as in RVO2 (the obstacle edges' lines with their own
horizon τ_O = ``obstacle_horizon_s``, RVO2's timeHorizonObst; hard in the fallback, where only
people's lines may be violated). With a finite acceleration (a_max Δt < 2 v_max) the program
runs over the velocities the drive reaches in the step, ‖v − v_c‖ ≤ a_max Δt (and û·v ≤ v_max,
û the direction of v_c), not over the whole speed disk (``reachable_only=False``: RVO2's
program; CrowdNav's holonomic robot, a_max = ∞, is the same either way). CrowdNav's robot
slows down within 1 m of its goal (v_pref = g − x): ``goal_slowdown_m=1``; 0 keeps full speed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from crowdkit.challenge.controllers.base import (
    Controller,
    Observation,
    obstacle_segments,
    preferred_velocity,
)
from crowdkit.geometry import obstacle_vertices
from crowdkit.sim.costs.orca import agent_lines, solve_orca_hard


@dataclass(frozen=True, kw_only=True, eq=False)
class OptimalReciprocal(Controller):
    """ORCA's linear program for the robot, CrowdNav's settings (module docstring)."""

    name: str = "orca"
    neighbor_dist_m: float = 10.0
    max_neighbors: int = 10
    time_horizon_s: float = 5.0
    radius_buffer_m: float = 0.01  # added to every radius (CrowdNav: 0.01 + safety_space 0)
    obstacle_horizon_s: float = 2.0  # RVO2's timeHorizonObst τ_O (0: walls ignored, as CrowdNav)
    reachable_only: bool = True  # the program over |v − v_c| ≤ a_max Δt (False: RVO2's speed disk)
    goal_slowdown_m: float = 0.0  # L: v_pref = v_max d / L within L of the goal (CrowdNav: 1 m)

    def act(self, obs: Observation) -> np.ndarray:
        ov = obs.obstacles if obs.obstacles is not None else \
            obstacle_vertices(list(obstacle_segments(obs).reshape(-1, 2, 2)))
        reach = obs.max_accel_mps2 * obs.dt_s
        return _orca_command(
            preferred_velocity(obs, self.goal_slowdown_m), obs.position, obs.velocity,
            obs.people_xy, obs.people_v,
            obs.people_radius_m, float(obs.radius_m), float(obs.max_speed_mps), float(obs.dt_s),
            float(self.neighbor_dist_m), int(self.max_neighbors), float(self.time_horizon_s),
            float(self.radius_buffer_m), float(self.obstacle_horizon_s),
            bool(self.reachable_only and reach < 2 * obs.max_speed_mps), float(reach), ov.point,
            ov.next, ov.prev, ov.unit_dir, ov.convex)


@njit(cache=True)
def _orca_command(vpref, position, vc, people_xy, people_v, people_r, radius, vmax, dt,
                  neighbor_dist, max_neighbors, horizon, buffer, obstacle_horizon, in_reach, reach,
                  opt, onext, oprev, odir, oconvex):
    """:class:`OptimalReciprocal`'s command: the simulator's ORCA lines of the robot (agent 0)
    and its ``max_neighbors`` nearest people within ``neighbor_dist`` (nearest first, ties in
    order), then the linear program over the speed disk or, ``in_reach``, over the velocities
    the drive reaches in the step (see the class)."""
    m_all = people_xy.shape[0]
    d = np.empty(m_all)
    near = np.empty(m_all, dtype=np.int64)
    c = 0
    for k in range(m_all):
        d[k] = np.hypot(people_xy[k, 0] - position[0], people_xy[k, 1] - position[1])
        if d[k] < neighbor_dist:
            near[c] = k
            c += 1
    near = near[:c]
    keep = near[np.argsort(d[near], kind="mergesort")[:max_neighbors]]
    n = keep.shape[0]
    m = opt.shape[0]
    pos = np.empty((1, 2))
    pos[0, 0] = position[0]
    pos[0, 1] = position[1]
    vel = np.empty((n + 1, 2))
    rad = np.empty(n + 1)
    rel = np.empty((n, 2))
    vel[0, 0] = vc[0]
    vel[0, 1] = vc[1]
    rad[0] = radius + buffer
    for q in range(n):
        vel[q + 1, 0] = people_v[keep[q], 0]
        vel[q + 1, 1] = people_v[keep[q], 1]
        rad[q + 1] = people_r[keep[q]] + buffer
        rel[q, 0] = people_xy[keep[q], 0] - position[0]
        rel[q, 1] = people_xy[keep[q], 1] - position[1]
    indptr = np.full(n + 2, n, dtype=np.int64)
    indptr[0] = 0
    lines = np.empty((n + m + 1, 4))
    keys = np.empty(n + m + 1)
    # row 0 is kept for the speed line of the reachable program
    n_o, cnt = agent_lines(0, pos, vel, rad, np.array([vmax]), indptr,
                           np.arange(1, n + 1), rel, np.inf, horizon, dt, False,
                           obstacle_horizon, opt, onext, oprev, odir, oconvex, lines[1:],
                           keys[1:], np.empty(max(m, 1), np.int64), np.empty(max(m, 1)))
    out = np.empty(2)
    if cnt == 0:
        out[0] = vpref[0]
        out[1] = vpref[1]
        return out
    if not in_reach:
        out[0], out[1] = solve_orca_hard(lines[1:cnt + 1], keys[1:cnt + 1], n_o, vmax, vpref[0],
                                         vpref[1], np.empty((cnt, 4)))
        return out
    # the program in w = v − v_c over |w| ≤ a_max Δt, with ‖v‖ ≤ v_max as the hard line
    # û·v ≤ v_max (û: v_c's direction, else v_pref's, else +x)
    if np.hypot(vc[0], vc[1]) > 1e-9:
        ux, uy = vc[0], vc[1]
    elif np.hypot(vpref[0], vpref[1]) > 1e-9:
        ux, uy = vpref[0], vpref[1]
    else:
        ux, uy = 1.0, 0.0
    un = np.hypot(ux, uy)
    ux = ux / un
    uy = uy / un
    lines[0, 0] = vmax * ux
    lines[0, 1] = vmax * uy
    lines[0, 2] = -uy
    lines[0, 3] = ux
    keys[0] = 0.0
    for q in range(cnt + 1):
        lines[q, 0] -= vc[0]
        lines[q, 1] -= vc[1]
    wx, wy = solve_orca_hard(lines[:cnt + 1], keys[:cnt + 1], n_o + 1, reach, vpref[0] - vc[0],
                             vpref[1] - vc[1], np.empty((cnt + 1, 4)))
    out[0] = vc[0] + wx
    out[1] = vc[1] + wy
    return out
