"""CrowdBot-challenge benchmark (D4.3 §3.5): scenarios, robot controllers, metrics, datasets.

    grid = ChallengeGrid()                                   # 16 small scenarios
    ctrls = [StraightToGoal(), DynamicWindow(), ReciprocalVelocityObstacle()]
    table = run_grid(grid, ctrls, workers=2, out_dir="episodes")   # metrics, one row per episode
    fig = plot_general_profile(table)
"""

from crowdkit.challenge.controllers import (CONTROLLERS, Controller, DynamicWindow, Observation,
                                            ReciprocalVelocityObstacle, StraightToGoal,
                                            limit_velocity, make_controller)
from crowdkit.challenge.dataset import (DATASET_NAME, ROBOT_ID, Episode, episode_id, run_episode,
                                        run_grid, run_scenario)
from crowdkit.challenge.metrics import (ENERGETIC_PROFILE, GENERAL_PROFILE, episode_metrics,
                                        plot_energetic_profile, plot_general_profile,
                                        profile_table)
from crowdkit.challenge.scenarios import (FLOWS, LAYOUTS, ChallengeGrid, ChallengeScenario,
                                          EpisodeSpec, RobotSpec, build_scenario, crowd_policy)

__all__ = ["CONTROLLERS", "DATASET_NAME", "ENERGETIC_PROFILE", "FLOWS", "GENERAL_PROFILE",
           "LAYOUTS", "ROBOT_ID", "ChallengeGrid", "ChallengeScenario", "Controller",
           "DynamicWindow", "Episode", "EpisodeSpec", "Observation", "ReciprocalVelocityObstacle",
           "RobotSpec", "StraightToGoal", "build_scenario", "crowd_policy", "episode_id",
           "episode_metrics", "limit_velocity", "make_controller", "plot_energetic_profile",
           "plot_general_profile", "profile_table", "run_episode", "run_grid", "run_scenario"]
