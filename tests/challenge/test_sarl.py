"""SARL: the value network's shapes, CrowdNav's action set, a tiny training that resumes and
writes its card, the lookahead's reward, the same seed's weights, the shipped weights."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from crowdkit.challenge import EpisodeSpec, make_controller, run_grid
from crowdkit.challenge.controllers.sarl import DEFAULT_WEIGHTS, SARL, action_set, joint_states
from crowdkit.challenge.env import CROWDNAV_SPEC
from crowdkit.challenge.sarl_train import CASES, TrainParams, train, write_card
from crowdkit.errors import InputError


def test_action_set_is_crowdnavs():
    a = action_set(1.0)
    assert a.shape == (81, 2) and np.all(a[0] == 0)
    speeds = np.unique(np.round(np.hypot(*a[1:].T), 12))
    np.testing.assert_allclose(speeds, (np.exp(np.arange(1, 6) / 5) - 1) / (np.e - 1))
    assert len(np.unique(np.round(np.arctan2(a[1:, 1], a[1:, 0]), 9))) == 16


def test_joint_state_is_in_the_goal_frame():
    # robot at the origin heading for (0, 4) at 1 m/s along +y; a human 2 m ahead walking at it
    robot = np.array([0.0, 0.0, 0.0, 1.0, 0.3, 0.0, 4.0, 1.0, 0.0])
    s = joint_states(robot, np.array([[0.0, 2.0, 0.0, -1.0, 0.3]]))[0]
    np.testing.assert_allclose(s, [4.0, 1.0, 0.0, 0.3, 1.0, 0.0, 2.0, 0.0, -1.0, 0.0, 0.3, 2.0,
                                   0.6], atol=1e-12)


def test_tiny_training_resumes_and_its_weights_drive_the_robot(tmp_path):
    small = dict(il_episodes=2, il_epochs=1, train_batches=2, batch_size=8, checkpoint_every=1)
    logs = []
    train(tmp_path, TrainParams(rl_episodes=1, **small), log=logs.append)
    assert (tmp_path / "checkpoint.pt").is_file() and not any("resumed" in m for m in logs)
    train(tmp_path, TrainParams(rl_episodes=2, **small), log=logs.append)
    assert any("resumed at RL episode 1" in m for m in logs)
    sarl = make_controller({"controller": "sarl", "weights": str(tmp_path / "sarl.pt")})
    assert isinstance(sarl, SARL)
    import gymnasium as gym

    env = gym.make("crowdkit/CrowdNav-v0").unwrapped
    env.reset(seed=0)
    v = sarl.act(env.robot_observation)
    assert any(np.allclose(v, a) for a in action_set(1.0))
    with pytest.raises(InputError, match="weights"):
        SARL(weights=str(tmp_path / "none.pt")).act(env.robot_observation)
    card = write_card(tmp_path, n_cases=2, workers=1).read_text()
    assert f"train --out {tmp_path} --il-episodes 2 --il-epochs 1 --rl-episodes 2" in card
    assert "| sarl |" in card and "| orca |" in card and "Goals:" in card
    assert len(pd.read_csv(tmp_path / CASES)) == 2


def test_the_same_seed_gives_the_same_weights_resumed_or_not(tmp_path):
    """Two runs of one command agree bit for bit, and so does a run stopped at a checkpoint and
    resumed with more RL episodes (how the shipped weights were made)."""
    import torch

    small = {"il_episodes": 2, "il_epochs": 1, "train_batches": 2, "batch_size": 8,
             "checkpoint_every": 1}
    for run in ("a", "b"):
        train(tmp_path / run, TrainParams(rl_episodes=2, **small), log=lambda m: None)
    train(tmp_path / "c", TrainParams(rl_episodes=1, **small), log=lambda m: None)
    train(tmp_path / "c", TrainParams(rl_episodes=2, **small), log=lambda m: None)
    a, b, c = (torch.load(tmp_path / run / "sarl.pt", weights_only=True) for run in "abc")
    assert all(torch.equal(a[k], b[k]) and torch.equal(a[k], c[k]) for k in a)


def test_lookahead_rewards_the_closest_approach_within_the_step():
    """CrowdNav's simulator rewards a step by the closest approach during it: a person crossing
    the robot's path inside the step is a collision though both are apart at the step's end."""
    import torch

    from crowdkit.challenge.controllers.base import Observation
    from crowdkit.challenge.controllers.sarl import lookahead

    obs = Observation(t_s=0.0, dt_s=0.25, position=np.zeros(2), velocity=np.zeros(2),
                      goal=np.array([0.0, 10.0]), is_final_goal=True, radius_m=0.3,
                      max_speed_mps=1.0, max_accel_mps2=np.inf,
                      people_xy=np.array([[1.0, 0.7]]), people_v=np.array([[-8.0, 0.0]]),
                      people_radius_m=np.array([0.3]), segments=np.zeros((0, 4)))
    actions = action_set(1.0)
    ahead = int(np.argmin(np.hypot(actions[:, 0], actions[:, 1] - 1.0)))  # (0, 1) m/s
    r = lookahead(lambda x: torch.zeros(len(x), 1), obs, actions)
    # ahead: 0.575 m between centres when the person passes x = 0 (and 1.1 m at the step's end)
    assert r[ahead] == -0.25
    assert r[0] == pytest.approx((0.1 - 0.2) * 0.5 * 0.25)  # stop: it passes 0.1 m away


def test_the_shipped_weights_reproduce_their_card():
    """The shipped weights load as the default and repeat the card's first test cases."""
    shipped = pd.read_csv(Path(DEFAULT_WEIGHTS).parent / CASES).set_index("episode")
    assert len(shipped) == 500
    specs = [EpisodeSpec(**{**CROWDNAV_SPEC.__dict__, "seed": s}) for s in range(4)]
    ours = run_grid(specs, [SARL()]).set_index("episode")
    assert ours["outcome"].equals(shipped.loc[ours.index, "outcome"])
    np.testing.assert_allclose(ours["time_to_goal_s"], shipped.loc[ours.index, "time_to_goal_s"],
                               rtol=1e-5)
