"""CrowdBot-challenge scenarios (D4.3 §3.5): a robot crosses a simulated crowd from start to goal.

A scenario (:class:`EpisodeSpec`) is one point of a grid (:class:`ChallengeGrid`): crowd
density rho (persons/m²), flow (``facing``, ``same``, ``crossing``, ``random``; ``opposite`` on
the circle), layout (``open`` 12 × 8 m torus, ``pillars``, ``s_corridor``, ``circle``), crowd
policy (any simulator policy, by name) and seed. The robot (:class:`RobotSpec`) is a holonomic
disk (radius m, speed m/s, acceleration m/s², goal tolerance m); the time limit is
``time_limit_factor`` × the ideal time L_ref / v_max unless ``time_limit_s`` is set; Δt in s.

:func:`build_scenario` places the crowd (jittered lattice of spacing 1/sqrt(rho), clear of the
robot's start and goal; corridor streams with their entry rate; CrowdNav's circle-crossing
humans drawn as its code draws them) into a :class:`ChallengeScenario` (the crowd as a
simulator scenario plus the robot's start, waypoints and time limit);
:func:`protocol_record` is the parameters a run's scenarios actually used (``protocol.json``).

Layouts, flows and every choice with its reason: docs/challenge.md ("Protocol").
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import crowdkit.sim as sim
from crowdkit.errors import InputError
from crowdkit.sim import AgentSpec, Policy, Scenario, World
from crowdkit.sim.costs import ORCA

LAYOUTS = ("open", "pillars", "s_corridor", "circle")
FLOWS = ("facing", "same", "crossing", "random", "opposite")
# time to goal: "exact", the crossing of the goal circle inside the step; "steps", CrowdNav's
# whole steps (its env's global_time at the step that reaches the goal)
TIME_CONVENTIONS = ("exact", "steps")
PERSON_RADIUS_M = 0.24
# CrowdNav's ORCA adds 0.01 m to every radius: simulated bodies are that much larger than the
# bodies whose contacts count, so reciprocal avoidance keeps a 2 cm gap instead of grazing
BUFFER_M = 0.01
FAR_M = 1000.0  # distance of a wrapping person's goal along its heading
WIDTH_M, HEIGHT_M = 12.0, 8.0
_POLICY_DIR = Path(sim.__file__).resolve().parent / "scenarios" / "policies"


@dataclass(frozen=True)
class RobotSpec:
    """The robot: a holonomic disk with speed and acceleration limits (SI units)."""

    radius_m: float = 0.35
    max_speed_mps: float = 1.0
    max_accel_mps2: float = 1.0
    goal_tolerance_m: float = 0.5
    waypoint_radius_m: float = 0.6  # switch to the next waypoint within this distance

    def __post_init__(self):
        for k in ("radius_m", "max_speed_mps", "max_accel_mps2", "goal_tolerance_m",
                  "waypoint_radius_m"):
            v = float(getattr(self, k))
            if not (v > 0 and (np.isfinite(v) or k == "max_accel_mps2")):
                raise InputError(f"RobotSpec.{k} must be a positive number, got {v!r}", argument=k)
            object.__setattr__(self, k, v)


@dataclass(frozen=True)
class EpisodeSpec:
    """One scenario of the grid (hashable, picklable); :func:`build_scenario` makes it concrete."""

    layout: str = "open"
    flow: str = "facing"
    density_ppm2: float = 0.5
    seed: int = 0
    policy: str = "ORCA"
    crowd_reacts: bool = True  # the crowd sees the robot as an agent
    time_limit_s: float | None = None  # None: time_limit_factor × the ideal time
    time_limit_factor: float = 3.0
    dt_s: float = 0.1
    robot: RobotSpec = RobotSpec()
    crowd_speed_mps: float = 1.3  # mean preferred speed of the people (std 0.15 m/s)
    n_people: int = 5  # people of the circle layout
    obstacle_horizon_s: float = 2.0  # τ_O of ORCA people (RVO2's obstacles; 0: UMANS's, none)
    crowd_max_neighbors: int = 0  # ORCA people heed only their k nearest (RVO2's); 0: all, UMANS's
    time_convention: str = "exact"  # or "steps", CrowdNav's (TIME_CONVENTIONS)

    def __post_init__(self):
        if self.time_convention not in TIME_CONVENTIONS:
            raise InputError(f"time_convention must be one of {TIME_CONVENTIONS}, got "
                             f"{self.time_convention!r}", argument="time_convention")
        if self.layout not in LAYOUTS:
            raise InputError(f"layout must be one of {LAYOUTS}, got {self.layout!r}",
                             argument="layout")
        if self.flow not in FLOWS:
            raise InputError(f"flow must be one of {FLOWS}, got {self.flow!r}", argument="flow")
        if (self.layout == "circle") != (self.flow == "opposite"):
            raise InputError("the circle layout goes with flow 'opposite' and only with it, got "
                             f"layout {self.layout!r}, flow {self.flow!r}")
        if not (self.time_limit_factor > 0 and np.isfinite(self.time_limit_factor)):
            raise InputError(f"time_limit_factor must be > 0, got {self.time_limit_factor!r}",
                             argument="time_limit_factor")
        if not (np.isfinite(self.obstacle_horizon_s) and self.obstacle_horizon_s >= 0):
            raise InputError(f"obstacle_horizon_s must be ≥ 0 s, got {self.obstacle_horizon_s!r}",
                             argument="obstacle_horizon_s")
        k = self.crowd_max_neighbors
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 0:
            raise InputError(f"crowd_max_neighbors must be an integer ≥ 0, got {k!r}",
                             argument="crowd_max_neighbors")
        if not (0 < self.crowd_speed_mps <= 3.0):
            raise InputError(f"crowd_speed_mps must be in (0, 3] m/s, got {self.crowd_speed_mps!r}",
                             argument="crowd_speed_mps")
        if not (np.isfinite(self.density_ppm2) and 0 <= self.density_ppm2 <= 3.0):
            raise InputError("density_ppm2 must be in [0, 3] persons/m², "
                             f"got {self.density_ppm2!r}",
                             argument="density_ppm2")
        if not (self.dt_s > 0 and (self.time_limit_s is None or self.time_limit_s >= self.dt_s)):
            raise InputError(f"need dt_s > 0 and time_limit_s ≥ dt_s, got {self.dt_s}, "
                             f"{self.time_limit_s}",
                             argument="dt_s")
        policy_file(self.policy)

    @property
    def id(self) -> str:
        """Stable scenario id, e.g. ``open-facing-d0.50-ORCA-r1-s0`` (``circle-n5-...``)."""
        crowd = f"n{self.n_people}" if self.layout == "circle" else \
            f"{self.flow}-d{self.density_ppm2:.2f}"
        return f"{self.layout}-{crowd}-{self.policy}-r{int(self.crowd_reacts)}-s{self.seed}"

    def resolved_time_limit_s(self, reference_length_m: float) -> float:
        """The time limit: ``time_limit_s``, or ``time_limit_factor`` × L_ref / v_max."""
        if self.time_limit_s is not None:
            return float(self.time_limit_s)
        return float(self.time_limit_factor * reference_length_m / self.robot.max_speed_mps)


@dataclass(frozen=True)
class ChallengeGrid:
    """Densities × flows × layouts × seeds; :meth:`episodes` lists them.

    The default is the small grid (16 cells × ``n_seeds`` seeds); :meth:`full` is the
    160-scenario grid of D4.3 §3.5.2 (4 densities × 4 flows × 2 layouts × 5 seeds).
    ``n_seeds`` = N replaces ``seeds`` by 0..N−1. The crowd follows ``policy`` on the open plane
    and ``wall_policy`` in layouts with walls or pillars; ORCA people see the obstacles with
    horizon ``obstacle_horizon_s`` (RVO2; 0: UMANS's ORCA, which ignores them).
    """

    densities: tuple[float, ...] = (0.2, 0.5, 1.0, 1.5)
    flows: tuple[str, ...] = ("facing", "crossing")
    layouts: tuple[str, ...] = ("open", "s_corridor")
    seeds: tuple[int, ...] = (0,)
    n_seeds: int | None = None
    policy: str = "ORCA"
    wall_policy: str = "ORCA"
    crowd_reacts: bool = True
    time_limit_s: float | None = None
    time_limit_factor: float = 3.0
    dt_s: float = 0.1
    robot: RobotSpec = RobotSpec()
    crowd_speed_mps: float = 1.3
    n_people: int = 5
    obstacle_horizon_s: float = 2.0
    crowd_max_neighbors: int = 0
    time_convention: str = "exact"

    def __post_init__(self):
        # accept lists and a robot mapping (as a config gives them); keep the record hashable
        for k in ("densities", "flows", "layouts", "seeds"):
            v = getattr(self, k)
            object.__setattr__(self, k, tuple(v) if not isinstance(v, (str, bytes)) else (v,))
        if self.n_seeds is not None:
            if not (isinstance(self.n_seeds, int) and self.n_seeds >= 1):
                raise InputError(f"n_seeds must be an integer ≥ 1, got {self.n_seeds!r}",
                                 argument="n_seeds")
            object.__setattr__(self, "seeds", tuple(range(self.n_seeds)))
        if isinstance(self.robot, Mapping):
            object.__setattr__(self, "robot", RobotSpec(**self.robot))
        if not isinstance(self.robot, RobotSpec):
            raise InputError(f"robot must be a RobotSpec or a mapping, got {self.robot!r}",
                             argument="robot")

    @staticmethod
    def full(**kw) -> ChallengeGrid:
        return ChallengeGrid(**{"flows": FLOWS[:4], "seeds": (0, 1, 2, 3, 4), **kw})

    def episodes(self) -> tuple[EpisodeSpec, ...]:
        """Every scenario, sorted by id (the order of run_grid's results)."""
        if not (self.densities and self.flows and self.layouts and self.seeds):
            raise InputError("ChallengeGrid needs at least one density, flow, layout and seed")
        try:
            specs = self._specs()
        except InputError as exc:  # name the grid's field the value came from
            name = _GRID_FIELD.get(exc.argument, exc.argument)
            raise InputError(str(exc), argument=name) from None
        ids = [s.id for s in specs]
        if len(set(ids)) != len(ids):
            raise InputError("ChallengeGrid has duplicate entries")
        return tuple(sorted(specs, key=lambda s: s.id))

    def _specs(self) -> list[EpisodeSpec]:
        walls = ("pillars", "s_corridor")
        return [EpisodeSpec(layout=layout, flow=f, density_ppm2=float(d), seed=int(s),
                            policy=self.wall_policy if layout in walls else self.policy,
                            crowd_reacts=self.crowd_reacts, time_limit_s=self.time_limit_s,
                            time_limit_factor=self.time_limit_factor, dt_s=self.dt_s,
                            robot=self.robot, crowd_speed_mps=self.crowd_speed_mps,
                            n_people=self.n_people, obstacle_horizon_s=self.obstacle_horizon_s,
                            crowd_max_neighbors=self.crowd_max_neighbors,
                            time_convention=self.time_convention)
                for d, f, layout, s in itertools.product(self.densities, self.flows, self.layouts,
                                                    self.seeds)]


# the grid field of an EpisodeSpec argument, where the names differ
_GRID_FIELD = {"layout": "layouts", "flow": "flows", "density_ppm2": "densities", "seed": "seeds"}


@dataclass(frozen=True, eq=False)
class ChallengeScenario:
    """A concrete episode setting: the crowd as a simulator :class:`Scenario` plus the robot task.

    ``waypoints`` end with the goal; ``reference_length_m`` is the shortest path to the success
    disk (the straight line, or the corridor's centre line, minus the goal tolerance).
    """

    id: str
    crowd: Scenario
    robot: RobotSpec
    start: tuple[float, float]
    waypoints: tuple[tuple[float, float], ...]
    crowd_reacts: bool = True
    time_limit_s: float = 60.0
    buffer_m: float = 0.0  # the simulator sees every body this much larger (see BUFFER_M)
    entry_waits: bool = False  # newcomers wait until their entry spot is clear (the streams)
    time_convention: str = "exact"  # TIME_CONVENTIONS

    @property
    def goal(self) -> tuple[float, float]:
        return self.waypoints[-1]

    @property
    def dt_s(self) -> float:
        return float(self.crowd.dt_s)

    @property
    def reference_length_m(self) -> float:
        return _reference_length(self.start, self.waypoints, self.robot.goal_tolerance_m)

    @property
    def torus(self) -> tuple[float, float] | None:
        w = self.crowd.world
        return (float(w.width_m), float(w.height_m)) if w.is_toric else None


# -- policies -------------------------------------------------------------------------------
def policy_file(name: str) -> Path:
    """The shipped simulator policy file ``crowdkit/sim/scenarios/policies/<name>.xml``."""
    p = _POLICY_DIR / f"{name}.xml"
    if not p.is_file():
        known = sorted(q.stem for q in _POLICY_DIR.glob("*.xml"))
        raise InputError(f"unknown crowd policy {name!r}; known: {known}", argument="policy")
    return p


@functools.cache
def crowd_policy(name: str) -> Policy:
    """Load the shipped policy ``name`` (e.g. "ORCA", "SocialForces") through the XML reader."""
    path = policy_file(name)
    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / "policy_only.xml"
        f.write_text('<Simulation delta_time="0.1"><World type="Infinite"/>'
                     f'<Policies file="{path.as_posix()}"/></Simulation>')
        spec = sim.load_scenario_spec(f)
    return spec.policies[min(spec.policies)]


# -- crowd placement --------------------------------------------------------------------------
def _lattice(rng, *, rect, density, keep_out=(), clear_m=0.0) -> np.ndarray:
    """round(rho · area) points on a jittered lattice of spacing 1/sqrt(rho) inside ``rect``,
    none within ``clear_m`` (or a keep-out's own radius) of ``keep_out`` points (x, y, r)."""
    x0, x1, y0, y1 = rect
    area = (x1 - x0) * (y1 - y0)
    n = int(round(density * area))
    if n == 0:
        return np.zeros((0, 2))
    for shrink in (1.0, 0.95, 0.9, 0.85, 0.8):  # a finer lattice when keep-outs took cells
        s = shrink / np.sqrt(density)
        nx, ny = max(1, int(round((x1 - x0) / s))), max(1, int(round((y1 - y0) / s)))
        cw, ch = (x1 - x0) / nx, (y1 - y0) / ny
        cx, cy = np.meshgrid(x0 + (np.arange(nx) + 0.5) * cw, y0 + (np.arange(ny) + 0.5) * ch)
        pts = np.column_stack([cx.ravel(), cy.ravel()])
        jit = max(0.0, (min(cw, ch) - 2 * PERSON_RADIUS_M - 0.02) / 2)
        pts = pts + rng.uniform(-jit, jit, size=pts.shape)
        ok = np.ones(len(pts), dtype=bool)
        for kx, ky, kr in keep_out:
            ok &= np.hypot(pts[:, 0] - kx, pts[:, 1] - ky) > max(kr, clear_m)
        pts = pts[ok]
        if len(pts) >= n:
            break
    return pts[rng.permutation(len(pts))[:n]]


def weidmann_speed(density_ppm2: float, *, v0_mps: float = 1.3) -> float:
    """Weidmann's fundamental diagram v(rho) = v0 (1 − exp(−1.913 (1/rho − 1/5.4))) (m/s): the
    corridor's inflow rho · width · v(rho) matches what a lane at density rho carries."""
    if density_ppm2 <= 0:
        return v0_mps
    return float(v0_mps * max(0.0, 1 - np.exp(-1.913 * (1 / density_ppm2 - 1 / 5.4))))


def _pref_speeds(rng, n: int, mean_mps: float) -> np.ndarray:
    """N(mean, 0.15) clipped to mean ± 0.4 m/s (the default mean 1.3 m/s gives [0.9, 1.7])."""
    return np.clip(rng.normal(mean_mps, 0.15, size=n), mean_mps - 0.4, mean_mps + 0.4)


def _square(cx: float, cy: float, half: float) -> np.ndarray:
    return np.array([[cx - half, cy - half], [cx + half, cy - half], [cx + half, cy + half],
                     [cx - half, cy + half]])


def _person(pos, goal, v, *, remove=False, start_time=0.0) -> dict:
    return dict(position=(float(pos[0]), float(pos[1])),
                goal=None if goal is None else (float(goal[0]), float(goal[1])),
                pref_speed=float(v), max_speed=2.0, radius_m=PERSON_RADIUS_M + BUFFER_M,
                remove_at_goal=remove, start_time_s=float(start_time))


def _torus_crowd(spec: EpisodeSpec, rng, keep_out) -> list[dict]:
    w, h = WIDTH_M, HEIGHT_M
    pts = _lattice(rng, rect=(-w / 2, w / 2, -h / 2, h / 2), density=spec.density_ppm2,
                   keep_out=keep_out, clear_m=0.6)
    n = len(pts)
    if spec.flow == "random":
        a = rng.uniform(-np.pi, np.pi, size=n)
    else:
        a = np.full(n, {"facing": np.pi, "same": 0.0, "crossing": np.pi / 2}[spec.flow])
    d = np.column_stack([np.cos(a), np.sin(a)])
    v = _pref_speeds(rng, n, spec.crowd_speed_mps)
    return [_person(p, p + FAR_M * u, s) for p, u, s in zip(pts, d, v)]


def _stream(rng, *, rect, axis: int, sign, density, horizon_s, speed_mps) -> list[dict]:
    """People walking across ``rect`` along ``axis`` (0: x, 1: y) in direction ``sign`` (±1, or
    an array per person), removed at the far edge; newcomers enter at rate rho · edge · v̄, each
    one delayed until the newcomers before it at the same edge have walked clear of its spot."""
    x0, x1, y0, y1 = rect
    lo, hi = (x0, x1) if axis == 0 else (y0, y1)
    clo, chi = (y0, y1) if axis == 0 else (x0, x1)
    pts = _lattice(rng, rect=rect, density=density)
    people = []

    def signs(n):
        return rng.choice([-1.0, 1.0], size=n) if sign == "random" else np.full(n, float(sign))

    for p, sg, v in zip(pts, signs(len(pts)), _pref_speeds(rng, len(pts), speed_mps)):
        g = p.copy()
        g[axis] = hi if sg > 0 else lo
        people.append(_person(p, g, v, remove=True))
    rate = density * (chi - clo) * weidmann_speed(density, v0_mps=speed_mps)
    if rate > 0:
        n_new = int(rate * horizon_s)
        times = (np.arange(n_new) + rng.uniform(0, 1, n_new)) / rate
        across = rng.uniform(clo + PERSON_RADIUS_M, chi - PERSON_RADIUS_M, n_new)
        gap = 2 * (PERSON_RADIUS_M + BUFFER_M) + 0.02
        entered: list[tuple[float, float, float, float]] = []
        for t, c, sg, v in zip(times, across, signs(n_new), _pref_speeds(rng, n_new, speed_mps)):
            # enter once the newcomers before, at the same edge, have walked clear of this spot
            t = max([t] + [t0 + gap / v0 for t0, c0, s0, v0 in entered
                           if s0 == sg and abs(c - c0) < gap])
            entered.append((t, c, sg, v))
            p = np.empty(2)
            p[axis] = lo if sg > 0 else hi
            p[1 - axis] = c
            g = p.copy()
            g[axis] = hi if sg > 0 else lo
            people.append(_person(p, g, v, remove=True, start_time=t))
    return people


def _corridor_geometry():
    """Walls (segments), pillars, standing people, lanes and the robot's waypoints."""
    w, h = WIDTH_M / 2, HEIGHT_M / 2
    lane_h = HEIGHT_M / 3
    ys = (-lane_h, 0.0, lane_h)  # lane centres
    gap = 2.0
    walls = [np.array([[-w, -h], [w, -h]]), np.array([[w, -h], [w, h]]),
             np.array([[w, h], [-w, h]]), np.array([[-w, h], [-w, -h]]),
             np.array([[-w, -lane_h / 2], [w - gap, -lane_h / 2]]),
             np.array([[-w + gap, lane_h / 2], [w, lane_h / 2]])]
    # the robot's waypoint path runs on the lane centres and clears the pillars (near edge 0.5 m
    # off the centre) and the standing people (0.8 m off) by 0.15 m and 0.2 m: a robot that
    # keeps to its path touches no pillar (0.5 m put the pillars 0.1 m into its path before)
    pillars = [_square(-1.0, ys[0] + 0.75, 0.25), _square(1.5, ys[1] - 0.75, 0.25),
               _square(-0.5, ys[2] + 0.75, 0.25)]
    standing = [(2.5, ys[0] - 0.8), (-2.5, ys[1] + 0.8)]
    # people walk between points 0.8 m from the walls they head to (closer, the walls' repulsion
    # keeps them from ever reaching their goal and leaving) and 0.35 m from the side walls
    lanes = [(y, s) for y, s in zip(ys, (1.0, -1.0, 1.0))]
    start = (-w + 1.0, ys[0])
    wps = ((w - gap / 2, ys[0]), (w - gap / 2, ys[1]), (-w + gap / 2, ys[1]),
           (-w + gap / 2, ys[2]), (w - 1.0, ys[2]))
    return walls, pillars, standing, lanes, start, wps


CIRCLE_RADIUS_M = 4.0
DISCOMFORT_M = 0.2  # CrowdNav's discomfort distance


CROWDNAV_TEST_SEED_OFFSET = 1000  # CrowdNav's test case i is np.random.seed(1000 + i)
CROWDNAV_SLOWDOWN_M = 1.0  # CrowdNav's ORCA: v_p = g − x within 1 m of the goal


def _circle_crowd(spec: EpisodeSpec, start, goal) -> list[dict]:
    """CrowdNav's circle crossing, its test case ``spec.seed``: numpy's legacy generator seeded
    1000 + seed draws, per person, a uniform angle on the 4 m circle and a uniform perturbation of
    ±v_pref/2 m per axis (CrowdNav's ``generate_circle_crossing_human``, in its order); a start
    closer than r_i + r_j + 0.2 m to anybody's start or goal (the robot's included) is drawn
    again; the person walks to the opposite point −x."""
    rs = np.random.RandomState(CROWDNAV_TEST_SEED_OFFSET + spec.seed)
    r, v = 0.3, 1.0
    taken = [(np.asarray(start), np.asarray(goal), spec.robot.radius_m)]
    people = []
    while len(people) < spec.n_people:
        a = rs.random_sample() * np.pi * 2
        noise = np.array([rs.random_sample() - 0.5, rs.random_sample() - 0.5]) * v
        p = CIRCLE_RADIUS_M * np.array([np.cos(a), np.sin(a)]) + noise
        if all(np.hypot(*(p - q)) >= r + rq + DISCOMFORT_M and
               np.hypot(*(p - g)) >= r + rq + DISCOMFORT_M for q, g, rq in taken):
            taken.append((p, -p, r))
            people.append(dict(position=(float(p[0]), float(p[1])),
                               goal=(float(-p[0]), float(-p[1])), pref_speed=v, max_speed=v,
                               max_acceleration=1e6, radius_m=r + BUFFER_M))
    return people


@dataclass(frozen=True)
class CrowdNavHuman(ORCA):
    """ORCA as CrowdNav's humans run it (``crowd_sim/envs/policy/orca.py``): v_p = v_pref
    (g − x)/max(‖g − x‖, ``slowdown_m``), so they slow down within 1 m of their goal g, and they
    never stop: at the goal v_p → 0 but the linear program still makes way for others.

    The simulator stops an agent whose own goal is reached, so each person's simulator goal is
    a far point beyond g (``far_goals``, FAR_M on along start → g) and this term steers towards
    its ``goals`` (the same order)."""

    goals: tuple[tuple[float, float], ...] = ()
    far_goals: tuple[tuple[float, float], ...] = ()
    slowdown_m: float = CROWDNAV_SLOWDOWN_M
    name = "CrowdNavORCA"

    def global_minimum(self, ctx, sel):
        far = np.asarray(self.far_goals, dtype=np.float64).reshape(-1, 2)
        true = np.asarray(self.goals, dtype=np.float64).reshape(-1, 2)
        vpref = ctx.vpref.copy()
        for i in sel:
            k = np.flatnonzero((far == ctx.goal[i]).all(axis=1))
            if len(k) != 1:
                raise InputError("CrowdNavHuman: an agent whose goal is not one of far_goals")
            d = true[k[0]] - ctx.pos[i]
            vpref[i] = d * (ctx.pref_speed[i] / max(float(np.hypot(*d)), self.slowdown_m))
        return super().global_minimum(dataclasses.replace(ctx, vpref=vpref), sel)


def _crowdnav_humans(people: list[dict], pol: Policy) -> tuple[list[dict], Policy]:
    """CrowdNav's humans: far simulator goals and :class:`CrowdNavHuman` (RVO2's ORCA, 10 nearest
    neighbours within 10 m), no contact forces, no acceleration limit (and no symmetry-breaking
    draw, set on the scenario: RVO2 has none)."""
    far, true = [], []
    for p in people:
        x, g = np.asarray(p["position"]), np.asarray(p["goal"])
        d = float(np.hypot(*(g - x)))
        u = (g - x) / d if d > 1e-12 else np.array([1.0, 0.0])
        far.append(tuple(float(c) for c in g + FAR_M * u))
        true.append(p["goal"])
        p["goal"] = far[-1]
    if len(pol.costs) != 1 or pol.costs[0].name != "ORCA":
        raise InputError("the circle layout's humans are CrowdNav's ORCA humans: its policy must "
                         "be ORCA", argument="policy")
    (orca,) = pol.costs
    cost = CrowdNavHuman(coeff=orca.coeff, range=10.0, timeHorizon=orca.timeHorizon,
                         timeHorizonObst=orca.timeHorizonObst, maxNeighbors=10,
                         goals=tuple(true), far_goals=tuple(far))
    return people, dataclasses.replace(pol, costs=(cost,), contact_force_scale=0.0)


def _rvo2_orca(pol: Policy, tau_s: float, max_neighbors: int) -> Policy:
    """The policy with every ORCA term as RVO2 runs it: obstacle horizon τ_O = ``tau_s`` (RVO2's
    obstacle lines; UMANS's ORCA, τ_O = 0, walks into walls and only contact forces push it back)
    and only the ``max_neighbors`` nearest neighbours in range (0: all of them, as UMANS)."""
    costs = tuple(dataclasses.replace(c, timeHorizonObst=tau_s, maxNeighbors=max_neighbors)
                  if c.name == "ORCA" else c for c in pol.costs)
    return dataclasses.replace(pol, costs=costs)


def _reference_length(start, wps, tol) -> float:
    pts = np.array((start,) + tuple(wps))
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()) - tol


def build_scenario(spec: EpisodeSpec) -> ChallengeScenario:
    """The concrete crowd (simulator :class:`Scenario`) and robot task of ``spec``; same seed →
    same scenario."""
    rng = np.random.default_rng([spec.seed, LAYOUTS.index(spec.layout), FLOWS.index(spec.flow),
                                 int(round(spec.density_ppm2 * 1000))])
    pol = _rvo2_orca(dataclasses.replace(crowd_policy(spec.policy), id=0),
                     spec.obstacle_horizon_s, spec.crowd_max_neighbors)
    obstacles: list[np.ndarray] = []
    standing: list[tuple[float, float]] = []
    if spec.layout == "circle":
        world = World()
        start, wps = (0.0, -CIRCLE_RADIUS_M), ((0.0, CIRCLE_RADIUS_M),)
        limit = spec.resolved_time_limit_s(_reference_length(start, wps,
                                                             spec.robot.goal_tolerance_m))
        people, pol = _crowdnav_humans(_circle_crowd(spec, start, wps[-1]), pol)
    elif spec.layout in ("open", "pillars"):
        world = World("toric", WIDTH_M, HEIGHT_M)
        start, wps = (-5.0, 0.0), ((5.0, 0.0),)
        limit = spec.resolved_time_limit_s(_reference_length(start, wps,
                                                             spec.robot.goal_tolerance_m))
        if spec.layout == "pillars":
            obstacles = [_square(-2.0, 0.4, 0.3), _square(2.0, -0.5, 0.3),
                         np.array([[-0.5, 1.2], [0.5, 1.2]])]
            standing = [(0.0, -0.6), (3.5, 0.8)]
        keep = [(start[0], start[1], 1.0), (wps[-1][0], wps[-1][1], 1.0)] + \
            [(float(o[:, 0].mean()), float(o[:, 1].mean()), 0.9) for o in obstacles] + \
            [(x, y, 0.6) for x, y in standing]
        people = _torus_crowd(spec, rng, keep)
    else:
        world = World()
        walls, pillars, standing, lanes, start, wps = _corridor_geometry()
        limit = spec.resolved_time_limit_s(_reference_length(start, wps,
                                                             spec.robot.goal_tolerance_m))
        obstacles = walls + pillars
        people = []
        lane_h = HEIGHT_M / 3
        for k, (y, lane_dir) in enumerate(lanes):
            x0, x1 = -WIDTH_M / 2 + 0.8, WIDTH_M / 2 - 0.8
            # the streams of the first and last lane end 1 m clear of the robot's start and goal
            # (not where the robot stands: people would walk into it to leave there)
            if k == 0:
                x0 = start[0] + spec.robot.radius_m + PERSON_RADIUS_M + 1.0
            if k == len(lanes) - 1:
                x1 = wps[-1][0] - spec.robot.radius_m - PERSON_RADIUS_M - 1.0
            lo, hi = y - lane_h / 2 + 0.35, y + lane_h / 2 - 0.35
            if spec.flow == "crossing":  # two counter-flowing half-lanes the robot must cut across
                parts = [((x0, x1, (lo + hi) / 2, hi), 1.0), ((x0, x1, lo, (lo + hi) / 2), -1.0)]
            else:
                sign = {"facing": -lane_dir, "same": lane_dir, "random": "random"}[spec.flow]
                parts = [((x0, x1, lo, hi), sign)]
            for rect, sign in parts:
                people += _stream(rng, rect=rect, axis=0, sign=sign, density=spec.density_ppm2,
                                  horizon_s=limit, speed_mps=spec.crowd_speed_mps)
        # nobody starts on a pillar, a standing person or the robot's start or goal
        keep = [(float(o[:, 0].mean()), float(o[:, 1].mean()), 0.65) for o in pillars] + \
               [(x, y, 0.55) for x, y in standing] + [(start[0], start[1], 1.0),
                                                      (wps[-1][0], wps[-1][1], 1.0)]
        people = [p for p in people if p["start_time_s"] > 0 or all(
            np.hypot(p["position"][0] - x, p["position"][1] - y) > r for x, y, r in keep)]
    people += [_person(s, None, 0.0) for s in standing]
    agents = tuple(AgentSpec(id=k + 1, policy_id=0, **p) for k, p in enumerate(people))
    crowd = Scenario(name=spec.id, dt_s=spec.dt_s, end_time_s=limit, world=world,
                     policies={0: pol}, agents=agents, obstacles=tuple(obstacles),
                     source=f"crowdkit.challenge:{spec.id}",
                     symmetry_breaking_mps=0.0 if spec.layout == "circle" else None)
    return ChallengeScenario(id=spec.id, crowd=crowd, robot=spec.robot, start=start, waypoints=wps,
                             crowd_reacts=spec.crowd_reacts, time_limit_s=limit,
                             buffer_m=BUFFER_M, entry_waits=spec.layout == "s_corridor",
                             time_convention=spec.time_convention)


def protocol_record(grid: ChallengeGrid) -> dict:
    """The protocol of ``grid`` as its scenarios run it, read from the scenarios built for each
    layout (seed of the grid's first episode of that layout): the people's bodies, preferred
    speeds and policy (every cost term's parameters), the robot, time limit and conventions."""
    layouts = {}
    for spec in grid.episodes():
        if spec.layout in layouts:
            continue
        sc = build_scenario(spec)
        walking = [a for a in sc.crowd.agents if a.goal is not None]
        (pol,) = sc.crowd.policies.values()
        layouts[spec.layout] = {
            "person_radius_m": sorted({round(a.radius_m - sc.buffer_m, 9) for a in walking}),
            "simulated_radius_buffer_m": sc.buffer_m,
            "preferred_speed_mps": ("1.0 (CrowdNav)" if spec.layout == "circle" else
                                    f"N({spec.crowd_speed_mps}, 0.15) clipped to ±0.4"),
            "crowd_policy": spec.policy, "optimization": pol.method,
            "costs": [{"name": c.name, **{k: v for k, v in dataclasses.asdict(c).items()
                                          if k not in ("goals", "far_goals")}}
                      for c in pol.costs],
            "contact_force_scale": pol.contact_force_scale,
            "symmetry_breaking_mps": sc.crowd.symmetry_breaking_eps,
            "entry_waits": sc.entry_waits,
            "time_limit_s": sc.time_limit_s,
            "seeding": (f"CrowdNav's test cases: numpy legacy seed "
                        f"{CROWDNAV_TEST_SEED_OFFSET} + seed" if spec.layout == "circle"
                        else "numpy default_rng([seed, layout, flow, "
                        "density])"),
        }
    return {"robot": dataclasses.asdict(grid.robot), "dt_s": grid.dt_s,
            "time_limit": grid.time_limit_s if grid.time_limit_s is not None
            else f"{grid.time_limit_factor} x ideal time",
            "time_convention": grid.time_convention, "crowd_reacts": grid.crowd_reacts,
            "seeds": list(grid.seeds), "layouts": layouts}
