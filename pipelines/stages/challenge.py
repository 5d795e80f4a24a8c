"""Stage ``challenge/<grid>``: robot-navigation episodes in simulated crowds (D4.3 3.5).

Every scenario of the ``challenge`` grid (densities x flows x layouts x seeds, crowd policy)
is run once per robot controller (crowdkit.challenge); each episode is written as canonical
Parquet (robot marked by ``is_robot``) under ``episodes/``, with ``metrics.csv`` (one row per
episode), ``profiles.csv`` (mean, std, n per controller) and the general and energetic profiles
(Figures 35, 36). The full 160-scenario grid runs as a Hydra multirun, one job per sub-grid.
"""

from __future__ import annotations

from omegaconf import DictConfig

from crowdkit.challenge import (ChallengeGrid, make_controller, plot_energetic_profile,
                                plot_general_profile, profile_table, run_grid)
from crowdkit.sensing.robot import LidarSensor
from pipelines.config import params_of, stage_params
from pipelines.dag import Stage, StageContext
from pipelines.progress import progress

METRICS = "metrics.csv"
PROFILES = "profiles.csv"


def grid_id(p: dict) -> str:
    """A readable name of the sub-grid, e.g. ``open+s_corridor_facing+crossing_s0``."""
    return (f"{'+'.join(p['layouts'])}_{'+'.join(p['flows'])}_"
            f"s{'+'.join(str(s) for s in p['seeds'])}")


def dataset_names(cfg: DictConfig) -> list[str]:
    return [f"challenge:{grid_id(stage_params(cfg, 'challenge'))}"]


def _grid(p: dict) -> ChallengeGrid:
    return ChallengeGrid(densities=p["densities"], flows=p["flows"], layouts=p["layouts"],
                         seeds=p["seeds"], policy=p["policy"], crowd_reacts=p["crowd_reacts"],
                         time_limit_s=p["time_limit_s"], dt_s=p["dt_s"], robot=p["robot"])


def build(cfg: DictConfig) -> list[Stage]:
    p = stage_params(cfg, "challenge")
    if p["lidar_every"]:  # the robot's LiDAR is the shared `sensor` group
        p["sensor"] = stage_params(cfg, "sensor")
        params_of(LidarSensor, p["sensor"], "sensor")
    _grid(p)  # refuse bad values before anything runs
    for name in p["controllers"]:
        make_controller(name)
    gid = grid_id(p)
    return [Stage(f"challenge/{gid}", run, params=p, code=("crowdkit.challenge", "crowdkit.sim"),
                  tags={"dataset": f"challenge:{gid}", "policy": p["policy"]})]


def run(ctx: StageContext) -> dict[str, float]:
    p = ctx.params
    controllers = [make_controller(name) for name in p["controllers"]]
    sensor = params_of(LidarSensor, p["sensor"], "sensor") if "sensor" in p else None
    grid = _grid(p)
    with progress(total=len(grid.episodes()) * len(controllers), desc=ctx.name,
                  unit="episode") as bar:
        table = run_grid(grid, controllers, workers=p["workers"],
                         out_dir=ctx.out_dir / "episodes", lidar_every=p["lidar_every"],
                         sensor=sensor, on_episode=lambda: bar.update(1))
    # wall_time_s is the one column that differs between identical runs: keep outputs exact
    table.drop(columns=["wall_time_s"], errors="ignore").to_csv(ctx.out_dir / METRICS,
                                                                index=False, float_format="%.6g")
    profiles = profile_table(table)
    profiles.to_csv(ctx.out_dir / PROFILES, float_format="%.6g")
    ctx.save_figure(plot_general_profile(table), "fig35_general_profiles.png")
    ctx.save_figure(plot_energetic_profile(table), "fig36_energetic_profiles.png")
    out = {"episodes": float(len(table))}
    means = table.groupby("controller").mean(numeric_only=True)
    for ctrl, row in means.iterrows():
        for col in ("success", "time_ratio", "path_ratio", "collisions", "min_distance_m"):
            if col in row:
                out[f"{ctrl}.{col}"] = float(row[col])
    return out
