"""Training SARL in ``crowdkit/CrowdNav-v0`` as CrowdNav's ``train.py`` does, and its model card.

1. Imitation: ``il_episodes`` episodes of the ORCA robot (CrowdNav's demonstrator, its radius
   padded by ``il_safety_space_m`` = 0.15 m for the invisible robot) on training cases; every
   visited joint state's value is its discounted return Σ_t γ^{(t−i)Δt v_pref} r_t; ``il_epochs``
   epochs of SGD (lr 0.01, momentum 0.9, batch 100) on them.
2. Reinforcement: ``rl_episodes`` episodes ε-greedy over the 81 actions (ε from 0.5 to 0.1 over
   ``epsilon_decay`` episodes), storing (s_i, r_i + γ̄ V_target(s_{i+1})) of episodes that end in
   success or collision (terminal: r_i) in a replay memory of 100 000, then ``train_batches``
   batches of SGD (lr 0.001); the target network is copied every 50 episodes.

Training cases are the circle's seeds 1000 + k (CrowdNav's training offset: its test cases are
seeds 0-999, np.random.seed(1000 + i)); CPU, one torch thread, seeded. A checkpoint every
``checkpoint_every`` RL episodes (network, target, optimiser, memory, counters, numpy and torch
random states) lets an interrupted run resume where it stopped.

    python -m crowdkit.challenge.sarl_train train --out models/sarl
    python -m crowdkit.challenge.sarl_train card --out models/sarl   # README.md, test_cases.csv
"""

from __future__ import annotations

import argparse
import json
import os
import random
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from crowdkit.challenge.controllers.orca import OptimalReciprocal
from crowdkit.challenge.controllers.sarl import (
    GAMMA,
    SARL,
    action_set,
    greedy_action,
    human_states,
    joint_states,
    robot_state,
    value_network,
)
from crowdkit.challenge.env import crowdnav_env
from crowdkit.errors import InputError

TRAIN_SEED_OFFSET = 1000  # circle seed 1000 + k: CrowdNav's training cases, not its test cases


@dataclass(frozen=True, kw_only=True)
class TrainParams:
    """CrowdNav's train.config (defaults) and the run's own settings."""

    il_episodes: int = 3000
    il_epochs: int = 50
    il_learning_rate: float = 0.01
    il_safety_space_m: float = 0.15
    rl_episodes: int = 10000
    rl_learning_rate: float = 0.001
    train_batches: int = 100
    batch_size: int = 100
    capacity: int = 100000
    epsilon_start: float = 0.5
    epsilon_end: float = 0.1
    epsilon_decay: int = 4000
    target_update: int = 50
    checkpoint_every: int = 100
    seed: int = 0


def _state(obs) -> np.ndarray:
    return joint_states(robot_state(obs), human_states(obs)).astype(np.float32)


def _episode(env, seed: int, choose) -> tuple[list[np.ndarray], list[float], str]:
    """One episode: the joint states seen, the rewards, the outcome."""
    env.reset(seed=seed)
    states, rewards, done, info = [], [], False, {}
    while not done:
        obs = env.robot_observation
        states.append(_state(obs))
        _, r, term, trunc, info = env.step(choose(obs))
        rewards.append(r)
        done = term or trunc
    return states, rewards, info["outcome"]


def _fit(net, opt, memory, batches: int, batch_size: int, rng) -> float:
    """``batches`` SGD steps of the MSE on random batches of (state, value)."""
    import torch

    total = 0.0
    for _ in range(batches):
        idx = rng.choice(len(memory), size=min(batch_size, len(memory)), replace=False)
        n = max(len(memory[i][0]) for i in idx)
        x = torch.as_tensor(np.stack([memory[i][0] for i in idx]) if all(
            len(memory[i][0]) == n for i in idx) else _pad([memory[i][0] for i in idx], n))
        y = torch.as_tensor(np.array([[memory[i][1]] for i in idx], np.float32))
        opt.zero_grad()
        loss = torch.nn.functional.mse_loss(net(x), y)
        loss.backward()
        opt.step()
        total += loss.item()
    return total / max(batches, 1)


def _pad(states, n):
    return np.stack([np.vstack([s, np.repeat(s[-1:], n - len(s), axis=0)]) for s in states])


def train(out: Path, params: TrainParams = TrainParams(), log=print) -> Path:
    """Run (or resume) the training into ``out``; → the weights file ``out/sarl.pt``."""
    import copy

    import torch

    torch.set_num_threads(1)
    out.mkdir(parents=True, exist_ok=True)
    ckpt = out / "checkpoint.pt"
    env = crowdnav_env().unwrapped
    dt, v_pref = 0.25, 1.0
    gamma_bar = GAMMA ** (dt * v_pref)
    torch.manual_seed(params.seed)  # before the network: its initial weights come from it
    net = value_network()
    actions = action_set(v_pref)
    if ckpt.is_file():
        state = torch.load(ckpt, map_location="cpu", weights_only=False)
        net.load_state_dict(state["net"])
        memory, episode, t_used = state["memory"], state["episode"], state["seconds"]
        rng = np.random.default_rng()
        rng.bit_generator.state = state["rng"]
        torch.set_rng_state(state["torch_rng"])
        log(f"resumed at RL episode {episode} ({len(memory)} samples)")
    else:
        rng = np.random.default_rng(params.seed)
        t0 = time.perf_counter()
        demo = OptimalReciprocal(goal_slowdown_m=1.0,
                                 radius_buffer_m=0.01 + params.il_safety_space_m)
        memory = []
        for k in range(params.il_episodes):
            states, rewards, outcome = _episode(env, TRAIN_SEED_OFFSET + k, demo.act)
            if outcome in ("success", "collision"):
                ret = 0.0
                values = []
                for r in reversed(rewards):
                    ret = r + gamma_bar * ret
                    values.append(ret)
                memory += list(zip(states, reversed(values)))
        opt = torch.optim.SGD(net.parameters(), lr=params.il_learning_rate, momentum=0.9)
        n_batches = max(1, len(memory) // params.batch_size)
        for _ in range(params.il_epochs):
            loss = _fit(net, opt, memory, n_batches, params.batch_size, rng)
        torch.save(net.state_dict(), out / "il.pt")
        memory = memory[-params.capacity:]
        episode, t_used = 0, time.perf_counter() - t0
        log(f"imitation: {params.il_episodes} episodes, {len(memory)} samples, loss {loss:.4g}, "
            f"{t_used:.0f} s")
    target = copy.deepcopy(net)
    opt = torch.optim.SGD(net.parameters(), lr=params.rl_learning_rate, momentum=0.9)
    if ckpt.is_file():
        target.load_state_dict(state["target"])
        opt.load_state_dict(state["opt"])
    t0 = time.perf_counter() - t_used
    outcomes: list[str] = []
    while episode < params.rl_episodes:
        frac = min(episode / params.epsilon_decay, 1.0)
        eps = params.epsilon_start + (params.epsilon_end - params.epsilon_start) * frac

        def choose(obs, eps=eps):
            if rng.random() < eps:
                return actions[rng.integers(len(actions))]
            return greedy_action(net, obs, actions)

        seed = TRAIN_SEED_OFFSET + params.il_episodes + episode
        states, rewards, outcome = _episode(env, seed, choose)
        outcomes.append(outcome)
        if outcome in ("success", "collision"):
            with torch.no_grad():
                nxt = target(torch.as_tensor(np.stack(states[1:]))).numpy()[:, 0] \
                    if len(states) > 1 else []
            for i, (s, r) in enumerate(zip(states, rewards)):
                memory.append((s, r if i == len(states) - 1 else r + gamma_bar * nxt[i]))
            memory = memory[-params.capacity:]
        loss = _fit(net, opt, memory, params.train_batches, params.batch_size, rng)
        episode += 1
        if episode % params.target_update == 0:
            target.load_state_dict(net.state_dict())
        if episode % params.checkpoint_every == 0 or episode == params.rl_episodes:
            tail = outcomes[-params.checkpoint_every:]
            log(f"RL episode {episode}: eps {eps:.2f}, loss {loss:.4g}, success "
                f"{tail.count('success') / len(tail):.2f}, collision "
                f"{tail.count('collision') / len(tail):.2f} (last {len(tail)}), "
                f"{time.perf_counter() - t0:.0f} s")
            torch.save(net.state_dict(), out / "sarl.pt")
            tmp = ckpt.with_suffix(".tmp")
            torch.save({"net": net.state_dict(), "target": target.state_dict(),
                        "opt": opt.state_dict(), "memory": memory, "episode": episode,
                        "seconds": time.perf_counter() - t0, "rng": rng.bit_generator.state,
                        "torch_rng": torch.get_rng_state()}, tmp)
            os.replace(tmp, ckpt)
    (out / "training.json").write_text(json.dumps(
        {"params": asdict(params), "cpu_seconds_wall": round(time.perf_counter() - t0),
         "torch_threads": 1}, indent=2) + "\n")
    return out / "sarl.pt"


PUBLISHED = {"success": 0.99, "collision": 0.01, "time_to_goal_s": 10.55}  # Table I, invisible
CARD, CASES = "README.md", "test_cases.csv"


def train_command(out: Path, params: dict) -> str:
    """The ``train`` command line that gives ``params`` (the flags that differ from defaults)."""
    defaults = asdict(TrainParams())
    flags = "".join(f" --{k.replace('_', '-')} {v}" for k, v in params.items()
                    if k in defaults and v != defaults[k])
    return f"python -m crowdkit.challenge.sarl_train train --out {out}{flags}"


def write_card(out: Path, *, n_cases: int = 500, workers: int = 2) -> Path:
    """``out/README.md``: SARL (``out/sarl.pt``) and the ORCA robot over CrowdNav's first
    ``n_cases`` test cases, invisible robot, with the training's budget (``training.json``);
    ``out/test_cases.csv``: SARL's outcome and time to goal per case."""
    from crowdkit.challenge import EpisodeSpec, outcome_table, run_grid
    from crowdkit.challenge.env import CROWDNAV_SPEC

    budget_file = out / "training.json"
    if not budget_file.is_file():
        raise InputError(f"{budget_file}: no finished training (run `train` first)")
    budget = json.loads(budget_file.read_text())
    specs = [EpisodeSpec(**{**CROWDNAV_SPEC.__dict__, "seed": s}) for s in range(n_cases)]
    ctrls = [SARL(weights=str(out / "sarl.pt")), OptimalReciprocal(goal_slowdown_m=1.0)]
    t0 = time.perf_counter()
    table = run_grid(specs, ctrls, workers=workers)
    eval_s = time.perf_counter() - t0
    rates = outcome_table(table)
    cols = ("controller", "success", "collision", "timeout", "time to goal (s)",
            "discounted reward", "danger frequency", "separation in danger (m)")
    header = f"| {' | '.join(cols)} |\n|{'---|' * len(cols)}"
    rows = "\n".join(f"| {c} | {r.success:.3f} | {r.collision:.3f} | {r.timeout:.3f} | "
                     f"{r.time_to_goal_s:.2f} | {r.discounted_reward:.3f} | "
                     f"{r.danger_frequency:.3f} | {r.danger_min_separation_m:.3f} |"
                     for c, r in rates.iterrows())
    s = rates.loc["sarl"]
    goals = {"success >= 0.90": s.success >= 0.90, "collision <= 0.05": s.collision <= 0.05,
             "time within 15 % of 10.55 s": abs(s.time_to_goal_s - 10.55) <= 0.15 * 10.55}
    cases = table[table.controller == "sarl"][["episode", "outcome", "time_to_goal_s"]]
    cases.to_csv(out / CASES, index=False, float_format="%.6g")
    params = budget["params"]
    text = f"""# SARL weights (crowdkit.challenge.controllers.sarl)

`sarl.pt`: SARL's value network (Chen et al. 2019) trained in `crowdkit/CrowdNav-v0` by

    {train_command(out, params)}

seed {params["seed"]}: {params["il_episodes"]} imitation episodes of the ORCA robot ×
{params["il_epochs"]} epochs, then {params["rl_episodes"]} RL episodes × {params["train_batches"]}
batches of {params["batch_size"]} (ε {params["epsilon_start"]} → {params["epsilon_end"]} over
{params["epsilon_decay"]} episodes); {budget["cpu_seconds_wall"]} s of wall time on
{budget["torch_threads"]} CPU thread (all parameters: `training.json`). CrowdNav's own budget is
the defaults: {TrainParams().il_episodes} × {TrainParams().il_epochs}, then
{TrainParams().rl_episodes} RL episodes. This card (and `{CASES}`, SARL's outcome per case) is
written by `python -m crowdkit.challenge.sarl_train card --out {out}` ({eval_s:.0f} s).

CrowdNav's first {n_cases} test cases (np.random.seed(1000 + i)), invisible robot, holonomic,
time to goal in whole steps, 24 s end (crowdnav_circle's protocol); CrowdNav's discounted
reward, danger frequency and mean minimum separation in danger (m):

{header}
{rows}

Published (CrowdNav, Table I, SARL): success {PUBLISHED["success"]}, collision
{PUBLISHED["collision"]}, time {PUBLISHED["time_to_goal_s"]} s. Goals:
{", ".join(f"{k}: {'met' if v else 'NOT met'}" for k, v in goals.items())}.
"""
    (out / CARD).write_text(text)
    return out / CARD


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("command", choices=("train", "card"))
    ap.add_argument("--out", type=Path, default=Path("models/sarl"))
    for f, v in asdict(TrainParams()).items():
        ap.add_argument(f"--{f.replace('_', '-')}", type=type(v), default=v)
    a = ap.parse_args(argv)
    if a.command == "train":
        params = TrainParams(**{f: getattr(a, f) for f in asdict(TrainParams())})
        train(a.out, params)
    else:
        write_card(a.out)


if __name__ == "__main__":
    random.seed(0)
    main()
