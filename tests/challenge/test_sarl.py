"""SARL: the value network's shapes, CrowdNav's action set, a tiny training that resumes."""

import numpy as np
import pytest

from crowdkit.challenge import make_controller
from crowdkit.challenge.controllers.sarl import SARL, action_set, joint_states
from crowdkit.challenge.sarl_train import TrainParams, train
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
