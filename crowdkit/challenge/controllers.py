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
import math
from dataclasses import dataclass

import numpy as np
from numba import njit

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


def preferred_velocity(obs: Observation) -> np.ndarray:
    """v_max towards the waypoint; at the final goal, slow down to stop on it (v² ≤ 2 a_max d)."""
    return _preferred(obs.goal, obs.position, float(obs.max_speed_mps),
                      float(obs.max_accel_mps2), bool(obs.is_final_goal))


@njit(cache=True)
def _preferred(goal, position, vmax, amax, final):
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
    out[0] = dx / dist * speed
    out[1] = dy / dist * speed
    return out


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


def _nearby(obs: Observation, range_m: float):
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


def _segs(obs: Observation) -> np.ndarray:
    return _segs_array(obs.segments)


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
        nxt = _drive_towards(cand, obs.velocity, float(step), float(obs.max_speed_mps))
        xy, pv, pr = _nearby(obs, self.range_m)
        moving = np.hypot(pv[:, 0], pv[:, 1]) > self.moving_mps
        # reciprocity only with people who move: a standing person will not take half
        tc, to, tw, gw, closing = rvo_times(
            cand, nxt, obs.velocity, obs.position, np.ascontiguousarray(xy - obs.position),
            np.ascontiguousarray(pv), np.ascontiguousarray(pr + obs.radius_m + self.margin_m, np.float64),
            moving, self.reciprocal, _segs(obs), float(obs.radius_m + self.margin_m),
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
        ov = obs.obstacles if obs.obstacles is not None else \
            obstacle_vertices(list(_segs_array(obs.segments).reshape(-1, 2, 2)))
        reach = obs.max_accel_mps2 * obs.dt_s
        return _orca_command(
            preferred_velocity(obs), obs.position, obs.velocity, obs.people_xy, obs.people_v,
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
