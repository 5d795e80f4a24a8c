"""Robot controllers: ``act(observation) -> velocity`` (D4.3 §3.5.2's three navigation techniques).

The robot is holonomic: its command is a velocity v (m/s, 2-vector). Kinematic limits are
‖v‖ ≤ v_max and ‖v − v_c‖ ≤ a_max Δt per step (the episode runner enforces both with
:func:`limit_velocity` whatever a controller returns, as the robot's drive would).

- :class:`StraightToGoal`, the baseline: v_max towards the current waypoint, ignoring the crowd.
- :class:`DynamicWindow` (DWA, Fox et al. 1997, holonomic form): candidates in the dynamic window
  (velocities reachable within one step); the crowd is a set of *static* disks at their current
  positions; each candidate's direction is cast as a ray of the robot's disk to find its free
  distance d (capped at d_cap = 3 m) and it is scored G(v) = α·heading + β·clearance + γ·velocity,
  heading = 1 − |angle(goal − x, v)|/π, clearance = d/d_cap, velocity = v·v̂_pref/v_max, each on a
  fixed scale (min-max normalisation over the window froze the robot in front of obstacles);
  admissible: the robot can still stop before the first collision, ‖v‖ ≤ sqrt(2 a_max d).
  No admissible candidate → brake. A person already in contact only blocks motion towards them.
- :class:`ReciprocalVelocityObstacle` (RVO, van den Berg et al. 2008, sampling form): the crowd is
  predicted at constant velocity; the admissible candidates v' (the dynamic window, as in the
  RVO paper's AV_i) are scored
  penalty(v') = w / tc(v') + ‖v' − v_pref‖ where tc is the time to the first collision of the
  robot moving with 2v' − v_c (reciprocal: each side takes half) against a person moving with
  v_j (a person slower than 0.1 m/s is a static obstacle);
  ``reciprocal=False`` is the plain velocity obstacle (robot moving with v'). Walls and
  pillars are static velocity obstacles (own weight and horizon). Collisions beyond the horizon
  are ignored.

Every controller is a small frozen dataclass without state, so an episode is a pure function of
its seed, and controllers travel to worker processes.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass

import numpy as np

from crowdkit.errors import InputError


@dataclass(frozen=True, eq=False)
class Observation:
    """What the robot knows at time t (SI units). People positions are the nearest images to
    the robot on a torus; ``segments`` are the static obstacles' edges [x0, y0, x1, y1]."""

    t_s: float
    dt_s: float
    position: np.ndarray  # (2,)
    velocity: np.ndarray  # (2,)
    goal: np.ndarray  # (2,) current waypoint
    is_final_goal: bool
    radius_m: float
    max_speed_mps: float
    max_accel_mps2: float
    people_xy: np.ndarray  # (n, 2)
    people_v: np.ndarray  # (n, 2)
    people_radius_m: np.ndarray  # (n,)
    segments: np.ndarray  # (k, 4)


class Controller(abc.ABC):
    """Interface of a robot controller: a ``name`` and ``act(obs) -> velocity (2,)`` in m/s."""

    name: str = "controller"

    @abc.abstractmethod
    def act(self, obs: Observation) -> np.ndarray:
        """The commanded velocity for the next Δt."""


def limit_velocity(v_cmd, *, v_current, max_speed_mps: float, max_accel_mps2: float,
                   dt_s: float) -> np.ndarray:
    """Clamp ‖v − v_c‖ ≤ a_max Δt, then ‖v‖ ≤ v_max; a non-finite command means "brake"."""
    v_cmd = np.asarray(v_cmd, dtype=np.float64).reshape(2)
    vc = np.asarray(v_current, dtype=np.float64).reshape(2)
    if not np.isfinite(v_cmd).all():
        v_cmd = np.zeros(2)
    dv = v_cmd - vc
    n = np.hypot(*dv)
    lim = max_accel_mps2 * dt_s
    if n > lim:
        dv *= lim / n
    v = vc + dv
    s = np.hypot(*v)
    return v * (max_speed_mps / s) if s > max_speed_mps else v


def preferred_velocity(obs: Observation) -> np.ndarray:
    """v_max towards the waypoint; at the final goal, slow down to stop on it (v² ≤ 2 a_max d)."""
    d = obs.goal - obs.position
    dist = float(np.hypot(*d))
    if dist < 1e-9:
        return np.zeros(2)
    speed = obs.max_speed_mps
    if obs.is_final_goal:
        speed = min(speed, np.sqrt(2 * obs.max_accel_mps2 * dist))
    return d / dist * speed


@dataclass(frozen=True, eq=False)
class StraightToGoal(Controller):
    """Baseline: full speed towards the goal, blind to the crowd."""

    name: str = "straight"

    def act(self, obs: Observation) -> np.ndarray:
        return preferred_velocity(obs)


def _window(obs: Observation, n_speed: int, n_angle: int) -> np.ndarray:
    """Velocities reachable in one step: a disk of radius a_max Δt around v_c (plus v_c),
    clipped to ‖v‖ ≤ v_max."""
    r = obs.max_accel_mps2 * obs.dt_s
    rad = r * np.arange(1, n_speed + 1) / n_speed
    ang = np.arange(n_angle) * (2 * np.pi / n_angle)
    c = obs.velocity + np.column_stack([np.outer(rad, np.cos(ang)).ravel(),
                                        np.outer(rad, np.sin(ang)).ravel()])
    c = np.vstack([obs.velocity, c])
    s = np.hypot(c[:, 0], c[:, 1])
    over = s > obs.max_speed_mps
    c[over] *= (obs.max_speed_mps / s[over])[:, None]
    return c


def _seg_dist(p: np.ndarray, segs: np.ndarray) -> np.ndarray:
    """Distance from points p (..., 2) to segments (k, 4) → (..., k)."""
    a, b = segs[:, :2], segs[:, 2:]
    ab = b - a
    L2 = np.maximum(np.einsum("kd,kd->k", ab, ab), 1e-12)
    ap = p[..., None, :] - a
    s = np.clip(np.einsum("...kd,kd->...k", ap, ab) / L2, 0.0, 1.0)
    q = a + s[..., None] * ab
    return np.hypot(p[..., None, 0] - q[..., 0], p[..., None, 1] - q[..., 1])


def _nearby(obs: Observation, range_m: float):
    d = np.hypot(*(obs.people_xy - obs.position).T) if len(obs.people_xy) else np.zeros(0)
    k = d < range_m
    return obs.people_xy[k], obs.people_v[k], obs.people_radius_m[k]


@dataclass(frozen=True, eq=False)
class DynamicWindow(Controller):
    """DWA with the crowd as static obstacles at their current positions (see module doc)."""

    name: str = "dwa"
    heading_weight: float = 1.0
    clearance_weight: float = 0.5
    velocity_weight: float = 1.0
    clearance_cap_m: float = 3.0
    ray_step_m: float = 0.1
    margin_m: float = 0.05
    range_m: float = 4.0  # only people within d_cap + radii can block a ray
    n_speed: int = 3
    n_angle: int = 16

    def act(self, obs: Observation) -> np.ndarray:
        cand = _window(obs, self.n_speed, self.n_angle)  # (C, 2)
        speed = np.hypot(cand[:, 0], cand[:, 1])
        vpref = preferred_velocity(obs)
        fallback = vpref if np.hypot(*vpref) > 1e-9 else np.array([1.0, 0.0])
        u = np.where(speed[:, None] > 1e-6, cand / np.maximum(speed, 1e-300)[:, None],
                     fallback / np.hypot(*fallback))
        # free distance along each candidate's direction: the first blocked point of the ray
        steps = np.arange(1, int(round(self.clearance_cap_m / self.ray_step_m)) + 1) * self.ray_step_m
        path = obs.position + u[:, None, :] * steps[None, :, None]  # (C, K, 2)
        xy, _, pr = _nearby(obs, self.range_m)
        hit = np.zeros(path.shape[:2], dtype=bool)
        parts = []
        if len(xy):
            d = np.hypot(path[:, :, None, 0] - xy[:, 0], path[:, :, None, 1] - xy[:, 1]) \
                - (pr + obs.radius_m)
            parts.append((d, np.hypot(*(xy - obs.position).T) - pr - obs.radius_m))
        if len(obs.segments):
            parts.append((_seg_dist(path, obs.segments) - obs.radius_m,
                          _seg_dist(obs.position, obs.segments) - obs.radius_m))
        for d, d0 in parts:
            # an obstacle already closer than the margin only blocks motion that gets closer still,
            # so the robot can back out of a contact instead of freezing
            hit |= ((d < self.margin_m) & (d < d0 - 1e-9)).any(axis=2)
        first = np.where(hit.any(axis=1), hit.argmax(axis=1), len(steps))
        free = np.concatenate([[0.0], steps])[first]  # last free distance, ≤ cap
        # admissible: the robot can still stop within the free distance
        ok = speed <= np.sqrt(2 * obs.max_accel_mps2 * free) + 1e-9
        if not ok.any():
            return np.zeros(2)  # brake: the runner applies the deceleration limit
        to_goal = obs.goal - obs.position
        err = np.abs((np.arctan2(u[:, 1], u[:, 0]) - np.arctan2(to_goal[1], to_goal[0]) + np.pi)
                     % (2 * np.pi) - np.pi)
        heading = 1.0 - err / np.pi
        velocity = cand @ (vpref / max(np.hypot(*vpref), 1e-9))
        # each term on a fixed scale (not min-max over the window, which would magnify the
        # tiny differences between the slow candidates of a stopped robot)
        g = (self.heading_weight * heading + self.clearance_weight * free / self.clearance_cap_m
             + self.velocity_weight * velocity / obs.max_speed_mps)[ok]
        return cand[ok][int(np.argmax(g))]


def _time_to_collision(p, w, r) -> np.ndarray:
    """Earliest t ≥ 0 with ‖p + w t‖ < r (relative position p, relative velocity w, radius r),
    broadcast over leading axes; +inf if never; 0 if overlapping and not separating."""
    a = np.einsum("...d,...d->...", w, w)
    b = np.einsum("...d,...d->...", p, w)
    c = np.einsum("...d,...d->...", p, p) - r * r
    disc = b * b - a * c
    with np.errstate(invalid="ignore", divide="ignore"):
        t = (-b - np.sqrt(np.maximum(disc, 0.0))) / np.maximum(a, 1e-12)
    t = np.where((disc > 0) & (t >= 0) & (a > 1e-12), t, np.inf)
    return np.where(c < 0, np.where(b < 0, 0.0, np.inf), t)


def _time_to_segments(pos, v, radius, segs, ts) -> np.ndarray:
    """Earliest sampled time of ``ts`` at which the disk moving with v (C, 2) touches a segment."""
    if len(segs) == 0:
        return np.full(len(v), np.inf)
    path = pos + v[:, None, :] * ts[None, :, None]
    hit = _seg_dist(path, segs).min(axis=-1) < radius
    return np.where(hit.any(axis=1), ts[hit.argmax(axis=1)], np.inf)


@dataclass(frozen=True, eq=False)
class ReciprocalVelocityObstacle(Controller):
    """RVO by sampling, with constant-velocity prediction of the crowd (see module doc)."""

    name: str = "rvo"
    reciprocal: bool = True
    horizon_s: float = 2.0
    collision_weight: float = 0.2  # w (m/s · s): trades 1/tc against ‖v' − v_pref‖
    moving_mps: float = 0.1
    obstacle_horizon_s: float = 3.0
    obstacle_weight: float = 1.0  # static obstacles: no reciprocity, so more caution is cheap
    margin_m: float = 0.05
    range_m: float = 3.0
    n_speed: int = 3
    n_angle: int = 16

    def act(self, obs: Observation) -> np.ndarray:
        vpref = preferred_velocity(obs)
        # admissible velocities: the dynamic window, plus v_pref brought into it
        cand = np.vstack([_window(obs, self.n_speed, self.n_angle),
                          limit_velocity(vpref, v_current=obs.velocity,
                                         max_speed_mps=obs.max_speed_mps,
                                         max_accel_mps2=obs.max_accel_mps2, dt_s=obs.dt_s)])
        xy, pv, pr = _nearby(obs, self.range_m)
        tc = np.full(len(cand), np.inf)  # moving people
        ts_static = np.full(len(cand), np.inf)  # standing people: static obstacles
        if len(xy):
            rel_p = xy - obs.position  # (n, 2)
            moving = np.hypot(pv[:, 0], pv[:, 1]) > self.moving_mps
            # reciprocity only with people who move: a standing person will not take half
            vr = 2 * cand - obs.velocity if self.reciprocal else cand
            vr = np.where(moving[None, :, None], vr[:, None, :], cand[:, None, :])  # (C, n, 2)
            t = _time_to_collision(-rel_p[None], vr - pv[None],
                                   pr[None] + obs.radius_m + self.margin_m)
            if moving.any():
                tc = t[:, moving].min(axis=1)
            if (~moving).any():
                ts_static = t[:, ~moving].min(axis=1)
        ts = np.arange(1, int(round(self.obstacle_horizon_s / 0.1)) + 1) * 0.1
        to = np.minimum(ts_static, _time_to_segments(obs.position, cand, obs.radius_m + self.margin_m,
                                                     obs.segments, ts))
        with np.errstate(divide="ignore"):
            pen = np.where(tc <= self.horizon_s, self.collision_weight / tc, 0.0)
            pen = pen + np.where(to <= self.obstacle_horizon_s, self.obstacle_weight / to, 0.0)
        pen = pen + np.hypot(*(cand - vpref).T)
        return cand[int(np.argmin(pen))]


CONTROLLERS = {"straight": StraightToGoal, "dwa": DynamicWindow, "rvo": ReciprocalVelocityObstacle}


def make_controller(name: str, **params) -> Controller:
    """A controller by name ("straight", "dwa", "rvo") with its parameters."""
    if name not in CONTROLLERS:
        raise InputError(f"unknown controller {name!r}; known: {sorted(CONTROLLERS)}")
    try:
        return CONTROLLERS[name](**params)
    except TypeError as exc:
        raise InputError(f"invalid parameters for controller {name!r}: {exc}") from None
