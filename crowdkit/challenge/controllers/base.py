"""The controller interface: ``act(observation) -> velocity``, and what every controller shares.

The robot is holonomic: its command is a velocity v (m/s, 2-vector). Kinematic limits are
‖v‖ ≤ v_max and ‖v − v_c‖ ≤ a_max Δt per step: the episode runner enforces both with
:func:`limit_velocity` whatever a controller returns, as the robot's drive would; a_max = ∞ is
CrowdNav's holonomic robot, which takes any velocity of the disk at once.

A controller is a frozen keyword-only dataclass (its parameters, SI units in their names) with
a ``name`` and :meth:`Controller.act`; it holds no state, so an episode is a pure function of its
seed and controllers travel to worker processes. Helpers for writing one: the preferred velocity
towards the waypoint (:func:`preferred_velocity`), polar samples of a speed disk
(:func:`polar_samples`), the people within a range (:func:`people_within`) and the obstacle
edges (:func:`obstacle_segments`).
"""

from __future__ import annotations

import abc
import functools
import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from crowdkit.geometry import ObstacleVertices


@dataclass(frozen=True, eq=False)
class Observation:
    """What the robot knows at time t (SI units). People positions are the nearest images to
    the robot on a torus; ``segments`` are the static obstacles' edges [x0, y0, x1, y1] and
    ``obstacles`` their polygons (for ORCA; None: each segment is a two-sided obstacle)."""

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
    obstacles: ObstacleVertices | None = None  # the polygons of ``segments`` (None: segments)


class Controller(abc.ABC):
    """Interface of a robot controller: a ``name`` and ``act(obs) -> velocity (2,)`` in m/s."""

    name: str = "controller"

    @abc.abstractmethod
    def act(self, obs: Observation) -> np.ndarray:
        """The commanded velocity for the next Δt (m/s); non-finite means "brake"."""


def limit_velocity(v_cmd, *, v_current, max_speed_mps: float, max_accel_mps2: float,
                   dt_s: float) -> np.ndarray:
    """Clamp ‖v − v_c‖ ≤ a_max Δt, then ‖v‖ ≤ v_max; a non-finite command means "brake"."""
    v_cmd = np.asarray(v_cmd, dtype=np.float64).reshape(2)
    vc = np.asarray(v_current, dtype=np.float64).reshape(2)
    return _limit(v_cmd[0], v_cmd[1], vc[0], vc[1], float(max_speed_mps), float(max_accel_mps2),
                  float(dt_s))


@njit(cache=True)
def _limit(vx, vy, cx, cy, vmax, amax, dt):
    """:func:`limit_velocity` on scalars."""
    if not (math.isfinite(vx) and math.isfinite(vy)):
        vx = 0.0
        vy = 0.0
    dx = vx - cx
    dy = vy - cy
    n = np.hypot(dx, dy)
    lim = amax * dt
    if n > lim:
        f = lim / n
        dx *= f
        dy *= f
    v = np.empty(2)
    v[0] = cx + dx
    v[1] = cy + dy
    s = np.hypot(v[0], v[1])
    if s > vmax:
        f = vmax / s
        v[0] *= f
        v[1] *= f
    return v


def preferred_velocity(obs: Observation, slowdown_m: float = 0.0) -> np.ndarray:
    """v_max towards the waypoint; at the final goal, slow down to stop on it (v² ≤ 2 a_max d)
    and, with ``slowdown_m`` L > 0, to v_max d / L within L of it (CrowdNav's ORCA: L = 1 m)."""
    return _preferred(obs.goal, obs.position, float(obs.max_speed_mps),
                      float(obs.max_accel_mps2), bool(obs.is_final_goal), float(slowdown_m))


@njit(cache=True)
def _preferred(goal, position, vmax, amax, final, slowdown):
    """:func:`preferred_velocity` on arrays."""
    dx = goal[0] - position[0]
    dy = goal[1] - position[1]
    out = np.zeros(2)
    dist = np.hypot(dx, dy)
    if dist < 1e-9:
        return out
    speed = vmax
    if final:
        speed = min(speed, np.sqrt(2 * amax * dist))
        if slowdown > 0.0:
            speed = min(speed, vmax * dist / slowdown)
    out[0] = dx / dist * speed
    out[1] = dy / dist * speed
    return out


@functools.lru_cache(maxsize=64)
def polar_samples(radius: float, n_speed: int, n_angle: int) -> np.ndarray:
    """Polar samples of the disk of ``radius`` (m/s): rings radius·k/n_speed, k = 1..n_speed, each
    at angles 2π i/n_angle, ring by ring → (n_speed·n_angle, 2), read-only (built once per
    parameters: it depends on nothing else)."""
    rad = radius * np.arange(1, n_speed + 1) / n_speed
    ang = np.arange(n_angle) * (2 * np.pi / n_angle)
    out = np.column_stack([np.outer(rad, np.cos(ang)).ravel(), np.outer(rad, np.sin(ang)).ravel()])
    out.flags.writeable = False
    return out


def people_within(obs: Observation, range_m: float):
    """The people closer than ``range_m`` centre to centre: positions, velocities, radii."""
    return _within(obs.people_xy, obs.people_v, obs.people_radius_m, obs.position, float(range_m))


@njit(cache=True)
def _within(xy, v, r, position, range_m):
    keep = np.empty(xy.shape[0], dtype=np.int64)
    m = 0
    for k in range(xy.shape[0]):
        if np.hypot(xy[k, 0] - position[0], xy[k, 1] - position[1]) < range_m:
            keep[m] = k
            m += 1
    keep = keep[:m]
    return xy[keep], v[keep], r[keep]


def obstacle_segments(obs: Observation) -> np.ndarray:
    """The obstacle edges of ``obs`` as a contiguous (k, 4) float64 array [x0, y0, x1, y1] (m)."""
    return np.ascontiguousarray(obs.segments, dtype=np.float64).reshape(-1, 4)
