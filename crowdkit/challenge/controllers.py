"""Robot controllers: ``act(observation) -> velocity`` (D4.3 §3.5.2's navigation techniques and
the field's standard baselines).

The robot is holonomic: its command is a velocity v (m/s, 2-vector). Kinematic limits are
‖v‖ ≤ v_max and ‖v − v_c‖ ≤ a_max Δt per step (the episode runner enforces both with
:func:`limit_velocity` whatever a controller returns, as the robot's drive would); a_max = inf is
CrowdNav's holonomic robot, which takes any velocity of the disk at once.

Candidate velocities (DWA): the dynamic window, velocities reachable within one step (a disk
of radius a_max Δt around v_c, clipped to ‖v‖ ≤ v_max); when that disk covers the whole speed
disk (a_max Δt ≥ 2 v_max), polar samples of the disk ‖v‖ ≤ v_max itself.

- :class:`StraightToGoal`, the baseline: v_max towards the current waypoint, ignoring the crowd.
- :class:`DynamicWindow` (DWA, Fox et al. 1997, holonomic form): each candidate is rolled out for
  ``people_horizon_s`` H_p with the people predicted at **constant velocity** (``predict=False``:
  static disks, the original DWA), and against walls and pillars for ``horizon_s`` H_w; its times
  to the first contact t_p, t_w (an obstacle already closer than the margin only counts when the
  motion gets closer still, so the robot can back out) give the clearance
  min(min(t_p, H_p)/H_p, min(t_w, H_w)/H_w); scored G(v) = α·heading + β·clearance + γ·velocity with
  heading = 1 − |angle(goal − x, v)|/π, velocity = v·v̂_pref/v_max, each on a fixed scale.
  Admissible: no contact within the next step and the robot can stop before the contact
  (moving with v for one step, then braking: ‖v‖ ≤ 2 a_max (t_free − Δt), t_free the last free
  sample) for people; walls and pillars are checked apart, with the exact time to touch, and
  are hard (a contact there is certain, people react). Without an admissible candidate it takes
  the one that touches a person latest among those admissible for the walls, else the one that
  reaches a wall latest.
- :class:`ReciprocalVelocityObstacle` (RVO, van den Berg et al. 2008, sampling form): the crowd
  is predicted at constant velocity; candidates v' are polar samples of the speed disk plus 0,
  v_c and v_pref; the drive reaches v' only gradually (‖Δv‖ ≤ a_max Δt per step), so every time
  to collision is taken along the path the drive follows to v' (stepwise, then straight;
  ``follow_drive=False``: as if the robot moved with v' at once, which scored motions the robot
  could not make and kept it heading into what it meant to avoid), and the command is the
  velocity of that path after this step;
  scored penalty(v') = w / tc(v') + ‖v' − v_pref‖ where tc is the time to the first
  collision of the robot moving with 2v' − v_c (reciprocal: each side takes half) against a
  person moving with v_j (a person slower than 0.1 m/s is a static obstacle), ignored beyond the
  horizon; ``reciprocal=False`` is the plain velocity obstacle. Walls and pillars are static
  velocity obstacles (own weight and horizon, exact time to touch); an edge already within the
  margin counts (t = 0) only for motion that closes in on it, so the robot can slide along or
  leave a wall it touches. Walls and pillars are hard: when the next velocities of some
  candidates can still cancel their approach to the edge they head for (closing at u = g/t_w,
  gap over time to touch: one step at u, then braking at a_max), only those are scored
  (pressed by a person, the robot took a finite wall penalty over an infinite person one and
  drove into the wall); when none can, it takes the one that reaches a wall latest. When every
  candidate has an infinite penalty (the robot already touches someone or something and every
  candidate closes in), it takes the candidate that closes in slowest.
- :class:`OptimalReciprocal` (ORCA, van den Berg et al. 2011): the linear program of
  ``crowdkit.sim``'s ORCA over the robot's neighbours (CrowdNav's settings: neighbour distance
  10 m, at most 10 neighbours, time horizon 5 s, every radius + 0.01 m); walls and pillars, which
  CrowdNav and UMANS ignore, enter as in RVO2 and in the simulator's ORCA people
  (``crowdkit.sim.costs.orca.obstacle_lines``: the obstacle edges with their own horizon
  ``obstacle_horizon_s``, RVO2's timeHorizonObst, 2 s; avoided by the robot alone; hard in the
  LP's fallback, where only people's lines may be violated). With a finite acceleration
  (a_max Δt < 2 v_max) the program runs over the velocities the drive reaches in the step,
  |v − v_c| ≤ a_max Δt (and û·v ≤ v_max, û the direction of v_c), not over the whole speed disk:
  RVO2's v* is often out of reach, and the runner's clamp towards it then violates the very
  half-planes it solved for (``reachable_only=False``: RVO2's program; CrowdNav's holonomic
  robot, a_max = ∞, is the same either way).
- :class:`SocialForce` (Helbing & Molnár 1995, radius-aware exponential form of Helbing, Farkas
  & Vicsek 2000): dv/dt = (v_pref − v)/τ + Σ_j A exp(−g_ij/B) n̂_ij w(φ) + Σ_walls A_w
  exp(−g/B_w) n̂, with g the gap between the bodies and w(φ) = λ + (1 − λ)(1 + cos φ)/2 the
  anisotropy. The command v_c + a Δt is then bounded, per standing person and then per wall or
  pillar edge, to a speed towards it u that the drive can still cancel before contact (one step
  at u, then braking at a_max: u Δt + u²/(2 a_max) ≤ g − margin), within the velocities the
  drive reaches in the step (the change away first): the runner clamps ‖Δv‖ ≤ a_max Δt, so the
  people's pushes and the goal term dilute a short-ranged force, and people pressed the robot
  into walls; a force balance also let the goal term push it into a person standing in its way.

Safety margins (DWA's and RVO's ``margin_m``, 1 cm) stay below the gap that the ORCA crowd
keeps when it passes the robot (2 cm: the simulator sees every body 1 cm larger,
``crowdkit.challenge.scenarios.BUFFER_M``). With 5 cm, every person passing as planned counted as
a coming collision: no admissible DWA window was left and RVO swerved for people who would
have passed, and the sudden changes of course made people run into the robot (held-out seeds
100-107 of the default grid, success DWA 0.45 → 0.66, RVO 0.44 → 0.67; README).

Every controller is a small frozen dataclass without state, so an episode is a pure function of
its seed, and controllers travel to worker processes.
"""

from __future__ import annotations

import abc
import functools
from dataclasses import dataclass

import numpy as np

from crowdkit.challenge._kernels import dwa_hit_times, rvo_times, wall_times
from crowdkit.challenge.geometry import nearest_on_segments
from crowdkit.errors import InputError
from crowdkit.sim._geometry import ObstacleVertices, obstacle_vertices
from crowdkit.sim.costs.orca import agent_lines, solve_orca_hard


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


@functools.lru_cache(maxsize=64)
def _polar_samples(radius: float, n_speed: int, n_angle: int) -> np.ndarray:
    """Polar samples of the disk of ``radius`` (m/s): rings radius·k/n_speed, k = 1..n_speed, each
    at angles 2π i/n_angle, ring by ring → (n_speed·n_angle, 2), read-only (built once per
    parameters: it depends on nothing else)."""
    rad = radius * np.arange(1, n_speed + 1) / n_speed
    ang = np.arange(n_angle) * (2 * np.pi / n_angle)
    out = np.column_stack([np.outer(rad, np.cos(ang)).ravel(), np.outer(rad, np.sin(ang)).ravel()])
    out.flags.writeable = False
    return out


def _window(obs: Observation, n_speed: int, n_angle: int) -> np.ndarray:
    """The candidate velocities of the module docstring (the first row is v_c, or 0)."""
    r = obs.max_accel_mps2 * obs.dt_s
    if r >= 2 * obs.max_speed_mps:  # the whole speed disk is reachable at once
        grid = _polar_samples(float(obs.max_speed_mps), n_speed, n_angle)
        centre = np.zeros(2)
    else:
        grid = _polar_samples(float(r), n_speed, n_angle)
        centre = obs.velocity
    c = np.vstack([centre, centre + grid])
    s = np.hypot(c[:, 0], c[:, 1])
    over = s > obs.max_speed_mps
    c[over] *= (obs.max_speed_mps / s[over])[:, None]
    return c


def _nearby(obs: Observation, range_m: float):
    d = np.hypot(*(obs.people_xy - obs.position).T) if len(obs.people_xy) else np.zeros(0)
    k = d < range_m
    return obs.people_xy[k], obs.people_v[k], obs.people_radius_m[k]


def _segs(obs: Observation) -> np.ndarray:
    return _segs_array(obs.segments)


def _can_stop(t_w: np.ndarray, g_w: np.ndarray, obs: Observation) -> np.ndarray:
    """Can a robot closing on an edge at u = g/t_w (gap g to the margin, t_w to reach it) still
    cancel that approach: one step at u, then braking at a_max, u Δt + u²/(2 a_max) ≤ g, i.e.
    g ≤ 2 a_max t_w (t_w − Δt) (a_max = ∞: t_w > Δt); True for an edge never reached."""
    ok = t_w > obs.dt_s + 1e-9
    if not np.isinf(obs.max_accel_mps2):
        with np.errstate(invalid="ignore"):
            ok &= (g_w <= 2 * obs.max_accel_mps2 * t_w * (t_w - obs.dt_s) + 1e-9) | np.isinf(t_w)
    return ok


@dataclass(frozen=True, eq=False)
class DynamicWindow(Controller):
    """DWA with constant-velocity prediction of the crowd (see module doc)."""

    name: str = "dwa"
    heading_weight: float = 1.0
    clearance_weight: float = 1.0
    velocity_weight: float = 1.0
    horizon_s: float = 3.0  # H_w, walls and pillars (shorter: stuck head-on at a pillar)
    people_horizon_s: float = 1.5  # H_p; tuned on held-out seeds (README): 3 s froze it in flows
    step_s: float = 0.1
    margin_m: float = 0.01  # below the crowd's 2 cm passing gap (see the module docstring)
    range_m: float = 6.0
    predict: bool = True
    n_speed: int = 4
    n_angle: int = 24

    def act(self, obs: Observation) -> np.ndarray:
        cand = _window(obs, self.n_speed, self.n_angle)  # (C, 2)
        speed = np.hypot(cand[:, 0], cand[:, 1])
        ts = np.arange(1, int(round(self.people_horizon_s / self.step_s)) + 1) * self.step_s
        xy, pv, pr = _nearby(obs, self.range_m)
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
                               float(obs.radius_m + self.margin_m), _segs(obs))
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


@dataclass(frozen=True, eq=False)
class ReciprocalVelocityObstacle(Controller):
    """RVO by sampling, with constant-velocity prediction of the crowd (see module doc)."""

    name: str = "rvo"
    reciprocal: bool = True
    horizon_s: float = 5.0
    collision_weight: float = 0.3  # w (m/s · s): trades 1/tc against ‖v' − v_pref‖
    moving_mps: float = 0.1
    obstacle_horizon_s: float = 3.0
    obstacle_weight: float = 1.0  # static obstacles: no reciprocity, so more caution is cheap
    margin_m: float = 0.01  # below the crowd's 2 cm passing gap (see the module docstring)
    range_m: float = 6.0
    n_speed: int = 5
    n_angle: int = 36
    follow_drive: bool = True  # tc along the drive's path to v' (False: as if at v' at once)

    def act(self, obs: Observation) -> np.ndarray:
        vpref = preferred_velocity(obs)
        # candidates: the speed disk, v_c and v_pref; nxt: where the drive gets in this step
        cand = np.vstack([np.zeros(2), obs.velocity, vpref,
                          _polar_samples(float(obs.max_speed_mps), self.n_speed, self.n_angle)])
        step = obs.max_accel_mps2 * obs.dt_s
        dv = cand - obs.velocity
        n = np.hypot(dv[:, 0], dv[:, 1])
        nxt = obs.velocity + dv * np.minimum(1.0, step / np.maximum(n, 1e-300))[:, None]
        s = np.hypot(nxt[:, 0], nxt[:, 1])
        nxt *= np.minimum(1.0, obs.max_speed_mps / np.maximum(s, 1e-300))[:, None]
        xy, pv, pr = _nearby(obs, self.range_m)
        moving = np.hypot(pv[:, 0], pv[:, 1]) > self.moving_mps
        # reciprocity only with people who move: a standing person will not take half
        tc, to, tw, gw, closing = rvo_times(
            cand, nxt, obs.velocity, obs.position, np.ascontiguousarray(xy - obs.position),
            np.ascontiguousarray(pv), np.ascontiguousarray(pr + obs.radius_m + self.margin_m, np.float64),
            moving, self.reciprocal, _segs(obs), float(obs.radius_m + self.margin_m),
            float(step) if self.follow_drive else np.inf, float(obs.dt_s), float(self.horizon_s),
            float(self.obstacle_horizon_s))
        with np.errstate(divide="ignore"):
            pen = np.where(tc <= self.horizon_s, self.collision_weight / tc, 0.0)
            pen = pen + np.where(to <= self.obstacle_horizon_s, self.obstacle_weight / to, 0.0)
        pen = pen + np.hypot(*(cand - vpref).T)
        # walls and pillars are hard: only candidates whose next velocity can still cancel its
        # approach to the edge it heads for, when there are any (people react, walls do not)
        stop = _can_stop(tw, gw, obs)
        if not stop.any():  # no way to stop short of a wall: the one that reaches it latest
            return nxt[np.lexsort((pen, -tw))[0]]
        nxt, pen, closing = nxt[stop], pen[stop], closing[stop]
        if not np.isfinite(pen).any():  # every candidate closes in on a contact: the least bad
            return nxt[int(np.argmin(closing))]
        return nxt[int(np.argmin(pen))]


def _segs_array(segs) -> np.ndarray:
    return np.ascontiguousarray(segs, dtype=np.float64).reshape(-1, 4)


@dataclass(frozen=True, eq=False)
class OptimalReciprocal(Controller):
    """ORCA's linear program (crowdkit.sim's) for the robot, CrowdNav's settings (module doc)."""

    name: str = "orca"
    neighbor_dist_m: float = 10.0
    max_neighbors: int = 10
    time_horizon_s: float = 5.0
    radius_buffer_m: float = 0.01  # added to every radius (CrowdNav: 0.01 + safety_space 0)
    obstacle_horizon_s: float = 2.0  # RVO2's timeHorizonObst τ_O (0: walls ignored, as CrowdNav)
    reachable_only: bool = True  # the program over |v − v_c| ≤ a_max Δt (False: RVO2's speed disk)

    def act(self, obs: Observation) -> np.ndarray:
        vpref = preferred_velocity(obs)
        rel = obs.people_xy - obs.position
        d = np.hypot(rel[:, 0], rel[:, 1]) if len(rel) else np.zeros(0)
        keep = (d < self.neighbor_dist_m).nonzero()[0]
        keep = keep[np.argsort(d[keep], kind="stable")[: self.max_neighbors]]
        n = len(keep)
        ov = obs.obstacles if obs.obstacles is not None else \
            obstacle_vertices(list(_segs_array(obs.segments).reshape(-1, 2, 2)))
        m = len(ov)
        # the simulator's ORCA lines: the robot is agent 0, its neighbours 1..n
        vel = np.vstack([obs.velocity, obs.people_v[keep]]).astype(np.float64)
        rad = np.concatenate(([obs.radius_m], obs.people_radius_m[keep])) + self.radius_buffer_m
        lines, keys = np.empty((n + m, 4)), np.empty(n + m)
        n_o, cnt = agent_lines(
            0, np.asarray([obs.position], dtype=np.float64), vel, rad,
            np.array([obs.max_speed_mps]), np.concatenate(([0], np.full(n + 1, n))).astype(np.int64),
            np.arange(1, n + 1, dtype=np.int64), np.ascontiguousarray(rel[keep], np.float64),
            np.inf, self.time_horizon_s, obs.dt_s, False, self.obstacle_horizon_s, ov.point,
            ov.next, ov.prev, ov.unit_dir, ov.convex, lines, keys, np.empty(max(m, 1), np.int64),
            np.empty(max(m, 1)))
        if cnt == 0:
            return vpref
        reach = obs.max_accel_mps2 * obs.dt_s
        if not (self.reachable_only and reach < 2 * obs.max_speed_mps):
            vx, vy = solve_orca_hard(lines[:cnt], keys[:cnt], n_o, obs.max_speed_mps,
                                     float(vpref[0]), float(vpref[1]), np.empty((cnt, 4)))
            return np.array([vx, vy])
        # the program over the velocities the drive reaches in one step, |v − v_c| ≤ a_max Δt
        # (in w = v − v_c), with ‖v‖ ≤ v_max as the hard line û·v ≤ v_max (û: v_c's direction)
        vc = obs.velocity
        u = next((d for d in (vc, vpref) if np.hypot(*d) > 1e-9), np.array([1.0, 0.0]))
        u = u / np.hypot(*u)
        speed_line = np.array([[obs.max_speed_mps * u[0], obs.max_speed_mps * u[1], -u[1], u[0]]])
        w_lines = np.vstack([speed_line, lines[:cnt]])
        w_lines[:, :2] -= vc
        wx, wy = solve_orca_hard(np.ascontiguousarray(w_lines), np.concatenate(([0.0], keys[:cnt])), n_o + 1,
                                 reach, float(vpref[0] - vc[0]), float(vpref[1] - vc[1]),
                                 np.empty((cnt + 1, 4)))
        return vc + np.array([wx, wy])


@dataclass(frozen=True, eq=False)
class SocialForce(Controller):
    """Radius-aware social force (module doc); the command is v_c + a Δt."""

    name: str = "sf"
    relaxation_s: float = 0.25  # τ; with A tuned on held-out seeds (README): τ = 0.5 s,
    strength_mps2: float = 3.0  # A;  A = 4 m/s² left it stalled between the pushes of a flow
    range_m: float = 0.5  # B
    anisotropy: float = 0.3  # λ
    wall_strength_mps2: float = 4.0
    wall_range_m: float = 0.2
    cutoff_m: float = 5.0
    wall_margin_m: float = 0.05  # the braking bound keeps this gap to walls, pillars, people
    standing_mps: float = 0.1  # people slower than this are bounded as walls (0: none)

    def act(self, obs: Observation) -> np.ndarray:
        a = (preferred_velocity(obs) - obs.velocity) / self.relaxation_s
        xy, pv, pr = _nearby(obs, self.cutoff_m)
        if len(xy):
            rel = obs.position - xy  # from the person to the robot
            d = np.maximum(np.hypot(rel[:, 0], rel[:, 1]), 1e-9)
            n_hat = rel / d[:, None]
            gap = d - pr - obs.radius_m
            speed = np.hypot(*obs.velocity)
            cos_phi = (-n_hat @ obs.velocity) / speed if speed > 1e-9 else np.zeros(len(d))
            w = self.anisotropy + (1 - self.anisotropy) * (1 + cos_phi) / 2
            a = a + (self.strength_mps2 * np.exp(-gap / self.range_m) * w) @ n_hat
        if len(obs.segments):
            rel = obs.position - nearest_on_segments(obs.position, obs.segments)
            d = np.maximum(np.hypot(rel[:, 0], rel[:, 1]), 1e-9)
            near = d < self.cutoff_m
            gap = d[near] - obs.radius_m
            a = a + (self.wall_strength_mps2 * np.exp(-gap / self.wall_range_m)) @ (rel[near] / d[near, None])
        vc, am, dt = obs.velocity, obs.max_accel_mps2, obs.dt_s
        # what the drive makes of v_c + a Δt (the runner's clamp), then the braking bound
        v = limit_velocity(vc + a * dt, v_current=vc, max_speed_mps=obs.max_speed_mps,
                           max_accel_mps2=am, dt_s=dt)
        # the drive's braking bound on the speed towards each standing person (slower than
        # ``standing_mps``: the goal term otherwise pushed the robot into one in its way), then
        # towards each wall edge (last: walls have the final say)
        normals, rooms = [], []
        if self.standing_mps > 0 and len(xy):
            still = np.hypot(pv[:, 0], pv[:, 1]) < self.standing_mps
            rp = obs.position - xy[still]
            dp = np.maximum(np.hypot(rp[:, 0], rp[:, 1]), 1e-9)
            normals.append(rp / dp[:, None])
            rooms.append(dp - pr[still] - obs.radius_m - self.wall_margin_m)
        if len(obs.segments):
            normals.append(rel[near] / d[near, None])
            rooms.append(d[near] - obs.radius_m - self.wall_margin_m)
        if normals:
            n_hat, room = np.vstack(normals), np.maximum(np.concatenate(rooms), 0.0)
            # u Δt + u²/(2 a_max) ≤ room: one step at u, then braking
            u_max = room / dt if np.isinf(am) else am * (np.sqrt(dt * dt + 2 * room / am) - dt)
            for nk, uk in zip(n_hat, u_max):
                excess = -(v @ nk) - uk
                if excess <= 0:
                    continue
                dv = v + excess * nk - vc
                lim = am * dt
                if np.hypot(*dv) > lim:  # out of reach: the change away from the edge first
                    dn = min(float(dv @ nk), lim)
                    along = dv - (dv @ nk) * nk
                    rest = np.sqrt(max(lim * lim - dn * dn, 0.0))
                    dv = dn * nk + along * min(1.0, rest / max(np.hypot(*along), 1e-300))
                v = vc + dv
        return v


CONTROLLERS = {"straight": StraightToGoal, "dwa": DynamicWindow, "rvo": ReciprocalVelocityObstacle,
               "orca": OptimalReciprocal, "sf": SocialForce}


def make_controller(name: str, **params) -> Controller:
    """A controller by name (a key of ``CONTROLLERS``) with its parameters."""
    if name not in CONTROLLERS:
        raise InputError(f"unknown controller {name!r}; known: {sorted(CONTROLLERS)}")
    try:
        return CONTROLLERS[name](**params)
    except TypeError as exc:
        raise InputError(f"invalid parameters for controller {name!r}: {exc}") from None
