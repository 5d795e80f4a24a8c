"""CrowdBot-challenge benchmark (D4.3 §3.5): scenarios, robot controllers, metrics, datasets.

    grid = ChallengeGrid(n_seeds=20)                         # 16 cells × 20 seeds
    ctrls = [StraightToGoal(), DynamicWindow(), ReciprocalVelocityObstacle(), OptimalReciprocal()]
    table = run_grid(grid, ctrls, workers=2, out_dir="episodes")   # metrics, one row per episode
    rates = outcome_table(table)                             # outcome rates, Wilson intervals
    fig = plot_general_profile(table)
"""

from crowdkit.challenge.controllers import (CONTROLLERS, Controller, DynamicWindow, Observation,
                                            OptimalReciprocal, ReciprocalVelocityObstacle,
                                            SocialForce, StraightToGoal, limit_velocity,
                                            make_controller)
from crowdkit.challenge.dataset import (DATASET_NAME, ROBOT_ID, Episode, episode_id,
                                        robot_free_crowd, run_episode, run_grid, run_scenario)
from crowdkit.challenge.geometry import wilson_interval
from crowdkit.challenge.metrics import (ENERGETIC_PROFILE, GENERAL_PROFILE, OUTCOMES,
                                        episode_metrics, outcome_table, plot_energetic_profile,
                                        plot_general_profile, profile_table)
from crowdkit.challenge.scenarios import (FLOWS, LAYOUTS, ChallengeGrid, ChallengeScenario,
                                          EpisodeSpec, RobotSpec, build_scenario, crowd_policy)

__all__ = ["CONTROLLERS", "DATASET_NAME", "ENERGETIC_PROFILE", "FLOWS", "GENERAL_PROFILE",
           "LAYOUTS", "OUTCOMES", "ROBOT_ID", "ChallengeGrid", "ChallengeScenario", "Controller",
           "DynamicWindow", "Episode", "EpisodeSpec", "Observation", "OptimalReciprocal",
           "ReciprocalVelocityObstacle", "RobotSpec", "SocialForce", "StraightToGoal",
           "build_scenario", "crowd_policy", "episode_id", "episode_metrics", "limit_velocity",
           "make_controller", "outcome_table", "plot_energetic_profile", "plot_general_profile",
           "profile_table", "robot_free_crowd", "run_episode", "run_grid", "run_scenario",
           "wilson_interval"]
