"""The Gymnasium environment: the API checks, CrowdNav's reward, run_grid's outcomes."""

import gymnasium as gym
import pytest
from gymnasium.utils.env_checker import check_env

import crowdkit.challenge  # noqa: F401  (registers the environments)
from crowdkit.challenge import (
    EpisodeSpec,
    OptimalReciprocal,
    StraightToGoal,
    make_controller,
    run_grid,
)
from crowdkit.challenge.env import CROWDNAV_SPEC


@pytest.mark.parametrize("kwargs", [{}, {"kinematics": "unicycle", "observation": "crowdnav"}])
def test_crowdnav_env_passes_gymnasiums_checks(kwargs):
    env = gym.make("crowdkit/CrowdNav-v0", **kwargs)
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=3)
    assert obs.shape == ((9 + 5 * 5,) if not kwargs else (5, 14))
    assert env.observation_space.contains(obs)


def _drive(env, controller, seed):
    """(final info, sum of rewards, CrowdNav's discounted sum) of one episode."""
    env.reset(seed=seed)
    total, discounted, t, done = 0.0, 0.0, 0, False
    while not done:
        obs, r, term, trunc, info = env.step(controller.act(env.robot_observation))
        total += r
        discounted += 0.9 ** (t * env.spec_.dt_s * env.spec_.robot.max_speed_mps) * r
        t += 1
        done = term or trunc
    return info, total, discounted


@pytest.mark.parametrize("controller", [OptimalReciprocal(goal_slowdown_m=1.0), StraightToGoal()],
                         ids=lambda c: c.name)
def test_env_outcomes_equal_run_grid(controller):
    seeds = range(6)
    env = gym.make("crowdkit/CrowdNav-v0").unwrapped
    tab = run_grid([EpisodeSpec(**{**CROWDNAV_SPEC.__dict__, "seed": s}) for s in seeds],
                   [controller]).set_index("seed")
    for s in seeds:
        info, total, discounted = _drive(env, controller, s)
        assert info["outcome"] == tab.loc[s, "outcome"], s
        assert info["metrics"]["time_to_goal_s"] == pytest.approx(tab.loc[s, "time_to_goal_s"],
                                                                   nan_ok=True)
        reward = {"success": 1.0, "collision": -0.25, "timeout": 0.0}[info["outcome"]]
        assert total <= reward + 1e-12  # discomfort penalties only lower it
        assert discounted == pytest.approx(tab.loc[s, "discounted_reward"], abs=1e-9)


def test_challenge_env_any_cell_with_a_visible_robot():
    env = gym.make("crowdkit/Challenge-v0", layout="open", flow="facing", density_ppm2=0.5,
                   time_limit_s=4.0, max_humans=8).unwrapped
    check_env(env, skip_render_check=True)
    spec = EpisodeSpec(layout="open", flow="facing", density_ppm2=0.5, time_limit_s=4.0, seed=1)
    (row,) = run_grid([spec], [make_controller("dwa")]).to_dict("records")
    info, _, _ = _drive(env, make_controller("dwa"), 1)
    assert info["outcome"] == row["outcome"]
    assert info["metrics"]["min_distance_m"] == row["min_distance_m"]
    assert info["metrics"]["crowd_extra_path_m"] == row["crowd_extra_path_m"]
