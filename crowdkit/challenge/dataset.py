"""Episodes and datasets: run a controller in a scenario, record the canonical table and metrics.

How the robot is driven (only the simulator's public API is used):

- **The crowd reacts** (``crowd_reacts=True``): the robot is one more agent of the
  :class:`~crowdkit.sim.Simulation`, so every crowd policy sees it as a neighbour and contact
  forces push people away from it. Its policy is a single cost function, :class:`_Commanded`,
  whose closed-form minimum (``OptimizationMethod="global"``) calls the controller on the step's
  state (``StepContext``: positions, velocities, radii, obstacle edges of all active agents) and
  returns the commanded velocity. The robot's ``max_acceleration``/``max_speed`` are its limits and
  its policy's ``ContactForceScale`` is 0, so the engine moves it by exactly the command
  (x ← x + vΔt): the robot is rigid, people are not. Its simulator goal is a far point, so the
  engine never stops it; the episode stops when it enters the goal disk.
- **The crowd ignores the robot**: the crowd does not depend on the robot, so it is simulated
  once, alone, and the robot moves through the recorded frames.

Either way the robot-free run of the same scenario and seed is the baseline of the crowd's
disturbance. Frame 0 (t = 0) holds the initial state; frames k ≥ 1 the state after step k.
A step's observation is the state at its start, as the simulator's policies see it.

Table: dataset "challenge", scene = scenario id, robot ``agent_id`` 0 with ``is_robot`` True,
people 1…n, ``dir_x, dir_y`` (viewing direction; the robot's is its direction of motion);
``attrs`` dt_s, fps, source, reader_version and ``controller``/``crowd_reacts`` (one file per
episode: concatenating several controllers' episodes needs the controller as a key). On the
torus the people's coordinates wrap (as the simulator writes them) but the robot's do not (a
robot swept along keeps a continuous path); controllers, metrics and LiDAR use nearest images.
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import multiprocessing as mp
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np
import pandas as pd

from crowdkit import schema as S
from crowdkit.challenge.controllers import Controller, Observation, limit_velocity
from crowdkit.challenge.metrics import episode_metrics
from crowdkit.challenge.scenarios import (ChallengeGrid, ChallengeScenario, EpisodeSpec,
                                          build_scenario)
from crowdkit.errors import InputError
from crowdkit.sim import AgentSpec, Policy, Simulation
from crowdkit.sim.costs import CostFunction

DATASET_NAME = "challenge"
ROBOT_ID = 0
READER_VERSION = "crowdkit.challenge/1"


@dataclass(frozen=True, eq=False)
class Episode:
    """One run: the canonical table (robot rows ``is_robot``), metrics, optional LiDAR scans."""

    scenario_id: str
    controller: str
    seed: int
    trajectories: pd.DataFrame
    metrics: dict[str, float]
    scans: dict[str, np.ndarray] | None = None  # frame (K,), ranges (K, n_rays), hit_kind (K, n_rays)


def _polygon_segments(polys) -> np.ndarray:
    segs = []
    for p in polys:
        p = np.asarray(p, dtype=np.float64).reshape(-1, 2)
        pairs = [(p[0], p[0])] if len(p) == 1 else [(p[0], p[1])] if len(p) == 2 else \
            list(zip(p, np.roll(p, -1, axis=0)))
        segs += [np.concatenate([a, b]) for a, b in pairs]
    return np.asarray(segs, dtype=np.float64).reshape(-1, 4)


class _Robot:
    """The robot's state and task: waypoints, limits, the controller, the record of its steps."""

    def __init__(self, sc: ChallengeScenario, controller: Controller, segments: np.ndarray):
        self.sc, self.ctrl, self.segs = sc, controller, segments
        self.pos = np.asarray(sc.start, dtype=np.float64).copy()
        self.vel = np.zeros(2)
        self.wp = 0
        self.k = 0
        self.done = False
        self.rows = [(0, self.pos.copy(), self.vel.copy())]

    def command(self, people_xy, people_v, people_r) -> np.ndarray:
        sc, rb = self.sc, self.sc.robot
        wps = sc.waypoints
        while self.wp < len(wps) - 1 and np.hypot(*(np.asarray(wps[self.wp]) - self.pos)) \
                <= rb.waypoint_radius_m:
            self.wp += 1
        if sc.torus is not None and len(people_xy):
            size = np.asarray(sc.torus)
            rel = people_xy - self.pos
            people_xy = self.pos + rel - size * np.round(rel / size)
        obs = Observation(t_s=self.k * sc.dt_s, dt_s=sc.dt_s, position=self.pos.copy(),
                          velocity=self.vel.copy(), goal=np.asarray(wps[self.wp], dtype=np.float64),
                          is_final_goal=self.wp == len(wps) - 1, radius_m=rb.radius_m,
                          max_speed_mps=rb.max_speed_mps, max_accel_mps2=rb.max_accel_mps2,
                          people_xy=people_xy, people_v=people_v, people_radius_m=people_r,
                          segments=self.segs)
        v = limit_velocity(self.ctrl.act(obs), v_current=self.vel, max_speed_mps=rb.max_speed_mps,
                           max_accel_mps2=rb.max_accel_mps2, dt_s=sc.dt_s)
        # the state after this step (what the engine computes for a rigid commanded agent)
        self.vel = v
        self.pos = self.pos + v * sc.dt_s
        self.k += 1
        self.rows.append((self.k, self.pos.copy(), v.copy()))
        g = np.asarray(wps[-1])
        self.done = self.wp == len(wps) - 1 and np.hypot(*(g - self.pos)) <= rb.goal_tolerance_m
        return v


@dataclass(frozen=True, eq=False)
class _Commanded(CostFunction):
    """Cost function of the robot agent: its minimum is the controller's command (see module)."""

    robot: _Robot | None = None
    name: ClassVar[str] = "ChallengeRobotCommand"

    def _command(self, ctx, sel) -> np.ndarray:
        i = int(sel[0])
        others = np.delete(np.arange(ctx.pos.shape[0]), i)
        return self.robot.command(ctx.pos[others], ctx.vel[others], ctx.rad[others])

    def global_minimum(self, ctx, sel):
        if sel.shape[0] != 1:
            raise InputError("the robot policy must drive exactly one agent")
        return self._command(ctx, sel)[None, :]

    def cost(self, ctx, sel, cand):
        raise InputError("the robot policy must use OptimizationMethod='global'")


def _frame0(sc: ChallengeScenario) -> pd.DataFrame:
    """Rows of the people present at t = 0 (the simulator's table starts at t = Δt)."""
    ags = [a for a in sc.crowd.agents if a.start_time_s <= 1e-9]
    xy = np.array([a.position for a in ags], dtype=np.float64).reshape(-1, 2)
    g = np.array([a.goal if a.goal is not None else a.position for a in ags]).reshape(-1, 2)
    d = g - xy
    n = np.hypot(d[:, 0], d[:, 1])
    view = np.where(n[:, None] > 0, d / np.maximum(n, 1e-300)[:, None], [1.0, 0.0])
    return pd.DataFrame({S.FRAME: np.zeros(len(ags), np.int64), S.T: 0.0,
                         S.AGENT_ID: np.array([a.id for a in ags], dtype=np.int64),
                         S.X: xy[:, 0], S.Y: xy[:, 1], S.VX: 0.0, S.VY: 0.0,
                         "dir_x": view[:, 0], "dir_y": view[:, 1]})


def _canonical(parts: list[pd.DataFrame], *, sc: ChallengeScenario, controller: str) -> pd.DataFrame:
    df = pd.concat(parts, ignore_index=True)
    df = df.drop(columns=[c for c in (S.DATASET, S.SCENE) if c in df.columns])
    df.insert(0, S.SCENE, pd.array([sc.id] * len(df), dtype="string"))
    df.insert(0, S.DATASET, pd.array([DATASET_NAME] * len(df), dtype="string"))
    df[S.IS_ROBOT] = (df[S.AGENT_ID] == ROBOT_ID).to_numpy(bool)
    df = df.sort_values([S.AGENT_ID, S.FRAME], kind="stable").reset_index(drop=True)
    df.attrs = {S.META_DT: sc.dt_s, S.META_FPS: 1.0 / sc.dt_s,
                S.META_SOURCE: f"crowdkit.challenge:{sc.id}", S.META_READER_VERSION: READER_VERSION,
                "controller": controller, "crowd_reacts": bool(sc.crowd_reacts)}
    return df


def _robot_rows(robot: _Robot, dt: float) -> pd.DataFrame:
    k = np.array([r[0] for r in robot.rows], dtype=np.int64)
    xy = np.array([r[1] for r in robot.rows])
    v = np.array([r[2] for r in robot.rows])
    sp = np.hypot(v[:, 0], v[:, 1])
    # heading: the direction of motion, held while (almost) stopped; +x before the first move
    head = np.where(sp[:, None] > 1e-3, v / np.maximum(sp, 1e-300)[:, None], np.nan)
    head = pd.DataFrame(head).ffill().fillna({0: 1.0, 1: 0.0}).to_numpy()
    return pd.DataFrame({S.FRAME: k, S.T: k * dt, S.AGENT_ID: ROBOT_ID, S.X: xy[:, 0],
                         S.Y: xy[:, 1], S.VX: v[:, 0], S.VY: v[:, 1],
                         "dir_x": head[:, 0], "dir_y": head[:, 1]})


def _by_frame(df: pd.DataFrame, radii: dict[int, float], n_frames: int):
    """Per frame (0..n_frames-1): people xy, v, radius, from a robot-free table."""
    df = df.sort_values([S.FRAME, S.AGENT_ID], kind="stable")
    f = df[S.FRAME].to_numpy()
    cut = np.searchsorted(f, np.arange(n_frames + 1))
    xy = df[[S.X, S.Y]].to_numpy()
    v = df[[S.VX, S.VY]].to_numpy()
    r = df[S.AGENT_ID].map(radii).to_numpy(np.float64)
    return [(xy[a:b], v[a:b], r[a:b]) for a, b in zip(cut[:-1], cut[1:])]


def _lidar(traj: pd.DataFrame, segs: np.ndarray, every: int, torus,
           sensor=None) -> dict[str, np.ndarray]:
    from crowdkit.sensing.lidar import lidar_scan
    from crowdkit.sensing.robot import LidarSensor

    sensor = sensor or LidarSensor()  # its rays and range; pedestrians are circles of its radius

    rob = traj[traj[S.IS_ROBOT]].sort_values(S.FRAME)
    ppl = traj[~traj[S.IS_ROBOT]]
    groups = dict(tuple(ppl.groupby(S.FRAME)))
    frames, ranges, kinds = [], [], []
    for _, row in rob.iloc[::every].iterrows():
        f = int(row[S.FRAME])
        o = np.array([row[S.X], row[S.Y]])
        g = groups.get(f)
        c = np.zeros((0, 2)) if g is None else g[[S.X, S.Y]].to_numpy()
        if torus is not None and len(c):
            size = np.asarray(torus)
            c = o + (c - o) - size * np.round((c - o) / size)
        scan = lidar_scan(origin=o, heading=float(np.arctan2(row["dir_y"], row["dir_x"])),
                          centers=c, segments=segs if len(segs) else None,
                          radii=sensor.body_radius_m, n_rays=sensor.n_rays,
                          fov_deg=sensor.fov_deg, range_min=sensor.range_min_m,
                          range_max=sensor.range_max_m)
        frames.append(f)
        ranges.append(scan.ranges.astype(np.float32))
        kinds.append(scan.hit_kind.astype(np.int32))
    return {"frame": np.asarray(frames, np.int64), "ranges": np.stack(ranges),
            "hit_kind": np.stack(kinds)}


def run_scenario(sc: ChallengeScenario, controller: Controller, *, seed: int = 0,
                 lidar_every: int = 0, sensor=None) -> Episode:
    """Run ``controller`` in the concrete scenario ``sc`` (see the module docstring).

    ``lidar_every`` > 0 adds a robot LiDAR scan every that many frames, with ``sensor`` (a
    crowdkit.sensing.LidarSensor; default 720 rays, 8 m, 0.25 m circles).
    """
    if not isinstance(controller, Controller):
        raise InputError(f"controller must be a crowdkit.challenge Controller, got {controller!r}")
    dt = sc.dt_s
    n_max = int(np.ceil(sc.time_limit_s / dt - 1e-9))
    segs = _polygon_segments(sc.crowd.obstacles)
    radii = {int(a.id): float(a.radius_m) for a in sc.crowd.agents}
    # the robot-free crowd: baseline for the disturbance, and the crowd itself when it ignores
    # the robot
    base_sim = Simulation(sc.crowd, seed=seed)
    robot = _Robot(sc, controller, segs)
    f0 = _frame0(sc)
    if sc.crowd_reacts:
        rb = sc.robot
        pid = max(sc.crowd.policies) + 1
        pol = Policy(id=pid, costs=(_Commanded(range=0.0, robot=robot),), method="global",
                     contact_force_scale=0.0)
        agent = AgentSpec(position=sc.start, goal=(1e9, 1e9), policy_id=pid, id=ROBOT_ID,
                          radius_m=rb.radius_m, pref_speed=rb.max_speed_mps,
                          max_speed=rb.max_speed_mps * (1 + 1e-9),
                          max_acceleration=rb.max_accel_mps2 * (1 + 1e-9))
        scen = dataclasses.replace(sc.crowd, policies={**sc.crowd.policies, pid: pol},
                                   agents=(agent,) + tuple(sc.crowd.agents))
        live = Simulation(scen, seed=seed)
        while live.steps_done < n_max and not robot.done:
            live.step()
        n = live.steps_done
        crowd_tab = live.trajectories()
        crowd_tab = crowd_tab[crowd_tab[S.AGENT_ID] != ROBOT_ID]
        base_sim.run(n_steps=n)
        base = base_sim.trajectories()
    else:
        base_sim.run(n_steps=n_max)
        full = base_sim.trajectories()
        states = _by_frame(pd.concat([f0, full[f0.columns]], ignore_index=True), radii, n_max)
        while robot.k < n_max and not robot.done:
            robot.command(*states[robot.k])
        n = robot.k
        crowd_tab = base = full[full[S.FRAME] <= n]
    rob = _robot_rows(robot, dt)
    cols = list(f0.columns)
    traj = _canonical([f0, crowd_tab[cols], rob], sc=sc, controller=controller.name)
    base_tab = pd.concat([f0, base[cols]], ignore_index=True)
    m = episode_metrics(traj, goal=sc.goal, reference_length_m=sc.reference_length_m,
                        robot_radius_m=sc.robot.radius_m, max_speed_mps=sc.robot.max_speed_mps,
                        goal_tolerance_m=sc.robot.goal_tolerance_m, person_radius_m=radii,
                        segments=segs, torus=sc.torus, baseline=base_tab)
    m["n_people"] = float(len(radii))
    m["n_frames"] = float(n + 1)
    scans = _lidar(traj, segs, lidar_every, sc.torus, sensor) if lidar_every > 0 else None
    return Episode(scenario_id=sc.id, controller=controller.name, seed=seed, trajectories=traj,
                   metrics=m, scans=scans)


def run_episode(spec: EpisodeSpec, controller: Controller, *, seed: int | None = None,
                lidar_every: int = 0, sensor=None) -> Episode:
    """Build ``spec`` (with ``seed``, default ``spec.seed``) and run ``controller`` in it."""
    if not isinstance(spec, EpisodeSpec):
        raise InputError(f"spec must be an EpisodeSpec, got {type(spec).__name__}")
    if seed is not None:
        spec = dataclasses.replace(spec, seed=int(seed))
    return run_scenario(build_scenario(spec), controller, seed=spec.seed, lidar_every=lidar_every,
                        sensor=sensor)


def episode_id(spec: EpisodeSpec, controller: Controller) -> str:
    return f"{spec.id}__{controller.name}"


def _run_one(spec: EpisodeSpec, controller: Controller, out_dir: str | None,
             lidar_every: int, sensor=None) -> dict:
    from crowdkit.io import write_parquet

    t0 = time.perf_counter()
    ep = run_episode(spec, controller, lidar_every=lidar_every, sensor=sensor)
    eid = episode_id(spec, controller)
    if out_dir is not None:
        out = Path(out_dir)
        write_parquet(ep.trajectories, out / f"{eid}.parquet")
        if ep.scans is not None:
            np.savez_compressed(out / f"{eid}.lidar.npz", **ep.scans)
    row = {"episode": eid, "scenario": spec.id, "controller": controller.name,
           "layout": spec.layout, "flow": spec.flow, "density_ppm2": spec.density_ppm2,
           "seed": spec.seed, "policy": spec.policy, "crowd_reacts": spec.crowd_reacts}
    row.update(ep.metrics)
    row["wall_time_s"] = time.perf_counter() - t0
    return row


def run_grid(grid: ChallengeGrid | Sequence[EpisodeSpec], controllers: Sequence[Controller] |
             Mapping[str, Controller], *, workers: int = 1, out_dir: str | Path | None = None,
             lidar_every: int = 0, mp_context: str = "spawn", sensor=None,
             on_episode=None) -> pd.DataFrame:
    """Every scenario × controller; one row of metrics per episode, sorted by episode id.

    ``out_dir``: one canonical Parquet per episode (``<scenario>__<controller>.parquet``, plus
    ``.lidar.npz`` with ``lidar_every``, scanned with ``sensor``); ``on_episode()`` is called
    after each episode (a progress bar). ``workers`` > 1 runs episodes in a process pool
    (``mp_context`` "spawn" or "forkserver"; fork is unsafe with OpenMP); results depend only on each episode's seed, not on
    ``workers``. ``wall_time_s`` is the only column that varies between runs.
    """
    specs = grid.episodes() if isinstance(grid, ChallengeGrid) else tuple(grid)
    ctrls = list(controllers.values()) if isinstance(controllers, Mapping) else list(controllers)
    if not specs or not ctrls:
        raise InputError("run_grid needs at least one scenario and one controller")
    for c in ctrls:
        if not isinstance(c, Controller):
            raise InputError(f"controllers must be crowdkit.challenge Controllers, got {c!r}")
    if len({c.name for c in ctrls}) != len(ctrls):
        raise InputError("controllers must have distinct names")
    if not (isinstance(workers, int) and workers >= 1):
        raise InputError(f"workers must be an integer ≥ 1, got {workers!r}")
    if out_dir is not None:
        Path(out_dir).mkdir(parents=True, exist_ok=True)
        out_dir = str(out_dir)
    jobs = [(s, c) for s in specs for c in ctrls]
    if workers == 1:
        rows = []
        for s, c in jobs:
            rows.append(_run_one(s, c, out_dir, lidar_every, sensor))
            if on_episode is not None:
                on_episode()
    else:
        # no "fork": the simulator's numba kernels run on GNU OpenMP, which aborts a forked child
        if mp_context not in ("spawn", "forkserver"):
            raise InputError(f"mp_context must be 'spawn' or 'forkserver', got {mp_context!r}")
        with cf.ProcessPoolExecutor(max_workers=workers,
                                    mp_context=mp.get_context(mp_context)) as pool:
            futs = [pool.submit(_run_one, s, c, out_dir, lidar_every, sensor) for s, c in jobs]
            for _ in cf.as_completed(futs):
                if on_episode is not None:
                    on_episode()
            rows = [f.result() for f in futs]
    return pd.DataFrame(rows).sort_values("episode", kind="stable").reset_index(drop=True)
