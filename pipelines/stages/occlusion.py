"""Stages ``occlusion/<dataset>`` and ``occlusion/summary``: occlusion severity (D4.3 Figure 21).

Per dataset, a robot replaces each selected pedestrian in turn, follows its trajectory and
scans the others with a 2D LiDAR every ``frame_stride``-th frame (crowdkit.sensing). Output:
``occlusion.parquet`` with one row per (robot_id, frame, agent_id) and ``summary.csv`` with
D4.3's four categories per 1 m distance bin and overall. The summary stage stacks the datasets
into the Figure 21 chart.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from crowdkit import io, schema as S
from crowdkit.sensing.occlusion import CATEGORIES, summarize_occlusion
from crowdkit.sensing.plot import plot_occlusion_severity
from crowdkit.sensing.robot import LidarSensor, choose_robots, sense_crowd
from pipelines.config import config_keys, params_of, selected_datasets, stage_params
from pipelines.dag import Stage, StageContext
from pipelines.progress import progress
from pipelines.stages import ingest

OCCLUSION = "occlusion.parquet"
SUMMARY = "summary.csv"
MIN_AGENTS = 2  # the fewest agents this stage can work with (named by schema.require_agents)


def build(cfg: DictConfig) -> list[Stage]:
    params = {**stage_params(cfg, "occlusion"), "sensor": stage_params(cfg, "sensor")}
    params_of(LidarSensor, params["sensor"], "sensor")  # refuse bad values before anything runs
    with config_keys("occlusion"):  # the robot choice's arguments, on a table of no agents
        choose_robots(pd.DataFrame({S.AGENT_ID: [], S.FRAME: []}), robots=params["robots"],
                      max_robots=params["max_robots"])
    stages, names = [], []
    for ds in selected_datasets(cfg, "occlusion"):
        names.append(str(ds.name))
        stages.append(Stage(name=f"occlusion/{ds.name}", run=run,
                            params={**params, "dataset": str(ds.name), "seed": int(cfg.seed)},
                            inputs={"traj": ingest.stage_name(ds.name)},
                            code=("crowdkit.sensing",), tags={"dataset": str(ds.name)}))
    if len(names) > 1:
        stages.append(Stage(name="occlusion/summary", run=run_summary, params={"datasets": names},
                            inputs={n: f"occlusion/{n}" for n in names},
                            code=("crowdkit.sensing",)))
    return stages


def _robot_frames(traj: pd.DataFrame, robot_id: int, stride: int) -> np.ndarray:
    frames = np.sort(traj.loc[traj[S.AGENT_ID] == robot_id, S.FRAME].to_numpy())
    return frames[::stride]


def run(ctx: StageContext) -> dict[str, float]:
    p = ctx.params
    sensor = params_of(LidarSensor, p["sensor"], "sensor")
    traj = io.read_parquet(ctx.input("traj") / io.TRAJECTORIES)
    S.require_agents(traj, MIN_AGENTS,
                     what="a robot replacing one pedestrian and someone to occlude")
    with config_keys("occlusion"):
        robots = choose_robots(traj, robots=p["robots"], max_robots=p["max_robots"],
                               seed=p["seed"])
    tables = []
    with progress(total=len(robots), desc=ctx.name, unit="robot") as bar:
        for rid in robots:
            bar.update(1)
            frames = _robot_frames(traj, int(rid), int(p["frame_stride"]))
            if frames.size < 2:
                continue  # a single-sample track has no heading: the robot cannot replace it
            tables.append(sense_crowd(traj, robot_id=int(rid), frames=frames,
                                      **sensor.sense_kwargs()))
    table = pd.concat(tables, ignore_index=True) if tables else pd.DataFrame()
    table.to_parquet(ctx.out_dir / OCCLUSION, index=False)
    if table.empty:
        pd.DataFrame().to_csv(ctx.out_dir / SUMMARY, index=False)
        return {"robots": 0.0, "robot_frames": 0.0}
    summary = summarize_occlusion(table, by=("dataset",), distance_bin_m=p["distance_bin_m"])
    summary.to_csv(ctx.out_dir / SUMMARY, index=False, float_format="%.6g")
    ctx.save_figure(plot_occlusion_severity(summary), "fig21_occlusion_severity.png")
    overall = summary[summary["scope"] == "overall"].iloc[0]
    metrics = {
        "robots": float(table["robot_id"].nunique()),
        "robot_frames": float(table[["robot_id", "frame"]].drop_duplicates().shape[0]),
        "pedestrian_observations": float(len(table)),
        "in_range_fraction": float(table["in_range"].mean()),
        "detected_fraction": float(overall["detected_fraction"]),
        "occlusion_mean": float(table["occlusion"].mean()),
    }
    metrics.update({f"fraction_{c}": float(overall[c]) for c in CATEGORIES})
    return metrics


def run_summary(ctx: StageContext) -> dict[str, float]:
    parts = [pd.read_csv(ctx.input(n) / SUMMARY) for n in ctx.params["datasets"]]
    summary = pd.concat([s for s in parts if not s.empty], ignore_index=True)
    summary.to_csv(ctx.out_dir / SUMMARY, index=False, float_format="%.6g")
    ctx.save_figure(plot_occlusion_severity(summary), "fig21_occlusion_severity.png")
    overall = summary[summary["scope"] == "overall"].set_index("dataset")
    return {f"{d}.fraction_fully_occluded": float(overall.loc[d, "fully_occluded"])
            for d in overall.index}


def summarize(cfg: DictConfig, results) -> dict[str, float]:
    res = results.get("occlusion/summary")
    return dict(res.metrics) if res is not None else {}
