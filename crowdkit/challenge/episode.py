"""Episodes: a controller drives the robot through one scenario's crowd; its table and metrics.

- **The crowd reacts** (``crowd_reacts=True``): the robot is one more agent of the
  :class:`~crowdkit.sim.Simulation` (only its public API is used), so every crowd policy sees it
  as a neighbour and contact forces push people away from it. Its policy is one cost function,
  :class:`_Commanded`, whose closed-form minimum calls the controller on the step's state
  (``StepContext``) and returns the commanded velocity; with no contact force on the robot and
  its drive's limits as the agent's, the engine moves it by exactly the command (x ← x + vΔt).
  Its simulator goal is far away; the episode stops when it enters the goal disk.
- **The crowd ignores the robot**: the crowd is simulated once, alone, and the robot moves
  through the recorded frames.

Either way the robot-free run of the same scenario and seed is the baseline of the crowd's
disturbance, and both runs apply the corridor streams' rules before each step (entry waits,
leaving past the goal's line). A step's observation is the state at its start, as the
simulator's policies see it. The table is :mod:`crowdkit.challenge.recording`'s.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pandas as pd
from numba import njit

from crowdkit import schema as S
from crowdkit.challenge.controllers import Controller, Observation, limit_velocity
from crowdkit.challenge.metrics import WALL_TOUCH_M, episode_metrics, step_contact
from crowdkit.challenge.recording import (
    ROBOT_ID,
    episode_table,
    frame0_columns,
    lidar_scans,
    robot_columns,
    stack_columns,
    take_rows,
)
from crowdkit.challenge.scenarios import ChallengeScenario, EpisodeSpec, build_scenario
from crowdkit.errors import InputError
from crowdkit.geometry import min_seg_dist, obstacle_vertices, polygon_edges, segment_touch
from crowdkit.sim import AgentSpec, Policy, Simulation
from crowdkit.sim.costs import CostFunction


@dataclass(frozen=True, eq=False)
class Episode:
    """One run: the canonical table (robot rows ``is_robot``), metrics, optional LiDAR scans."""

    scenario_id: str
    controller: str
    seed: int
    trajectories: pd.DataFrame
    metrics: dict[str, float]
    # frame (K,), ranges (K, n_rays), hit_kind (K, n_rays)
    scans: dict[str, np.ndarray] | None = None


@njit(cache=True)
def _touches_person(p0, dp, q0, pos, rad, act, removed, was_on, buf, robot_r, size):
    """:func:`~crowdkit.challenge.metrics.step_contact` of the robot's step (from p0 by dp)
    against the people ``act`` moved from ``q0`` to ``pos``: the steps the metrics sweep, no more
    (not an entrant's first step, not a person leaving at the step); bodies are the simulator's
    radii less ``buf``. The displacement is the one the trajectories record (contact forces move
    a person off v Δt)."""
    on = np.empty(act.shape[0], dtype=np.int64)
    n = 0
    for jj in range(act.shape[0]):
        if was_on[jj] and not removed[act[jj]]:
            on[n] = jj
            n += 1
    on = on[:n]
    idx = act[on]
    radius = np.empty(n)
    for q in range(n):
        radius[q] = rad[idx[q]] - buf + robot_r
    return step_contact(p0, dp, q0[on], pos[idx], radius, size)


@njit(cache=True)
def _distance(a, b):
    return np.hypot(a[0] - b[0], a[1] - b[1])


class _Robot:
    """The robot's state and task: waypoints, limits, the controller, the record of its steps.

    The commanded motion is cut at the first touch of a wall or pillar (the robot cannot pass
    through them): it stops there, touching (clearance 0)."""

    def __init__(self, sc: ChallengeScenario, controller: Controller, segments: np.ndarray):
        self.sc, self.ctrl, self.segs = sc, controller, segments
        self.obstacles = obstacle_vertices(sc.crowd.obstacles)
        self.wps = np.asarray(sc.waypoints, dtype=np.float64).reshape(-1, 2)  # the last: the goal
        self.pos = np.asarray(sc.start, dtype=np.float64).copy()
        self.vel = np.zeros(2)
        self.wp = 0
        self.k = 0
        self.done = False
        self.given: np.ndarray | None = None
        self.rows = [(0, self.pos.copy(), self.vel.copy())]

    @property
    def waypoint(self) -> np.ndarray:
        return self.wps[self.wp].copy()

    def observe(self, people_xy, people_v, people_r) -> Observation:
        """What the controller sees at the start of this step (the waypoint advanced first)."""
        sc, rb = self.sc, self.sc.robot
        wps = self.wps
        while self.wp < len(wps) - 1 and _distance(wps[self.wp], self.pos) <= rb.waypoint_radius_m:
            self.wp += 1
        if sc.torus is not None and len(people_xy):
            size = np.asarray(sc.torus)
            rel = people_xy - self.pos
            people_xy = self.pos + rel - size * np.round(rel / size)
        return Observation(t_s=self.k * sc.dt_s, dt_s=sc.dt_s, position=self.pos.copy(),
                           velocity=self.vel.copy(), goal=self.waypoint,
                           is_final_goal=self.wp == len(wps) - 1, radius_m=rb.radius_m,
                           max_speed_mps=rb.max_speed_mps, max_accel_mps2=rb.max_accel_mps2,
                           people_xy=people_xy, people_v=people_v, people_radius_m=people_r,
                           segments=self.segs, obstacles=self.obstacles)

    def command(self, people_xy, people_v, people_r) -> np.ndarray:
        """The controller's command on this step's observation (or ``given``, set from outside
        for one step), as the drive and the walls let it happen; the robot moves by it."""
        obs = self.observe(people_xy, people_v, people_r)
        sc, rb = self.sc, self.sc.robot
        cmd = self.ctrl.act(obs) if self.given is None else self.given
        self.given = None
        v = limit_velocity(cmd, v_current=self.vel, max_speed_mps=rb.max_speed_mps,
                           max_accel_mps2=rb.max_accel_mps2, dt_s=sc.dt_s)
        s_hit = segment_touch(self.pos, v * sc.dt_s, rb.radius_m, self.segs)
        if s_hit <= 1.0:
            v = v * s_hit
        # the state after this step (what the engine computes for a rigid commanded agent)
        self.vel = v
        self.pos = self.pos + v * sc.dt_s
        self.k += 1
        self.rows.append((self.k, self.pos.copy(), v.copy()))
        wps = self.wps
        self.done = self.wp == len(wps) - 1 and _distance(wps[-1], self.pos) <= rb.goal_tolerance_m
        return v


@dataclass(frozen=True, eq=False)
class _Commanded(CostFunction):
    """Cost function of the robot agent: its minimum is the controller's command (see module)."""

    robot: _Robot | None = None
    name: ClassVar[str] = "ChallengeRobotCommand"

    def _command(self, ctx, sel) -> np.ndarray:
        i = int(sel[0])
        others = slice(1, None) if i == 0 else np.delete(np.arange(ctx.pos.shape[0]), i)
        return self.robot.command(ctx.pos[others], ctx.vel[others],
                                  ctx.rad[others] - self.robot.sc.buffer_m)

    def global_minimum(self, ctx, sel):
        if sel.shape[0] != 1:
            raise InputError("the robot policy must drive exactly one agent")
        return self._command(ctx, sel)[None, :]

    def cost(self, ctx, sel, cand):
        raise InputError("the robot policy must use OptimizationMethod='global'")


ENTRY_CLEARANCE_M = 0.1  # a newcomer enters only this clear of everybody (0.2 m of the robot)


@njit(cache=True)
def _near_any(k, others, m, pos, rad, clearance):
    """Is agent k less than ``clearance`` body to body from one of ``others[:m]``?"""
    for q in range(m):
        j = others[q]
        dx = pos[k, 0] - pos[j, 0]
        dy = pos[k, 1] - pos[j, 1]
        far = clearance + rad[j] + rad[k] + 1e-9  # ‖d‖ ≥ |d_x|, |d_y|: a cheap test first
        if abs(dx) < far and abs(dy) < far and math.hypot(dx, dy) - rad[j] - rad[k] < clearance:
            return True
    return False


@njit(cache=True)
def _entry_waits(started, removed, start, pos, rad, time, dt, ri, p, robot_r, clearance):
    """The entry waits of :func:`_crowd_rules` (``start`` updated in place)."""
    is_due = ~started & (start <= time + 1e-9) & ~removed
    if ri >= 0:
        is_due[ri] = False
    due = np.flatnonzero(is_due)
    if due.shape[0] == 0:
        return
    due = due[np.argsort(start[due], kind="mergesort")]  # stable: ties in index order
    is_present = started & ~removed
    if ri >= 0:
        is_present[ri] = False
    present = np.flatnonzero(is_present)
    admitted = np.empty(due.shape[0], dtype=np.int64)
    n_adm = 0
    for k in due:
        blocked = False
        if p is not None:
            blocked = math.hypot(pos[k, 0] - p[0], pos[k, 1] - p[1]) < rad[k] + robot_r + 0.2
        if blocked or _near_any(k, present, present.shape[0], pos, rad, clearance) or \
                _near_any(k, admitted, n_adm, pos, rad, clearance):
            start[k] = time + dt
        else:
            admitted[n_adm] = k
            n_adm += 1


def _origins(simu: Simulation) -> np.ndarray:
    """Every agent's start position (the simulator keeps only the current ones)."""
    return np.array([a.position for a in simu.scenario.agents], dtype=np.float64).reshape(-1, 2)


@njit(cache=True)
def _leave_past_goal_kernel(remove_at_goal, started, removed, pos, goal, origin, reach_time,
                            time):
    """The leaving of :func:`_crowd_rules` (``removed``, ``reach_time`` updated in place)."""
    for i in range(pos.shape[0]):
        if remove_at_goal[i] and started[i] and not removed[i] and \
                (pos[i, 0] - goal[i, 0]) * (goal[i, 0] - origin[i, 0]) \
                + (pos[i, 1] - goal[i, 1]) * (goal[i, 1] - origin[i, 1]) >= 0.0:
            removed[i] = True
            if np.isnan(reach_time[i]):
                reach_time[i] = time


@njit(cache=True)
def _rules_kernel(remove_at_goal, started, removed, start, pos, goal, origin, reach_time, rad,
                  time, dt, ri, p, robot_r, clearance, waits):
    """:func:`_crowd_rules` on the simulator's arrays."""
    _leave_past_goal_kernel(remove_at_goal, started, removed, pos, goal, origin, reach_time, time)
    moving = np.empty(pos.shape[0], dtype=np.int64)
    m = 0
    for i in range(pos.shape[0]):  # the simulator's own rule: started or due, not removed
        if (started[i] or start[i] <= time + 1e-9) and not removed[i] and i != ri:
            moving[m] = i
            m += 1
    if waits:
        _entry_waits(started, removed, start, pos, rad, time, dt, ri, p, robot_r, clearance)
    return moving[:m]


def _crowd_rules(simu: Simulation, origin: np.ndarray, p, radius_m: float, ri: int,
                 waits: bool) -> np.ndarray:
    """The corridor streams' rules, applied to the simulator's state before each step:

    - people who leave at their goal leave once they have passed the line through it across
      their way (``origin`` → goal): a person pushed aside by others would otherwise miss the
      goal's disk (its radius) and turn back into the crowd behind it;
    - then, with ``waits`` (the corridor's streams, ``ChallengeScenario.entry_waits``), a
      newcomer whose entry spot is not clear waits one step (people do not appear on top of
      anybody): clear means ``ENTRY_CLEARANCE_M`` body to body from every agent present and
      from the newcomers admitted before it (in order of start time), and 0.2 m from the robot's
      body at ``p`` (None: no robot); ``ri`` is the robot's agent index (−1: none).

    Returns the agents, the robot excluded, that the step was to move before the waits (those
    held are not started after it)."""
    return _rules_kernel(simu.remove_at_goal, simu.started, simu.removed, simu.start, simu.pos,
                         simu.goal, origin, simu.reach_time, simu.rad, simu.time, simu.dt, ri, p,
                         radius_m, ENTRY_CLEARANCE_M, waits)


class RobotFreeCrowd:
    """The robot-free crowd of a scenario, simulated only as far as asked (and once for all
    the controllers run in it): ``self(n)`` is its table of frames 0..n."""

    def __init__(self, sc: ChallengeScenario, seed: int):
        self.sim = Simulation(sc.crowd, seed=seed)
        self.waits = sc.entry_waits
        self.origin = _origins(self.sim)
        self.f0 = frame0_columns(sc)
        self.tab: pd.DataFrame | None = None

    def __call__(self, n: int) -> pd.DataFrame:
        if self.sim.steps_done < n:
            while self.sim.steps_done < n:  # the episode's crowd rules, without the robot
                _crowd_rules(self.sim, self.origin, None, 0.0, -1, self.waits)
                self.sim.step()
            self.tab = None
        if self.tab is None:
            self.tab = pd.DataFrame(stack_columns([self.f0, self.sim.table_columns()]))
        return self.tab[self.tab[S.FRAME] <= n]


def robot_free_crowd(sc: ChallengeScenario, *, seed: int = 0, n_steps: int | None = None
                     ) -> pd.DataFrame:
    """The crowd of ``sc`` without the robot, frames 0..n_steps (default: the time limit)."""
    n = int(np.ceil(sc.time_limit_s / sc.dt_s - 1e-9)) if n_steps is None else int(n_steps)
    return RobotFreeCrowd(sc, seed)(n)


class EpisodeRun:
    """One episode, step by step: :func:`run_scenario`'s loop, and the Gymnasium environment's.

    Each step: :meth:`begin_step` applies the crowd's rules (and, ``observe=True``, returns the
    robot's :class:`Observation`, the one its controller gets), :meth:`end_step` moves the robot
    by the controller's command or by a ``command`` given from outside, and the crowd; the
    episode is over (:attr:`over`) at the goal, the time limit or, ``end_on_collision``, the
    first contact. :meth:`episode` gives the table and metrics.
    """

    def __init__(self, sc: ChallengeScenario, controller: Controller, *, seed: int = 0,
                 end_on_collision: bool = True, baseline=None):
        if not isinstance(controller, Controller):
            raise InputError("controller must be a crowdkit.challenge Controller, got "
                             f"{controller!r}")
        self.sc, self.controller, self.seed = sc, controller, seed
        self.end_on_collision, self.baseline = end_on_collision, baseline
        self.n_max = int(np.ceil(sc.time_limit_s / sc.dt_s - 1e-9))
        self.segs = polygon_edges(sc.crowd.obstacles)
        self.robot = _Robot(sc, controller, self.segs)
        rb, buf = sc.robot, sc.buffer_m
        if sc.crowd_reacts:
            pid = max(sc.crowd.policies) + 1
            pol = Policy(id=pid, costs=(_Commanded(range=0.0, robot=self.robot),), method="global",
                         contact_force_scale=0.0)
            # limits are the controller runner's (limit_velocity); the engine moves it as commanded
            agent = AgentSpec(position=sc.start, goal=sc.waypoints[0], policy_id=pid, id=ROBOT_ID,
                              radius_m=rb.radius_m + buf, pref_speed=rb.max_speed_mps,
                              max_speed=1e12, max_acceleration=1e12)
            scen = dataclasses.replace(sc.crowd, policies={**sc.crowd.policies, pid: pol},
                                       agents=(agent,) + tuple(sc.crowd.agents))
            self.simu = Simulation(scen, seed=seed)
            self.ri = 0
        else:
            self.simu = Simulation(sc.crowd, seed=seed)
            self.ri = -1
        self.size = np.zeros(2) if sc.torus is None else np.asarray(sc.torus, dtype=np.float64)
        self.origin = _origins(self.simu)
        self.contact = False  # the run stopped at a contact

    @property
    def over(self) -> bool:
        return self.contact or self.robot.done or self.simu.steps_done >= self.n_max

    def begin_step(self, observe: bool = False) -> Observation | None:
        simu, rb, buf = self.simu, self.sc.robot, self.sc.buffer_m
        if self.ri >= 0:
            simu.goal[self.ri] = self.robot.waypoint  # the crowd sees where the robot is heading
        self.act = _crowd_rules(simu, self.origin, self.robot.pos, rb.radius_m, self.ri,
                                self.sc.entry_waits)
        if not observe:
            return None
        if self.ri < 0:
            idx = self.act
        else:  # the people the engine's step will gather (its entry rule), the robot left out
            on = (simu.started | (simu.start <= simu.time + 1e-9)) & ~simu.removed
            on[self.ri] = False
            idx = np.flatnonzero(on)
        self.obs_idx = idx
        return self.robot.observe(simu.pos[idx], simu.vel[idx], simu.rad[idx] - buf)

    def end_step(self, command=None) -> None:
        simu, rb, buf, act = self.simu, self.sc.robot, self.sc.buffer_m, self.act
        q0 = simu.pos[act]
        was_on = simu.started[act]  # an entrant's first step is no recorded motion
        p0 = self.robot.pos  # the step rebinds robot.pos (never writes into it)
        self.robot.given = None if command is None else np.asarray(command, dtype=np.float64)
        if self.ri < 0:
            self.robot.command(q0, simu.vel[act], simu.rad[act] - buf)
        simu.step()
        if self.end_on_collision:
            robot = self.robot
            if _touches_person(p0, robot.pos - p0, q0, simu.pos, simu.rad, act, simu.removed,
                               was_on, buf, rb.radius_m, self.size):
                self.contact = True
            elif len(self.segs) and min_seg_dist(robot.pos[0], robot.pos[1], self.segs) \
                    - rb.radius_m <= WALL_TOUCH_M:
                self.contact = True

    def episode(self, *, lidar_every: int = 0, sensor=None) -> Episode:
        """The episode so far: its canonical table, metrics and (``lidar_every``) scans."""
        sc, simu, robot = self.sc, self.simu, self.robot
        dt, rb, buf = sc.dt_s, sc.robot, sc.buffer_m
        radii = {int(a.id): float(a.radius_m) - buf for a in sc.crowd.agents}  # bodies
        f0 = frame0_columns(sc)
        n = simu.steps_done
        crowd = simu.table_columns()
        crowd = take_rows(crowd, crowd[S.AGENT_ID] != ROBOT_ID)
        baseline = self.baseline
        if not sc.crowd_reacts:
            baseline = pd.DataFrame(stack_columns([f0, crowd]))
        elif baseline is None:
            baseline = self.baseline = RobotFreeCrowd(sc, self.seed)
        base_tab = baseline(n) if callable(baseline) else baseline[baseline[S.FRAME] <= n]
        name = self.controller.name
        traj = episode_table([f0, crowd, robot_columns(robot.rows, dt)], sc=sc, controller=name)
        m = episode_metrics(traj, goal=sc.goal, reference_length_m=sc.reference_length_m,
                            robot_radius_m=rb.radius_m, max_speed_mps=rb.max_speed_mps,
                            goal_tolerance_m=rb.goal_tolerance_m, person_radius_m=radii,
                            segments=self.segs, torus=sc.torus, baseline=base_tab,
                            time_limit_s=sc.time_limit_s, time_convention=sc.time_convention)
        m["n_people"] = float(len(radii))
        m["n_frames"] = float(n + 1)
        scans = lidar_scans(traj, self.segs, lidar_every, sc.torus, sensor) \
            if lidar_every > 0 else None
        return Episode(scenario_id=sc.id, controller=name, seed=self.seed, trajectories=traj,
                       metrics=m, scans=scans)


def run_scenario(sc: ChallengeScenario, controller: Controller, *, seed: int = 0,
                 lidar_every: int = 0, end_on_collision: bool = True,
                 baseline=None, sensor=None) -> Episode:
    """Run ``controller`` in the concrete scenario ``sc`` (see the module docstring).

    The episode ends at the goal, at the time limit, or (``end_on_collision``, CrowdNav) at the
    first contact with a person or an obstacle, found by the swept check of every step
    (``crowdkit.challenge.metrics``); otherwise it runs on and counts contacts. ``baseline``: the
    robot-free crowd (:func:`robot_free_crowd`, at least as long as this episode, or a callable
    n → its frames 0..n), computed here when not given. ``lidar_every`` > 0 adds a robot LiDAR
    scan every that many frames, with ``sensor`` (a crowdkit.sensing.LidarSensor; default: its
    defaults).
    """
    run = EpisodeRun(sc, controller, seed=seed, end_on_collision=end_on_collision,
                     baseline=baseline)
    while not run.over:
        run.begin_step()
        run.end_step()
    return run.episode(lidar_every=lidar_every, sensor=sensor)


def run_episode(spec: EpisodeSpec, controller: Controller, *, seed: int | None = None,
                lidar_every: int = 0, end_on_collision: bool = True, sensor=None) -> Episode:
    """Build ``spec`` (with ``seed``, default ``spec.seed``) and run ``controller`` in it."""
    if not isinstance(spec, EpisodeSpec):
        raise InputError(f"spec must be an EpisodeSpec, got {type(spec).__name__}")
    if seed is not None:
        spec = dataclasses.replace(spec, seed=int(seed))
    return run_scenario(build_scenario(spec), controller, seed=spec.seed, lidar_every=lidar_every,
                        end_on_collision=end_on_collision, sensor=sensor)
