"""A Gymnasium environment of the challenge: reset/step over one episode of :mod:`.episode`.

``crowdkit/CrowdNav-v0`` is CrowdNav's circle crossing as its code runs it (5 humans, invisible
robot, holonomic, Δt 0.25 s, 24 s, CrowdNav's test case ``seed``); ``crowdkit/Challenge-v0``
any cell of the grid, by :class:`~crowdkit.challenge.scenarios.EpisodeSpec`'s keyword arguments.
``reset(seed=i)`` runs the episode of seed i, so outcomes equal
:func:`~crowdkit.challenge.runner.run_grid`'s on the same seeds and controller.

- Action: holonomic (v_x, v_y) in m/s; unicycle (v, Δθ), CrowdNav's ``ActionRot`` (θ starts
  towards the goal). The drive's limits apply.
- Observation: ``"flat"``, the robot's full state (p_x, p_y, v_x, v_y, r, g_x, g_y, v_pref, θ)
  then the ``max_humans`` nearest humans' (p_x, p_y, v_x, v_y, r), zero-padded; ``"crowdnav"``,
  CrowdNav's joint state (max_humans × 14). :attr:`CrowdEnv.robot_observation` is the
  :class:`~crowdkit.challenge.controllers.base.Observation` a controller would get.
- Reward (CrowdNav, Chen et al. 2019): success 1, collision −0.25, (d_min − 0.2)·0.5·Δt when the
  step's smallest swept clearance d_min (m) to a person is below 0.2 m (CrowdNav uses the humans'
  previous velocities, here the step's actual motion), else 0. ``info["outcome"]`` ends an
  episode; a timeout truncates, the other outcomes terminate.
"""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np

from crowdkit.challenge.controllers.base import Controller, Observation
from crowdkit.challenge.episode import EpisodeRun
from crowdkit.challenge.scenarios import EpisodeSpec, RobotSpec, build_scenario
from crowdkit.errors import InputError
from crowdkit.geometry import swept_distance

SUCCESS_REWARD = 1.0
COLLISION_PENALTY = -0.25
DISCOMFORT_M = 0.2
DISCOMFORT_FACTOR = 0.5
ROBOT_STATE = 9  # p_x, p_y, v_x, v_y, r, g_x, g_y, v_pref, θ
HUMAN_STATE = 5  # p_x, p_y, v_x, v_y, r

CROWDNAV_SPEC = EpisodeSpec(layout="circle", flow="opposite", density_ppm2=0.0, policy="ORCA",
                            crowd_reacts=False, time_limit_s=24.0, dt_s=0.25,
                            time_convention="steps",
                            robot=RobotSpec(radius_m=0.3, max_speed_mps=1.0,
                                            max_accel_mps2=math.inf, goal_tolerance_m=0.3))


class _Given(Controller):
    """The environment's stand-in controller: the command comes with :meth:`CrowdEnv.step`."""

    name = "agent"

    def act(self, obs: Observation) -> np.ndarray:  # pragma: no cover - never asked
        raise InputError("the environment's robot is driven by step(action)")


class CrowdEnv(gym.Env):
    """The challenge as a Gymnasium environment (module docstring)."""

    metadata = {"render_modes": []}

    def __init__(self, *, kinematics: str = "holonomic", observation: str = "flat",
                 max_humans: int | None = None, end_on_collision: bool = True,
                 spec: EpisodeSpec | None = None, **spec_kwargs):
        if kinematics not in ("holonomic", "unicycle"):
            raise InputError(f"kinematics must be 'holonomic' or 'unicycle', got {kinematics!r}",
                             argument="kinematics")
        if observation not in ("flat", "crowdnav"):
            raise InputError(f"observation must be 'flat' or 'crowdnav', got {observation!r}",
                             argument="observation")
        self.spec_ = dataclasses.replace(spec or EpisodeSpec(), **spec_kwargs)
        self.kinematics, self.layout = kinematics, observation
        self.end_on_collision = end_on_collision
        if max_humans is None:
            max_humans = self.spec_.n_people if self.spec_.layout == "circle" else 20
        self.max_humans = int(max_humans)
        rb = self.spec_.robot
        v = np.float32(rb.max_speed_mps)
        if kinematics == "holonomic":
            self.action_space = gym.spaces.Box(-v, v, shape=(2,), dtype=np.float32)
        else:
            self.action_space = gym.spaces.Box(np.array([0.0, -np.pi], np.float32),
                                               np.array([v, np.pi], np.float32), dtype=np.float32)
        shape = ((ROBOT_STATE + HUMAN_STATE * self.max_humans,) if observation == "flat"
                 else (self.max_humans, ROBOT_STATE + HUMAN_STATE))
        self.observation_space = gym.spaces.Box(-1e4, 1e4, shape=shape, dtype=np.float32)
        self.run: EpisodeRun | None = None

    # -- the gymnasium API ----------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options=None):
        super().reset(seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(0, 2 ** 31 - 1))
        spec = dataclasses.replace(self.spec_, seed=int(seed))
        sc = build_scenario(spec)
        self.run = EpisodeRun(sc, _Given(), seed=spec.seed, end_on_collision=self.end_on_collision)
        g = np.asarray(sc.goal) - np.asarray(sc.start)
        self.theta = float(np.arctan2(g[1], g[0]))
        self.obs = self.run.begin_step(observe=True)
        return self._observation(), {}

    def step(self, action):
        if self.run is None or self.run.over:
            raise InputError("call reset() before step(), and after an episode ends")
        a = np.asarray(action, dtype=np.float64).reshape(2)
        if self.kinematics == "holonomic":
            cmd = a
        else:  # CrowdNav's ActionRot: θ ← θ + Δθ, then v along θ
            self.theta = float((self.theta + a[1]) % (2 * np.pi))
            cmd = a[0] * np.array([np.cos(self.theta), np.sin(self.theta)])
        run, obs = self.run, self.obs
        p0, q0 = run.robot.pos, run.simu.pos[run.obs_idx]
        run.end_step(cmd)
        d_min = self._closest(obs, p0, q0)
        info: dict = {}
        reward = ((d_min - DISCOMFORT_M) * DISCOMFORT_FACTOR * run.sc.dt_s
                  if d_min < DISCOMFORT_M else 0.0)
        if run.over:  # a timeout's last step keeps its discomfort (metrics.discounted_reward)
            ep = run.episode()
            outcome = ep.metrics["outcome"]
            info.update(outcome=outcome, metrics=ep.metrics)
            reward = {"success": SUCCESS_REWARD, "timeout": reward}.get(outcome, COLLISION_PENALTY)
            terminated, truncated = outcome != "timeout", outcome == "timeout"
        else:
            self.obs = run.begin_step(observe=True)
            terminated = truncated = False
        return self._observation(), float(reward), terminated, truncated, info

    @property
    def robot_observation(self) -> Observation:
        """The observation of the current step as a controller gets it (its ``act`` argument)."""
        return self.obs

    # -- helpers --------------------------------------------------------------------------
    def _closest(self, obs: Observation, p0: np.ndarray, q0: np.ndarray) -> float:
        """The step's smallest swept clearance (m) to the people the robot saw at its start
        (positions ``q0`` then, the robot's ``p0``)."""
        run = self.run
        if len(q0) == 0:
            return math.inf
        a = q0 - p0
        b = (run.simu.pos[run.obs_idx] - q0) - (run.robot.pos - p0)
        if run.sc.torus is not None:
            size = np.asarray(run.sc.torus)
            a, b = a - size * np.round(a / size), b - size * np.round(b / size)
        d, _ = swept_distance(a, b)
        return float((d - obs.people_radius_m - obs.radius_m).min())

    def _observation(self) -> np.ndarray:
        obs, n = self.obs, self.max_humans
        rb = self.run.sc.robot
        robot = np.array([*obs.position, *obs.velocity, obs.radius_m, *obs.goal,
                          rb.max_speed_mps, self.theta], dtype=np.float64)
        d = np.hypot(*(obs.people_xy - obs.position).T) if len(obs.people_xy) else np.zeros(0)
        near = np.argsort(d, kind="stable")[:n]
        humans = np.zeros((n, HUMAN_STATE))
        humans[:len(near)] = np.column_stack([obs.people_xy[near], obs.people_v[near],
                                              obs.people_radius_m[near]])
        if self.layout == "flat":
            return np.concatenate([robot, humans.ravel()]).astype(np.float32)
        return np.hstack([np.tile(robot, (n, 1)), humans]).astype(np.float32)


def crowdnav_env(**kwargs) -> CrowdEnv:
    """``crowdkit/CrowdNav-v0``: CrowdNav's circle crossing (module docstring); ``kwargs`` as
    :class:`CrowdEnv`'s, EpisodeSpec fields included (e.g. ``crowd_reacts=True``)."""
    return CrowdEnv(spec=CROWDNAV_SPEC, **kwargs)


def register_envs() -> None:
    """Register ``crowdkit/CrowdNav-v0`` and ``crowdkit/Challenge-v0`` (once)."""
    for name, entry in (("crowdkit/CrowdNav-v0", "crowdkit.challenge.env:crowdnav_env"),
                        ("crowdkit/Challenge-v0", "crowdkit.challenge.env:CrowdEnv")):
        if name not in gym.registry:
            gym.register(id=name, entry_point=entry, disable_env_checker=True)
