"""RVO, reciprocal velocity obstacles (van den Berg, Lin & Manocha 2008, ICRA), sampling form,
with the people predicted at constant velocity.

Candidates v': polar samples of the speed disk plus 0, v_c and v_pref. The drive reaches v' only
gradually (‖Δv‖ ≤ a_max Δt per step), so every time to collision is taken along the path the
drive follows to v' (stepwise, then straight; ``follow_drive=False``: as if at v' at once), and
the command is that path's velocity after this step. Penalty(v') = w / t_c(v') + ‖v' − v_pref‖,
t_c the time to the first collision of the robot moving with 2v' − v_c (reciprocal: each side
takes half; ``reciprocal=False``: the plain velocity obstacle) against a person moving with v_j
(slower than ``moving_mps``: a static obstacle), ignored beyond ``horizon_s``. Walls and pillars
are static velocity obstacles (own weight and horizon, exact time to touch; an edge already
within the margin counts only for motion that closes in on it) and hard: only candidates whose
next velocity can still cancel the approach to the edge they head for are scored (one step at
u = gap / t_w, then braking at a_max); with none, the one that reaches a wall latest. When every
penalty is infinite (already touching, every candidate closes in), the one closing in slowest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from crowdkit.challenge.controllers._kernels import rvo_times
from crowdkit.challenge.controllers.base import (
    Controller,
    Observation,
    obstacle_segments,
    people_within,
    polar_samples,
    preferred_velocity,
)


@dataclass(frozen=True, kw_only=True, eq=False)
class ReciprocalVelocityObstacle(Controller):
    """RVO by sampling, with constant-velocity prediction of the crowd (module docstring)."""

    name: str = "rvo"
    reciprocal: bool = True
    horizon_s: float = 5.0
    collision_weight: float = 0.3  # w (m/s · s): trades 1/tc against ‖v' − v_pref‖
    moving_mps: float = 0.1
    obstacle_horizon_s: float = 3.0
    obstacle_weight: float = 1.0  # static obstacles: no reciprocity, so more caution is cheap
    margin_m: float = 0.01  # below the crowd's 2 cm passing gap (docs/challenge.md)
    range_m: float = 6.0
    n_speed: int = 5
    n_angle: int = 36
    follow_drive: bool = True  # tc along the drive's path to v' (False: as if at v' at once)

    def act(self, obs: Observation) -> np.ndarray:
        vpref = preferred_velocity(obs)
        # candidates: the speed disk, v_c and v_pref; nxt: where the drive gets in this step
        cand = np.vstack([np.zeros(2), obs.velocity, vpref,
                          polar_samples(float(obs.max_speed_mps), self.n_speed, self.n_angle)])
        step = obs.max_accel_mps2 * obs.dt_s
        nxt = _drive_towards(cand, obs.velocity, float(step), float(obs.max_speed_mps))
        xy, pv, pr = people_within(obs, self.range_m)
        moving = np.hypot(pv[:, 0], pv[:, 1]) > self.moving_mps
        # reciprocity only with people who move: a standing person will not take half
        tc, to, tw, gw, closing = rvo_times(
            cand, nxt, obs.velocity, obs.position, np.ascontiguousarray(xy - obs.position),
            np.ascontiguousarray(pv),
            np.ascontiguousarray(pr + obs.radius_m + self.margin_m, np.float64),
            moving, self.reciprocal, obstacle_segments(obs), float(obs.radius_m + self.margin_m),
            float(step) if self.follow_drive else np.inf, float(obs.dt_s), float(self.horizon_s),
            float(self.obstacle_horizon_s))
        return _rvo_choice(cand, nxt, vpref, tc, to, tw, gw, closing, float(self.horizon_s),
                           float(self.collision_weight), float(self.obstacle_horizon_s),
                           float(self.obstacle_weight), float(obs.dt_s),
                           float(obs.max_accel_mps2))


@njit(cache=True, error_model="numpy")  # w / 0 = inf, as numpy's
def _rvo_choice(cand, nxt, vpref, tc, to, tw, gw, closing, horizon, weight, o_horizon, o_weight,
                dt, amax):
    """RVO's command from the candidates' times (see the class): penalty(v') = w/tc (within the
    horizon) + w_o/t_o (within the obstacle horizon) + ‖v' − v_pref‖; walls and pillars are hard,
    so only candidates whose next velocity can still cancel its approach to the edge it heads
    for count, when there are any (closing at u = g/t_w, gap over time to touch: one step at u,
    then braking, u Δt + u²/(2 a_max) ≤ g, i.e. g ≤ 2 a_max t_w (t_w − Δt); a_max = ∞: t_w > Δt;
    people react, walls do not); with none, the one that reaches a wall latest (then the least
    penalty); when every remaining penalty is infinite, the one that closes in slowest. Ties go
    to the first candidate."""
    n = cand.shape[0]
    pen = np.empty(n)
    stop = np.empty(n, dtype=np.bool_)
    for k in range(n):
        p = weight / tc[k] if tc[k] <= horizon else 0.0
        p = p + (o_weight / to[k] if to[k] <= o_horizon else 0.0)
        pen[k] = p + np.hypot(cand[k, 0] - vpref[0], cand[k, 1] - vpref[1])
        ok = tw[k] > dt + 1e-9
        if ok and not math.isinf(amax):
            ok = gw[k] <= 2 * amax * tw[k] * (tw[k] - dt) + 1e-9 or math.isinf(tw[k])
        stop[k] = ok
    best = -1
    if not stop.any():  # no way to stop short of a wall
        best = 0
        for k in range(1, n):
            if tw[k] > tw[best] or (tw[k] == tw[best] and pen[k] < pen[best]):
                best = k
        return nxt[best].copy()
    finite = False
    for k in range(n):
        finite = finite or (stop[k] and math.isfinite(pen[k]))
    key = pen if finite else closing  # every candidate closes in on a contact: the least bad
    for k in range(n):
        if stop[k] and (best < 0 or key[k] < key[best]):
            best = k
    return nxt[best].copy()


@njit(cache=True)
def _drive_towards(cand, vc, step, vmax):
    """Where the drive gets in one step towards each candidate: v_c + Δv·min(1, a_max Δt/‖Δv‖),
    then at most v_max."""
    nxt = np.empty_like(cand)
    for k in range(cand.shape[0]):
        dx = cand[k, 0] - vc[0]
        dy = cand[k, 1] - vc[1]
        f = min(1.0, step / max(np.hypot(dx, dy), 1e-300))
        nx = vc[0] + dx * f
        ny = vc[1] + dy * f
        g = min(1.0, vmax / max(np.hypot(nx, ny), 1e-300))
        nxt[k, 0] = nx * g
        nxt[k, 1] = ny * g
    return nxt
