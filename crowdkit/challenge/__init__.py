"""CrowdBot-challenge benchmark (D4.3 §3.5): scenarios, robot controllers, episodes, metrics, plots.

    grid = ChallengeGrid(n_seeds=20)                         # 16 cells × 20 seeds
    ctrls = [make_controller(n) for n in ("straight", "dwa", "rvo", "orca", "sf")]
    table = run_grid(grid, ctrls, workers=2, out_dir="episodes")   # metrics, one row per episode
    rates = outcome_table(table)                             # outcome rates, Wilson intervals
    fig = plot_general_profile(table)
"""

from crowdkit.challenge.controllers import (
    CONTROLLERS,
    Controller,
    DynamicWindow,
    Observation,
    OptimalReciprocal,
    ReciprocalVelocityObstacle,
    SocialForce,
    StraightToGoal,
    limit_velocity,
    make_controller,
)
from crowdkit.challenge.env import CrowdEnv, register_envs
from crowdkit.challenge.episode import (
    Episode,
    EpisodeRun,
    robot_free_crowd,
    run_episode,
    run_scenario,
)
from crowdkit.challenge.metrics import (
    ENERGETIC_PROFILE,
    GENERAL_PROFILE,
    OUTCOMES,
    episode_metrics,
    outcome_table,
    profile_table,
    wilson_interval,
)
from crowdkit.challenge.plot import (
    animate_episode,
    best_and_worst,
    plot_energetic_profile,
    plot_general_profile,
)
from crowdkit.challenge.recording import DATASET_NAME, ROBOT_ID
from crowdkit.challenge.runner import episode_id, run_grid
from crowdkit.challenge.scenarios import (
    FLOWS,
    LAYOUTS,
    ChallengeGrid,
    ChallengeScenario,
    EpisodeSpec,
    RobotSpec,
    build_scenario,
    crowd_policy,
)

register_envs()  # crowdkit/CrowdNav-v0 and crowdkit/Challenge-v0

__all__ = ["CONTROLLERS", "ChallengeGrid", "ChallengeScenario", "Controller", "CrowdEnv",
           "DATASET_NAME", "DynamicWindow", "ENERGETIC_PROFILE", "Episode",
           "EpisodeRun", "EpisodeSpec", "FLOWS", "GENERAL_PROFILE", "LAYOUTS",
           "OUTCOMES", "Observation", "OptimalReciprocal", "ROBOT_ID",
           "ReciprocalVelocityObstacle", "RobotSpec", "SocialForce", "StraightToGoal",
           "animate_episode", "best_and_worst", "build_scenario", "crowd_policy",
           "episode_id", "episode_metrics", "limit_velocity", "make_controller",
           "outcome_table", "plot_energetic_profile", "plot_general_profile",
           "profile_table", "robot_free_crowd", "run_episode", "run_grid",
           "run_scenario", "wilson_interval"]
