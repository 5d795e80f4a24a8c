"""DWA, the dynamic window approach (Fox, Burgard & Thrun 1997, IEEE RAM 4(1), holonomic form),
with the people predicted at constant velocity.

Candidates: the dynamic window, the velocities reachable within one step (a disk of radius
a_max Δt around v_c, cut to ‖v‖ ≤ v_max); when that disk covers the whole speed disk
(a_max Δt ≥ 2 v_max), polar samples of the speed disk itself. Each candidate is rolled out for
H_p = ``people_horizon_s`` against the people (``predict=False``: static disks, the original DWA)
and for H_w = ``horizon_s`` against walls and pillars; with t_p, t_w its times to the first
contact (an obstacle already within the margin counts only when the motion closes in on it), it
scores G(v) = α·heading + β·clearance + γ·velocity: heading = 1 − |angle(g − x, v)|/π,
clearance = min(min(t_p, H_p)/H_p, min(t_w, H_w)/H_w), velocity = v·v̂_pref/v_max.
Admissible: no contact within the next step, and the robot can stop before the contact (one step
at v, then braking: ‖v‖ ≤ 2 a_max (t_free − Δt)); walls and pillars are hard (a contact there
is certain, people react). Without an admissible candidate: the one that touches a person latest
among those admissible for the walls, else the one that reaches a wall latest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from crowdkit.challenge.controllers._kernels import dwa_hit_times, wall_times
from crowdkit.challenge.controllers.base import (
    Controller,
    Observation,
    obstacle_segments,
    people_within,
    polar_samples,
    preferred_velocity,
)


def _window(obs: Observation, n_speed: int, n_angle: int) -> np.ndarray:
    """The candidate velocities of the module docstring (the first row is v_c, or 0)."""
    r = obs.max_accel_mps2 * obs.dt_s
    if r >= 2 * obs.max_speed_mps:  # the whole speed disk is reachable at once
        grid = polar_samples(float(obs.max_speed_mps), n_speed, n_angle)
        centre = np.zeros(2)
    else:
        grid = polar_samples(float(r), n_speed, n_angle)
        centre = obs.velocity
    return _window_of(grid, centre, float(obs.max_speed_mps))


@njit(cache=True)
def _window_of(grid, centre, vmax):
    """The candidates centre, centre + grid rows, each cut to ‖v‖ ≤ v_max."""
    c = np.empty((grid.shape[0] + 1, 2))
    c[0, 0] = centre[0]
    c[0, 1] = centre[1]
    for k in range(grid.shape[0]):
        c[k + 1, 0] = centre[0] + grid[k, 0]
        c[k + 1, 1] = centre[1] + grid[k, 1]
    for k in range(c.shape[0]):
        s = np.hypot(c[k, 0], c[k, 1])
        if s > vmax:
            f = vmax / s
            c[k, 0] *= f
            c[k, 1] *= f
    return c


@dataclass(frozen=True, kw_only=True, eq=False)
class DynamicWindow(Controller):
    """DWA with constant-velocity prediction of the crowd (module docstring)."""

    name: str = "dwa"
    heading_weight: float = 1.0
    clearance_weight: float = 1.0
    velocity_weight: float = 1.0
    horizon_s: float = 3.0  # H_w, walls and pillars (shorter: stuck head-on at a pillar)
    people_horizon_s: float = 1.5  # H_p; held-out seeds (docs/challenge.md): 3 s froze it
    step_s: float = 0.1
    margin_m: float = 0.01  # below the crowd's 2 cm passing gap (docs/challenge.md)
    range_m: float = 6.0
    predict: bool = True
    n_speed: int = 4
    n_angle: int = 24

    def act(self, obs: Observation) -> np.ndarray:
        cand = _window(obs, self.n_speed, self.n_angle)  # (C, 2)
        speed = np.hypot(cand[:, 0], cand[:, 1])
        ts = np.arange(1, int(round(self.people_horizon_s / self.step_s)) + 1) * self.step_s
        xy, pv, pr = people_within(obs, self.range_m)
        t_people = dwa_hit_times(np.ascontiguousarray(cand), obs.position, np.ascontiguousarray(xy),
                                 np.ascontiguousarray(pv if self.predict else np.zeros_like(pv)),
                                 np.ascontiguousarray(pr, np.float64), float(obs.radius_m),
                                 np.zeros((0, 4)), ts, float(self.margin_m))
        # it moves with v for one step, then brakes: v Δt + v²/(2 a_max) ≤ v t_free, with
        # t_free = t_people − step_s the last sampled time still free
        if np.isinf(obs.max_accel_mps2):
            stop_ok = np.ones(len(cand), dtype=bool)
        else:
            stop_ok = speed <= 2 * obs.max_accel_mps2 * np.maximum(
                t_people - self.step_s - obs.dt_s, 0.0) + 1e-9
        # walls and pillars apart (a contact there is certain, people react): the exact time to
        # the margin of the edge approached, and Fox et al.'s admissibility, v ≤ √(2 dist a_max)
        # along the path (one step at v, then braking)
        t_wall, _ = wall_times(np.ascontiguousarray(cand), obs.position,
                               float(obs.radius_m + self.margin_m), obstacle_segments(obs))
        ok_wall = t_wall > obs.dt_s + 1e-9
        if not np.isinf(obs.max_accel_mps2):
            ok_wall &= speed <= 2 * obs.max_accel_mps2 * np.maximum(t_wall - obs.dt_s, 0.0) + 1e-9
        ok = ok_wall & (t_people > obs.dt_s + 1e-9) & stop_ok
        if not ok.any():  # touches a person latest, keeping off the walls first
            if ok_wall.any():
                return cand[int(np.argmax(np.where(ok_wall, t_people, -np.inf) - 1e-3 * speed))]
            return cand[np.lexsort((speed, -t_people, -t_wall))[0]]  # the wall latest
        vpref = preferred_velocity(obs)
        to_goal = obs.goal - obs.position
        u = np.where(speed[:, None] > 1e-6, cand / np.maximum(speed, 1e-300)[:, None],
                     to_goal / max(np.hypot(*to_goal), 1e-9))
        err = np.abs((np.arctan2(u[:, 1], u[:, 0]) - np.arctan2(to_goal[1], to_goal[0]) + np.pi)
                     % (2 * np.pi) - np.pi)
        heading = np.where(speed > 1e-6, 1.0 - err / np.pi, 0.5)
        velocity = cand @ (vpref / max(np.hypot(*vpref), 1e-9))
        clearance = np.minimum(np.minimum(t_people, self.people_horizon_s) / self.people_horizon_s,
                               np.minimum(t_wall, self.horizon_s) / self.horizon_s)
        g = (self.heading_weight * heading + self.clearance_weight * clearance
             + self.velocity_weight * velocity / obs.max_speed_mps)[ok]
        return cand[ok][int(np.argmax(g))]
