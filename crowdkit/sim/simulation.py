"""The step loop (UMANS ``WorldBase::DoStep``) over structure-of-arrays agent state.

Per step of length Δt:
1. agents whose start time has come enter the world;
2. neighbours within the largest policy range (and 2·r_max, for contacts) on a grid;
3. v_p = v_pref (g − x)/‖g − x‖, or 0 when ‖g − x‖ ≤ r (goal reached);
4. each policy gives v_new = clamp(v_c + clamp(a*, a_max) Δt, v_max)  (see ``policy``);
5. contact forces F_c = Σ scale · overlap · n̂ over overlapping agents and obstacle edges;
6. semi-implicit Euler: v ← v_new + F_c/m Δt with m = 80 kg, x ← x + v Δt (toric: wrap into
   [−w/2, w/2] × [−h/2, h/2]); viewing direction ← unit((2v + v_p)/3) when ‖·‖² > 0.01;
7. t ← t + Δt; agents with ``remove_at_goal`` that reached their goal leave (no row that step).

Constants of UMANS 2020: contact mass 80 kg, ``ContactForceScale`` 5000 (62.5 m/s² per metre of
overlap). Randomness comes from one ``numpy`` generator seeded by ``seed``. ``Scenario.umans_bugs``
(CLI ``--umans-bugs``) rounds the state to float32 after every step and orders the neighbour
lists nearest first, as UMANS. ``prevent_overlaps`` (not in UMANS, off by default): after step
6 a projection (``_project_overlap_free``) limits every pair's closing speed along its centre
line to gap/Δt. Every difference from UMANS, and its measured reason: docs/simulator.md.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numba
import numpy as np
import pandas as pd
from numba import njit, prange

from crowdkit import schema as S
from crowdkit.errors import InputError
from crowdkit.geometry import nearest_on_segment, obstacle_vertices, polygon_edges
from crowdkit.sim import _jit
from crowdkit.sim._jit import kernel
from crowdkit.sim.context import StepContext
from crowdkit.sim.model import Scenario
from crowdkit.sim.neighbours import neighbour_csr

CONTACT_MASS_KG = 80.0
OVERLAP_TOLERANCE_M = 0.01


@kernel
def _contact_forces(pos, rad, scale, indptr, nbr, rel, segs, tol):
    """Contact forces Σ scale·overlap·n̂ (step 5), and the overlap statistics of the pairs i < j
    (largest overlap, pairs overlapping more than ``tol``) from the same pass."""
    n = pos.shape[0]
    out = np.zeros((n, 2))
    worst_i = np.full(n, -np.inf)
    events_i = np.zeros(n, dtype=np.int64)
    for i in prange(n):
        fx = 0.0
        fy = 0.0
        worst = -np.inf
        events = 0
        for k in range(indptr[i], indptr[i + 1]):
            d = math.sqrt(rel[k, 0] ** 2 + rel[k, 1] ** 2)
            ov = rad[i] + rad[nbr[k]] - d
            if nbr[k] > i:
                if ov > worst:
                    worst = ov
                if ov > tol:
                    events += 1
            if scale[i] > 0.0 and ov > 0.0 and d > 1e-12:
                fx -= rel[k, 0] / d * scale[i] * ov
                fy -= rel[k, 1] / d * scale[i] * ov
        worst_i[i] = worst
        events_i[i] = events
        if scale[i] <= 0.0:
            continue
        for s in range(segs.shape[0]):
            cx, cy = nearest_on_segment(pos[i, 0], pos[i, 1], segs[s, 0], segs[s, 1], segs[s, 2],
                                        segs[s, 3])
            dx = pos[i, 0] - cx
            dy = pos[i, 1] - cy
            d = math.sqrt(dx * dx + dy * dy)
            ov = rad[i] - d
            if ov > 0.0 and d > 1e-12:
                fx += dx / d * scale[i] * ov
                fy += dy / d * scale[i] * ov
        out[i, 0] = fx
        out[i, 1] = fy
    worst = -np.inf
    events = 0
    for i in range(n):
        worst = max(worst, worst_i[i])
        events += events_i[i]
    return out, worst, events


@njit(cache=True)
def _project_overlap_free(vel, rad, indptr, nbr, rel, dt, max_sweeps):
    """Velocities (in place) under which no pair closes more than its gap within the step.

    For a pair with gap g = ‖x_j − x_i‖ − R (0 when already touching) and unit normal n̂ from i
    to j, moving with (v_i − v_j)·n̂ ≤ g/Δt keeps the distance ≥ R through the whole step, since
    ‖p − Δ‖ ≥ (p − Δ)·n̂. A violating pair gets equal and opposite normal corrections (its
    tangential motion is kept); Gauss–Seidel sweeps repeat until no pair violates (at most
    ``max_sweeps``). The corrections may lift a speed slightly above v_max.
    """
    for _ in range(max_sweeps):
        worst = 0.0
        for i in range(vel.shape[0]):
            for k in range(indptr[i], indptr[i + 1]):
                j = nbr[k]
                if j <= i:
                    continue
                px = rel[k, 0]
                py = rel[k, 1]
                d = math.sqrt(px * px + py * py)
                if d < 1e-12:
                    continue
                nx = px / d
                ny = py / d
                gap = max(d - rad[i] - rad[j], 0.0)
                excess = (vel[i, 0] - vel[j, 0]) * nx + (vel[i, 1] - vel[j, 1]) * ny - gap / dt
                if excess > 0.0:
                    vel[i, 0] -= 0.5 * excess * nx
                    vel[i, 1] -= 0.5 * excess * ny
                    vel[j, 0] += 0.5 * excess * nx
                    vel[j, 1] += 0.5 * excess * ny
                    worst = max(worst, excess)
        if worst <= 1e-9:
            break


@njit(cache=True)
def _overlaps(rad, indptr, nbr, rel, tol):
    """(largest overlap r_i + r_j − d over pairs i < j, number of pairs overlapping > tol)."""
    worst = -np.inf
    events = 0
    for i in range(indptr.shape[0] - 1):
        for k in range(indptr[i], indptr[i + 1]):
            j = nbr[k]
            if j <= i:
                continue
            ov = rad[i] + rad[j] - math.sqrt(rel[k, 0] ** 2 + rel[k, 1] ** 2)
            if ov > worst:
                worst = ov
            if ov > tol:
                events += 1
    return worst, events


@njit(cache=True)
def _preferred_velocity(pos, goal, rad, pref_speed):
    """v_p = v_pref (g − x)/‖g − x‖, or 0 within one radius of the goal (step 3)."""
    n = pos.shape[0]
    vpref = np.zeros((n, 2))
    for i in range(n):
        dx = goal[i, 0] - pos[i, 0]
        dy = goal[i, 1] - pos[i, 1]
        dn = math.sqrt(dx * dx + dy * dy)
        if dn > rad[i]:
            vpref[i, 0] = dx / dn * pref_speed[i]
            vpref[i, 1] = dy / dn * pref_speed[i]
    return vpref


@njit(cache=True)
def _integrate(new_v, fc, vpref, view, pos, goal, rad, dt, toric, width, height, prevent,
               indptr, nbr, rel):
    """Steps 6–7 in one pass: v, viewing direction, x (wrapped), and who is at the goal."""
    n = pos.shape[0]
    v = np.empty((n, 2))
    for i in range(n):
        v[i, 0] = new_v[i, 0] + fc[i, 0] / CONTACT_MASS_KG * dt
        v[i, 1] = new_v[i, 1] + fc[i, 1] / CONTACT_MASS_KG * dt
    if prevent:
        _project_overlap_free(v, rad, indptr, nbr, rel, dt, 200)
    p = np.empty((n, 2))
    reached = np.empty(n, dtype=np.bool_)
    for i in range(n):
        vx = (2 * v[i, 0] + vpref[i, 0]) / 3
        vy = (2 * v[i, 1] + vpref[i, 1]) / 3
        if vx * vx + vy * vy > 0.01:
            nv = math.sqrt(vx * vx + vy * vy)
            view[i, 0] = vx / nv
            view[i, 1] = vy / nv
        px = pos[i, 0] + v[i, 0] * dt
        py = pos[i, 1] + v[i, 1] * dt
        if toric:
            px = (px + width / 2) % width - width / 2
            py = (py + height / 2) % height - height / 2
        p[i, 0] = px
        p[i, 1] = py
        gx = goal[i, 0] - px
        gy = goal[i, 1] - py
        reached[i] = math.sqrt(gx * gx + gy * gy) <= rad[i]
    return v, p, reached


@njit(cache=True)
def _enter(started, removed, start, time):
    """Step 1: agents whose start time has come are started (in place); → the active ones."""
    act = np.empty(started.shape[0], dtype=np.int64)
    m = 0
    for i in range(started.shape[0]):
        if start[i] <= time + 1e-9:
            started[i] = True
        if started[i] and not removed[i]:
            act[m] = i
            m += 1
    return act[:m]


@njit(cache=True)
def _gather(act, pos, vel, rad, goal, pref_speed, max_speed, max_acc, pidx, scale):
    """The active agents' rows of the state arrays (copies)."""
    return (pos[act], vel[act], rad[act], goal[act], pref_speed[act], max_speed[act],
            max_acc[act], pidx[act], scale[act])


@njit(cache=True)
def _scatter(act, pos, p, vel, v, view, w):
    """Copies of pos, vel, view with the active agents' rows ``act`` set to p, v, w."""
    pos = pos.copy()
    vel = vel.copy()
    view = view.copy()
    pos[act] = p
    vel[act] = v
    view[act] = w
    return pos, vel, view


@njit(cache=True)
def _arrive(act, reached, reach_time, remove_at_goal, time):
    """Step 7's bookkeeping: the first arrival times (in place); → (mask of the active agents
    that leave now, their number)."""
    gone = np.zeros(act.shape[0], dtype=np.bool_)
    n = 0
    for ii in range(act.shape[0]):
        if reached[ii]:
            i = act[ii]
            if np.isnan(reach_time[i]):
                reach_time[i] = time
            if remove_at_goal[i]:
                gone[ii] = True
                n += 1
    return gone, n


_contact_forces_serial = _contact_forces.serial  # a global name, for the kernel below


@njit(cache=True)
def _move_serial(new_v, p, rad, scale, indptr, nbr, rel, segs, tol, vpref, view, goal, dt, toric,
                 width, height, prevent):
    fc, worst, events = _contact_forces_serial(p, rad, scale, indptr, nbr, rel, segs, tol)
    v, p, reached = _integrate(new_v, fc, vpref, view, p, goal, rad, dt, toric, width, height,
                               prevent, indptr, nbr, rel)
    return v, p, reached, worst, events


def _move(new_v, p, rad, scale, indptr, nbr, rel, segs, tol, vpref, view, goal, dt, toric, width,
          height, prevent):
    """Steps 5–7: contact forces (and the overlap statistics of :func:`_contact_forces`), then
    :func:`_integrate`; one compiled call with the serial kernels."""
    if not _jit.is_parallel():
        return _move_serial(new_v, p, rad, scale, indptr, nbr, rel, segs, tol, vpref, view, goal,
                            dt, toric, width, height, prevent)
    fc, worst, events = _contact_forces(p, rad, scale, indptr, nbr, rel, segs, tol)
    return (*_integrate(new_v, fc, vpref, view, p, goal, rad, dt, toric, width, height, prevent,
                        indptr, nbr, rel), worst, events)


@dataclass(frozen=True)
class SimulationResult:
    """What :meth:`Simulation.run` returns: the canonical table and summary metrics."""

    trajectories: pd.DataFrame
    metrics: dict[str, float]


class Simulation:
    """A running scenario: call :meth:`step` or :meth:`run`; read :meth:`trajectories`.

    ``threads`` > 1 runs the prange-parallel kernels (same results; only faster when the cores
    are otherwise idle, see ``crowdkit.sim._jit``); ``prevent_overlaps`` adds the
    non-penetration projection described in the module docstring.
    """

    def __init__(self, scenario: Scenario, *, seed: int = 0, threads: int = 1,
                 prevent_overlaps: bool = False):
        if threads < 1:
            raise InputError(f"threads must be ≥ 1, got {threads}")
        self.scenario = scenario
        self.dt = float(scenario.dt_s)
        self.threads = min(int(threads), numba.config.NUMBA_NUM_THREADS)
        self.rng = np.random.default_rng(seed)
        self.world = scenario.world
        self.policies = [scenario.policies[k] for k in sorted(scenario.policies)]
        pindex = {p.id: k for k, p in enumerate(self.policies)}
        agents = scenario.agents
        n = len(agents)
        for a in agents:
            if a.policy_id not in pindex:
                raise InputError(f"agent {a.id} uses unknown policy id {a.policy_id}")
        self.ids = _assign_ids([a.id for a in agents])
        self.pos = np.array([a.position for a in agents], dtype=np.float64).reshape(n, 2)
        self.goal = np.array([a.goal if a.goal is not None else a.position for a in agents],
                             dtype=np.float64).reshape(n, 2)
        self.vel = np.zeros((n, 2))
        self.rad = np.array([a.radius_m for a in agents], dtype=np.float64)
        self.pref_speed = np.array([a.pref_speed for a in agents], dtype=np.float64)
        self.max_speed = np.array([a.max_speed for a in agents], dtype=np.float64)
        self.max_acc = np.array([a.max_acceleration for a in agents], dtype=np.float64)
        self.start = np.array([a.start_time_s for a in agents], dtype=np.float64)
        self.remove_at_goal = np.array([a.remove_at_goal for a in agents], dtype=bool)
        if scenario.umans_bugs:  # UMANS reads every agent number into a float
            for name in ("pos", "goal", "rad", "pref_speed", "max_speed", "max_acc"):
                setattr(self, name, getattr(self, name).astype(np.float32).astype(np.float64))
        self.pidx = np.array([pindex[a.policy_id] for a in agents], dtype=np.int64)
        self.scale = np.array([p.contact_force_scale for p in self.policies])[self.pidx] \
            if n else np.zeros(0)
        d = self.goal - self.pos
        nd = np.linalg.norm(d, axis=1)
        self.view = np.where(nd[:, None] > 0, d / np.maximum(nd, 1e-300)[:, None], [1.0, 0.0])
        self.started = np.zeros(n, dtype=bool)
        self.removed = np.zeros(n, dtype=bool)
        self.reach_time = np.full(n, np.nan)
        self.segs = polygon_edges(scenario.obstacles)
        self.obstacles = obstacle_vertices(scenario.obstacles)
        rmax = float(self.rad.max()) if n else 0.0
        self.prevent_overlaps = bool(prevent_overlaps)
        reach = 2 * rmax
        if self.prevent_overlaps and n:  # pairs that can meet within one step
            reach += 2 * float(self.max_speed.max()) * self.dt * 1.5 + 1e-6
        self.search_radius = max([p.interaction_range for p in self.policies] + [reach])
        self.time = 0.0
        self.steps_done = 0
        self.agent_steps = 0
        self.overlap_events = 0
        self.max_overlap_m = 0.0
        self.min_clearance_m = math.inf  # min over steps and pairs of d − r_i − r_j
        self._rows: list[tuple] = []

    # -- neighbours and overlaps ---------------------------------------------------------
    def _neighbours(self, p: np.ndarray):
        w = self.world
        return neighbour_csr(p, self.search_radius, toric=w.is_toric,
                             width_m=w.width_m or 0.0, height_m=w.height_m or 0.0,
                             by_distance=self.scenario.umans_bugs)

    def _count_overlaps(self, rad, indptr, nbr, rel):
        if nbr.size:
            self._add_overlaps(*_overlaps(rad, indptr, nbr, rel, OVERLAP_TOLERANCE_M))

    def _add_overlaps(self, worst: float, events: int) -> None:
        if math.isfinite(worst):
            self.max_overlap_m = max(self.max_overlap_m, float(worst))
            self.min_clearance_m = min(self.min_clearance_m, -float(worst))
        self.overlap_events += int(events)

    # -- the loop ------------------------------------------------------------------------
    def step(self) -> None:
        """Advance the simulation by one Δt."""
        if self.threads > 1:  # the serial kernels do not read numba's thread count
            numba.set_num_threads(self.threads)
        _jit.set_parallel(self.threads > 1)
        dt = self.dt
        act = _enter(self.started, self.removed, self.start, self.time)
        everyone = act.size == self.pos.shape[0]
        reached = None
        if act.size:
            # the active agents' arrays (plain references when all are active: no copies)
            state = (self.pos, self.vel, self.rad, self.goal, self.pref_speed, self.max_speed,
                     self.max_acc, self.pidx, self.scale)
            p, v, rad, goal, pref_speed, max_speed, max_acc, pidx, scale = (
                state if everyone else _gather(act, *state))
            indptr, nbr, rel = self._neighbours(p)
            vpref = _preferred_velocity(p, goal, rad, pref_speed)
            view = self.view.copy() if everyone else self.view[act]
            ctx = StepContext(pos=p, vel=v, vpref=vpref, goal=goal, view=view,
                              rad=rad, pref_speed=pref_speed, max_speed=max_speed, max_acc=max_acc,
                              indptr=indptr, nbr=nbr, rel=rel, segs=self.segs, dt=dt, rng=self.rng,
                              symmetry_breaking_mps=self.scenario.symmetry_breaking_eps,
                              obstacles=self.obstacles)
            if len(self.policies) == 1:
                new_v = self.policies[0].new_velocity(ctx, np.arange(act.size))
            else:
                new_v = np.zeros((act.size, 2))
                for k, pol in enumerate(self.policies):
                    sel = (pidx == k).nonzero()[0]
                    if sel.size:
                        new_v[sel] = pol.new_velocity(ctx, sel)
            # the overlaps at the start of the step are counted in the contact pass
            w = self.world
            v, p, reached, worst, events = _move(
                new_v, p, rad, scale, indptr, nbr, rel, self.segs, OVERLAP_TOLERANCE_M, vpref,
                view, goal, dt, w.is_toric, float(w.width_m or 0.0), float(w.height_m or 0.0),
                self.prevent_overlaps)
            self._add_overlaps(worst, events)
            if self.scenario.umans_bugs:  # UMANS's single-precision state
                p = p.astype(np.float32).astype(np.float64)
                v = v.astype(np.float32).astype(np.float64)
            if everyone:
                self.pos, self.vel, self.view = p, v, view
            else:  # fresh arrays too: earlier rows may hold references to the old ones
                self.pos, self.vel, self.view = _scatter(act, self.pos, p, self.vel, v,
                                                         self.view, view)
            self.agent_steps += act.size
        self.time = (self.steps_done + 1) * dt
        self.steps_done += 1
        if act.size:
            gone, n_gone = _arrive(act, reached, self.reach_time, self.remove_at_goal, self.time)
            # p, v, view: the active agents' new state, fresh arrays each step (keep references)
            if n_gone:
                self.removed[act[gone]] = True
                stay = ~gone
                self._rows.append((self.steps_done, self.time, self.ids[act[stay]], p[stay],
                                   v[stay], view[stay]))
            else:
                self._rows.append((self.steps_done, self.time, self.ids if everyone else
                                   self.ids[act], p, v, view))

    def run(self, *, n_steps: int | None = None, on_step=None) -> SimulationResult:
        """Run ``n_steps`` (default ceil(end_time/Δt)) and return the table and metrics;
        ``on_step()``, when given, is called after each step (a progress bar)."""
        n_steps = self.scenario.n_steps() if n_steps is None else int(n_steps)
        if n_steps < 0:
            raise InputError(f"n_steps must be ≥ 0, got {n_steps}")
        t0 = time.perf_counter()
        for _ in range(n_steps):
            self.step()
            if on_step is not None:
                on_step()
        wall = time.perf_counter() - t0
        act = np.flatnonzero(self.started & ~self.removed)
        if act.size:
            indptr, nbr, rel = self._neighbours(self.pos[act])
            self._count_overlaps(self.rad[act], indptr, nbr, rel)
        return SimulationResult(trajectories=self.trajectories(), metrics=self._metrics(wall))

    def _metrics(self, wall_s: float) -> dict[str, float]:
        """Summary of the run. Overlaps and clearances are over pairs within the neighbour
        search radius at the start of each step and at the end: ``overlap_events`` counts pair-
        steps overlapping by more than 1 cm, ``max_overlap_m`` the largest r_i + r_j − d (≥ 0),
        ``min_clearance_m`` the smallest d − r_i − r_j (< 0: overlap); ``reached_goal`` agents
        that came within one radius of their goal, ``last_arrival_s`` the latest such arrival;
        ``mean_speed_mps`` over all rows, ``travel_speed_mps`` over each agent's steps up to its
        arrival (all steps if it never arrives)."""
        if self._rows:
            speeds = np.concatenate([np.linalg.norm(r[4], axis=1) for r in self._rows])
            ts = np.concatenate([np.full(len(r[2]), r[1]) for r in self._rows])
            order = np.argsort(self.ids)
            who = order[np.searchsorted(self.ids, np.concatenate([r[2] for r in self._rows]),
                                        sorter=order)]
            on_way = ~(ts > self.reach_time[who] + 1e-9)  # rows up to the arrival (NaN: all)
        else:
            speeds = np.zeros(0)
            on_way = np.zeros(0, dtype=bool)
        ok = ~np.isnan(self.reach_time)
        ttg = self.reach_time[ok] - self.start[ok]
        return {
            "agents": float(len(self.ids)),
            "steps": float(self.steps_done),
            "dt_s": self.dt,
            "agent_steps": float(self.agent_steps),
            "wall_time_s": wall_s,
            "agent_steps_per_s": self.agent_steps / wall_s if wall_s > 0 else float("nan"),
            "overlap_events": float(self.overlap_events),
            "max_overlap_m": self.max_overlap_m,
            "mean_speed_mps": float(speeds.mean()) if speeds.size else float("nan"),
            "travel_speed_mps": float(speeds[on_way].mean()) if on_way.any() else float("nan"),
            "reached_goal": float(ok.sum()),
            "mean_time_to_goal_s": float(ttg.mean()) if ttg.size else float("nan"),
            "last_arrival_s": float(self.reach_time[ok].max()) if ok.any() else float("nan"),
            # NaN when no pair ever came within the neighbour search radius
            "min_clearance_m": self.min_clearance_m if np.isfinite(self.min_clearance_m)
            else float("nan"),
        }

    def table_columns(self) -> dict[str, np.ndarray]:
        """The columns of :meth:`trajectories` after dataset and scene, as
        arrays, by agent then frame."""
        if self._rows:
            counts = [len(r[2]) for r in self._rows]
            frames = np.repeat(np.array([r[0] for r in self._rows], dtype=np.int64), counts)
            ts = np.repeat(np.array([r[1] for r in self._rows], dtype=np.float64), counts)
            ids = np.concatenate([r[2] for r in self._rows]).astype(np.int64)
            xy = np.concatenate([r[3] for r in self._rows])
            vv = np.concatenate([r[4] for r in self._rows])
            dd = np.concatenate([r[5] for r in self._rows])
        else:
            frames = ids = np.zeros(0, dtype=np.int64)
            ts = np.zeros(0)
            xy = vv = dd = np.zeros((0, 2))
        o = np.lexsort((frames, ids))  # by agent, then frame (stable)
        return {S.FRAME: frames[o], S.T: ts[o], S.AGENT_ID: ids[o],
                S.X: xy[o, 0], S.Y: xy[o, 1], S.VX: vv[o, 0], S.VY: vv[o, 1],
                "dir_x": dd[o, 0], "dir_y": dd[o, 1]}

    def trajectories(self, *, labels: bool = True) -> pd.DataFrame:
        """Canonical table: dataset "umans", scene = scenario name, one row per agent per step
        from t = Δt (UMANS CSV rows), plus the viewing direction ``dir_x, dir_y``; without
        the dataset and scene columns when ``labels`` is False."""
        cols = self.table_columns()
        n = len(cols[S.FRAME])
        df = pd.DataFrame({
            **({S.DATASET: S.string_column("umans", n),
                S.SCENE: S.string_column(self.scenario.name, n)} if labels else {}),
            **cols})
        df.attrs[S.META_DT] = self.dt
        df.attrs[S.META_FPS] = 1.0 / self.dt
        df.attrs[S.META_SOURCE] = self.scenario.source or self.scenario.name
        df.attrs[S.META_READER_VERSION] = "crowdkit.sim/1"
        return df


def _assign_ids(given: list[int | None]) -> np.ndarray:
    """Explicit ids are kept; the others get the smallest unused integers, in file order."""
    used = {g for g in given if g is not None}
    if len(used) != sum(g is not None for g in given):
        raise InputError("duplicate agent ids")
    out, nxt = [], 0
    for g in given:
        if g is None:
            while nxt in used:
                nxt += 1
            used.add(nxt)
            g = nxt
        out.append(g)
    return np.asarray(out, dtype=np.int64)
