"""SARL, socially attentive reinforcement learning (Chen, Liu, Kreiss & Alahi 2019, ICRA, "Crowd-
Robot Interaction"): a value network V(s) with attention over the humans, acting by a one-step
lookahead over CrowdNav's 80 actions plus stop.

Joint state of human i, in the robot's frame (x towards the goal): the robot's d_g, v_pref, θ,
r, v_x, v_y and the human's p_x, p_y, v_x, v_y, r_i, the distance d_a and r + r_i (13 features,
CrowdNav's ``rotate``). Network (CrowdNav's sizes): e_i = mlp1(s_i) (150, 100), h_i = mlp2(e_i)
(100, 50), attention α_i = softmax_i(mlp_a(e_i ⊕ mean_j e_j)) (100, 100, 1), V = mlp3(s_robot ⊕
Σ_i α_i h_i) (150, 100, 100, 1). Actions: 5 speeds (e^{k/5} − 1)/(e − 1)·v_pref, k = 1..5, × 16
headings in [0, 2π), and stop. The command maximises R(s, a) + γ^{Δt·v_pref} V(s'), with s' the
robot moved by a and the humans **at constant velocity** one step on (CrowdNav's ``query_env``
asks its simulator for the humans' true next states instead), R CrowdNav's reward of the step
as its simulator gives it (success 1, collision −0.25, discomfort (d − 0.2)·0.5·Δt below 0.2 m,
d the closest approach within the step, humans at their current velocity), γ = 0.9. Weights:
``weights`` (a torch state_dict, default models/sarl/sarl.pt, made by
``python -m crowdkit.challenge.sarl_train``).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from crowdkit.challenge.controllers.base import Controller, Observation
from crowdkit.errors import InputError

GAMMA = 0.9
DEFAULT_WEIGHTS = Path(__file__).resolve().parents[3] / "models" / "sarl" / "sarl.pt"
SELF_DIM, JOINT_DIM = 6, 13


def action_set(v_pref: float, n_speed: int = 5, n_rotation: int = 16) -> np.ndarray:
    """CrowdNav's holonomic actions: stop, then every heading × speed (81, 2) in m/s."""
    speeds = (np.exp(np.arange(1, n_speed + 1) / n_speed) - 1) / (np.e - 1) * v_pref
    rot = np.linspace(0, 2 * np.pi, n_rotation, endpoint=False)
    r, s = np.meshgrid(rot, speeds, indexing="ij")
    return np.vstack([[0.0, 0.0], np.column_stack([(s * np.cos(r)).ravel(),
                                                   (s * np.sin(r)).ravel()])])


def joint_states(robot: np.ndarray, humans: np.ndarray) -> np.ndarray:
    """CrowdNav's rotated joint states (..., n, 13) of robot states (..., 9: p, v, r, g, v_pref,
    θ) and human states (..., n, 5: p, v, r)."""
    robot = np.broadcast_to(robot[..., None, :], humans.shape[:-1] + (robot.shape[-1],))
    dx, dy = robot[..., 5] - robot[..., 0], robot[..., 6] - robot[..., 1]
    rot = np.arctan2(dy, dx)
    c, s = np.cos(rot), np.sin(rot)
    rel_x, rel_y = humans[..., 0] - robot[..., 0], humans[..., 1] - robot[..., 1]
    return np.stack([
        np.hypot(dx, dy), robot[..., 7], np.zeros_like(dx), robot[..., 4],
        robot[..., 2] * c + robot[..., 3] * s, robot[..., 3] * c - robot[..., 2] * s,
        rel_x * c + rel_y * s, rel_y * c - rel_x * s,
        humans[..., 2] * c + humans[..., 3] * s, humans[..., 3] * c - humans[..., 2] * s,
        humans[..., 4], np.hypot(rel_x, rel_y), robot[..., 4] + humans[..., 4]], axis=-1)


def value_network():
    """SARL's value network (module docstring), a torch Module on (batch, n, 13) → (batch, 1)."""
    import torch
    from torch import nn

    def mlp(dims, last_relu=False):
        layers = []
        for k in range(len(dims) - 1):
            layers.append(nn.Linear(dims[k], dims[k + 1]))
            if k < len(dims) - 2 or last_relu:
                layers.append(nn.ReLU())
        return nn.Sequential(*layers)

    class ValueNetwork(nn.Module):
        def __init__(self):
            super().__init__()
            self.mlp1 = mlp([JOINT_DIM, 150, 100], last_relu=True)
            self.mlp2 = mlp([100, 100, 50])
            self.attention = mlp([200, 100, 100, 1])
            self.mlp3 = mlp([50 + SELF_DIM, 150, 100, 100, 1])

        def forward(self, state):
            b, n, _ = state.shape
            e = self.mlp1(state.reshape(b * n, -1))
            h = self.mlp2(e).reshape(b, n, -1)
            glob = e.reshape(b, n, -1).mean(dim=1, keepdim=True).expand(b, n, e.shape[-1])
            scores = self.attention(torch.cat([e, glob.reshape(b * n, -1)], dim=1)).reshape(b, n)
            weights = torch.softmax(scores, dim=1).unsqueeze(2)
            return self.mlp3(torch.cat([state[:, 0, :SELF_DIM], (weights * h).sum(dim=1)], dim=1))

    return ValueNetwork()


@functools.lru_cache(maxsize=4)
def load_value_network(path: str):
    """The value network with the weights at ``path`` (a state_dict), for inference."""
    import torch

    if not Path(path).is_file():
        raise InputError(f"SARL weights not found: {path} (python -m crowdkit.challenge.sarl_train "
                         "makes them)", argument="weights")
    net = value_network()
    net.load_state_dict(torch.load(path, map_location="cpu", weights_only=True))
    net.eval()
    return net


def robot_state(obs: Observation, theta: float = 0.0) -> np.ndarray:
    """The robot's full state (9) of an observation; v_pref is its top speed."""
    return np.array([*obs.position, *obs.velocity, obs.radius_m, *obs.goal, obs.max_speed_mps,
                     theta])


def human_states(obs: Observation, max_humans: int = 0) -> np.ndarray:
    """The humans' observable states (n, 5), the ``max_humans`` nearest (0: all); a far, still
    dummy when nobody is there."""
    if len(obs.people_xy) == 0:
        return np.array([[obs.position[0] + 1e3, obs.position[1], 0.0, 0.0, 0.3]])
    h = np.column_stack([obs.people_xy, obs.people_v, obs.people_radius_m])
    if 0 < max_humans < len(h):
        d = np.hypot(*(obs.people_xy - obs.position).T)
        h = h[np.sort(np.argsort(d, kind="stable")[:max_humans])]
    return h


def lookahead(net, obs: Observation, actions: np.ndarray, max_humans: int = 0) -> np.ndarray:
    """R(s, a) + γ^{Δt v_pref} V(s') for every action (module docstring) → (A,)."""
    import torch

    dt, v_pref = obs.dt_s, obs.max_speed_mps
    robot, humans = robot_state(obs), human_states(obs, max_humans)
    nxt_h = humans.copy()
    nxt_h[:, :2] += humans[:, 2:4] * dt  # constant velocity
    nxt_r = np.repeat(robot[None], len(actions), axis=0)
    nxt_r[:, :2] += actions * dt
    nxt_r[:, 2:4] = actions
    # the closest approach within the step, as CrowdNav's env rewards a step (its query_env)
    rel = humans[None, :, :2] - robot[None, None, :2]  # (1, n, 2)
    closing = humans[None, :, 2:4] - actions[:, None, :]  # (A, n, 2)
    vv = (closing ** 2).sum(axis=-1)
    t = np.clip(-(rel * closing).sum(axis=-1) / np.where(vv > 0, vv, 1.0), 0.0, dt)
    gap = rel + closing * t[..., None]
    dmin = (np.hypot(gap[..., 0], gap[..., 1]) - robot[4] - humans[None, :, 4]).min(axis=1)
    at_goal = np.hypot(nxt_r[:, 0] - robot[5], nxt_r[:, 1] - robot[6]) < robot[4]
    reward = np.where(dmin < 0, -0.25, np.where(at_goal, 1.0, np.where(
        dmin < 0.2, (dmin - 0.2) * 0.5 * dt, 0.0)))
    states = joint_states(nxt_r, np.broadcast_to(nxt_h, (len(actions),) + nxt_h.shape))
    with torch.no_grad():
        v = net(torch.as_tensor(states, dtype=torch.float32)).numpy()[:, 0]
    return reward + GAMMA ** (dt * v_pref) * v


def greedy_action(net, obs: Observation, actions: np.ndarray, max_humans: int = 0) -> np.ndarray:
    """The action of the largest lookahead value (the first of equals); stop at the goal."""
    if np.hypot(*(obs.goal - obs.position)) < obs.radius_m:  # CrowdNav's reach_destination
        return np.zeros(2)
    return actions[int(np.argmax(lookahead(net, obs, actions, max_humans)))].copy()


@dataclass(frozen=True, kw_only=True, eq=False)
class SARL(Controller):
    """SARL's greedy policy with the shipped (or given) value network (module docstring)."""

    name: str = "sarl"
    weights: str = str(DEFAULT_WEIGHTS)
    max_humans: int = 10  # the nearest it attends to (trained on CrowdNav's 5; 0: all)

    def act(self, obs: Observation) -> np.ndarray:
        net = load_value_network(str(self.weights))
        return greedy_action(net, obs, action_set(obs.max_speed_mps), self.max_humans)
