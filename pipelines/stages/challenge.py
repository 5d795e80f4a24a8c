"""Stage ``challenge/<grid>``: robot-navigation episodes in simulated crowds (D4.3 3.5).

Every scenario of the ``challenge`` grid (densities x flows x layouts x seeds; ``n_seeds`` = N
gives seeds 0..N-1) is run once per robot controller (crowdkit.challenge); each episode is
written as canonical Parquet (robot marked by ``is_robot``) under ``episodes/``, with
``metrics.csv`` (one row per episode, with its outcome), ``protocol.json`` (robot and crowd
speeds, time limit, visibility, seeds), ``outcomes.csv`` (outcome rates with
Wilson 95 % intervals and mean time to goal per controller), ``profiles.csv`` (mean, std, n per
controller) and the general and energetic profiles (Figures 35, 36), with the ranking (outcome
rates "rate [Wilson 95 %]", best success first) beside Figure 35 in the report. Parent-run metrics:
``<controller>/success_rate``, ``/collision_rate``, ``/obstacle_collision_rate``,
``/timeout_rate`` and ``/time_to_goal_s`` (mean over successes). The full 160-scenario grid runs
as a Hydra multirun, one job per sub-grid.
"""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path

import pandas as pd
from omegaconf import DictConfig

from crowdkit.challenge import (
    OUTCOMES,
    ChallengeGrid,
    animate_episode,
    best_and_worst,
    build_scenario,
    make_controller,
    outcome_table,
    plot_energetic_profile,
    plot_general_profile,
    profile_table,
    run_grid,
)
from crowdkit.challenge.controllers.registry import controller_source
from crowdkit.challenge.scenarios import protocol_record
from crowdkit.errors import ConfigError
from crowdkit.geometry import polygon_edges
from crowdkit.io import read_parquet
from crowdkit.sensing.robot import LidarSensor
from pipelines.config import config_keys, params_of, stage_params
from pipelines.dag import FIGURES, Stage, StageContext
from pipelines.progress import progress

METRICS = "metrics.csv"
PROFILES = "profiles.csv"
OUTCOME_RATES = "outcomes.csv"
PROTOCOL = "protocol.json"
RANKING = "fig35_general_profiles.csv"  # shown beside Figure 35 in reports/index.html


def grid_id(p: dict) -> str:
    """A readable name of the sub-grid, e.g. ``open+s_corridor_facing+crossing_n20``
    (``_s0+1`` for a seed list, ``_invisible`` when the crowd does not see the robot)."""
    seeds = f"n{p['n_seeds']}" if p.get("n_seeds") else f"s{'+'.join(str(s) for s in p['seeds'])}"
    vis = "" if p["crowd_reacts"] else "_invisible"
    return f"{'+'.join(p['layouts'])}_{'+'.join(p['flows'])}_{seeds}{vis}"


def dataset_names(cfg: DictConfig) -> list[str]:
    return [f"challenge:{grid_id(stage_params(cfg, 'challenge'))}"]


def ranking(rates: pd.DataFrame) -> pd.DataFrame:
    """``outcome_table`` rates as the report shows them: episodes, each outcome as
    "rate [lo, hi]" (Wilson 95 %), mean time to goal (s); best success first."""
    r = rates.sort_values("success", ascending=False, kind="stable")
    out = pd.DataFrame({"episodes": r["n"].to_numpy()}, index=r.index.rename("controller"))
    for o in OUTCOMES:
        out[o] = [f"{v:.2f} [{lo:.2f}, {hi:.2f}]"
                  for v, lo, hi in zip(r[o], r[f"{o}_lo"], r[f"{o}_hi"])]
    out["time_to_goal_s"] = r["time_to_goal_s"].round(1).to_numpy()
    return out


RUN_KEYS = ("controllers", "workers", "lidar_every", "end_on_collision", "sensor", "animate")


def _grid(p: dict) -> ChallengeGrid:
    """The grid of the config (its keys are ChallengeGrid's fields, beside RUN_KEYS)."""
    return params_of(ChallengeGrid, p, "challenge", ignore=RUN_KEYS)


def build(cfg: DictConfig) -> list[Stage]:
    p = stage_params(cfg, "challenge")
    if p["lidar_every"]:  # the robot's LiDAR is the shared `sensor` group
        p["sensor"] = stage_params(cfg, "sensor")
        params_of(LidarSensor, p["sensor"], "sensor")
    for key, what in (("workers", "0: one per CPU core"), ("animate", "0: none")):
        if isinstance(p[key], bool) or not isinstance(p[key], int) or p[key] < 0:
            raise ConfigError(f"must be an integer >= 0 ({what}), got {p[key]!r}",
                              key=f"challenge.{key}")
    with config_keys("challenge"):
        _grid(p).episodes()  # refuse bad values before anything runs
    with config_keys("challenge", {"controllers": "controllers"}):
        ctrls = [make_controller(e) for e in p["controllers"]]
        names = [c.name for c in ctrls]
        # a user's source and a learned controller's weights are inputs of the stage
        sources = tuple(f for f in map(controller_source, p["controllers"]) if f is not None)
        weights = [Path(w) for w in (getattr(c, "weights", None) for c in ctrls) if w]
        sources += tuple(w for w in weights if w.is_file())
    if len(set(names)) != len(names):
        raise ConfigError(f"controllers need distinct names, got {names}",
                          key="challenge.controllers")
    gid = grid_id(p)
    return [Stage(f"challenge/{gid}", run, params=p, files=sources,
                  code=("crowdkit.challenge", "crowdkit.sim", "crowdkit.geometry"),
                  tags={"dataset": f"challenge:{gid}", "policy": p["policy"]})]


def run(ctx: StageContext) -> dict[str, float]:
    p = ctx.params
    controllers = [make_controller(e) for e in p["controllers"]]
    sensor = params_of(LidarSensor, p["sensor"], "sensor") if "sensor" in p else None
    grid = _grid(p)
    with progress(total=len(grid.episodes()) * len(controllers), desc=ctx.name,
                  unit="episode") as bar:
        table = run_grid(grid, controllers, workers=p["workers"] or os.cpu_count() or 1,
                         out_dir=ctx.out_dir / "episodes", lidar_every=p["lidar_every"],
                         end_on_collision=p["end_on_collision"], sensor=sensor,
                         on_episode=lambda: bar.update(1))
    # wall_time_s is the one column that differs between identical runs: keep outputs exact
    table.drop(columns=["wall_time_s"], errors="ignore").to_csv(ctx.out_dir / METRICS,
                                                                index=False, float_format="%.6g")
    record = {**protocol_record(grid), "end_on_collision": p["end_on_collision"],
              "controllers": {c.name: {"class": f"{type(c).__module__}:{type(c).__qualname__}",
                                       **(dataclasses.asdict(c) if dataclasses.is_dataclass(c)
                                          else {})} for c in controllers}}
    (ctx.out_dir / PROTOCOL).write_text(json.dumps(record, indent=2, default=str) + "\n")
    rates = outcome_table(table)
    rates.to_csv(ctx.out_dir / OUTCOME_RATES, float_format="%.6g")
    profile_table(table).to_csv(ctx.out_dir / PROFILES, float_format="%.6g")
    ctx.save_figure(plot_general_profile(table), "fig35_general_profiles.png")
    ctx.save_figure(plot_energetic_profile(table), "fig36_energetic_profiles.png")
    ranking(rates).to_csv(ctx.out_dir / FIGURES / RANKING)
    if p["animate"]:
        _animate(ctx, grid, table, p["animate"])
    out = {"episodes": float(len(table))}
    for ctrl, row in rates.iterrows():
        for o in OUTCOMES:
            out[f"{ctrl}/{o}_rate"] = float(row[o])
        out[f"{ctrl}/time_to_goal_s"] = float(row["time_to_goal_s"])
    return out


def _animate(ctx: StageContext, grid: ChallengeGrid, table: pd.DataFrame, n: int) -> None:
    """``anim_<controller>_<best|worst>_<k>.gif`` in the figures: each controller's best and
    worst episodes (crowdkit.challenge.best_and_worst)."""
    specs = {s.id: s for s in grid.episodes()}
    scenario = dict(zip(table["episode"], table["scenario"]))
    for row in best_and_worst(table, n).itertuples():
        sc = build_scenario(specs[scenario[row.episode]])
        body = next(a.radius_m for a in sc.crowd.agents) - sc.buffer_m
        name = f"anim_{row.controller}_{row.rank.replace(' ', '_')}.gif"
        animate_episode(read_parquet(ctx.out_dir / "episodes" / f"{row.episode}.parquet"),
                        ctx.out_dir / FIGURES / name, robot_radius_m=sc.robot.radius_m,
                        person_radius_m=body, segments=polygon_edges(sc.crowd.obstacles),
                        goal=sc.goal, title=f"{row.controller}, {row.rank}: {row.episode}")


def summarize(cfg: DictConfig, results) -> dict[str, float]:
    """Parent-run metrics: the outcome rates and time to goal per controller."""
    out = {}
    for name, res in results.items():
        if name.startswith("challenge/"):
            out.update(res.metrics)
    return out
