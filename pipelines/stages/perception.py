"""Stages ``perception/<dataset>`` and ``perception/summary``: what the robot can perceive
(D4.3 2.2.6.1).

Per dataset, a robot replaces each selected pedestrian (the impute stage's test robots by
default) and runs the chain of crowdkit.perception at every ``frame_stride``-th frame of its
track: the ``sensor`` group's LiDAR (D4.3's 0.5 deg / [0.05, 8] m at leg height, the scan the
occlusion and impute stages see) with range noise and dropped returns, the leg detector, the
Kalman tracker. The ``perception`` group's names are the fields of PerceptionParams
(``detector``, ``tracker``: DetectorParams, TrackerParams) and the stage's own (robots, bins).
Outputs (robots run on ``workers`` processes, 0: every core, with the same results as one):

- ``tracks.parquet``: every kept track per robot and frame (robot_id, frame, t, track_id, x, y,
  vx, vy, matched, detection, reported, sigma_m), the tracker's internal histories;
  ``reported`` marks its output; with ``noise_free_tracks`` also ``tracks_noise_free.parquet``,
  the tracker on the noise-free scan (the imputation ablation's); ``detections.parquet``,
  ``truth.parquet`` (persons in range with their evaluation), ``frames.parquet`` (local
  density at the robot);
- ``detector.csv``: precision, recall, recall of visible persons, centre error per distance bin;
- ``mot.csv``: CLEAR-MOT of each counting (crowdkit.perception.evaluation) overall and per
  local-density bin (a bin's frames as sequences of their own: a switch across bins is not
  counted); figures: detector by distance, MOTA/IDF1 by density.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import pandas as pd
from omegaconf import DictConfig

from crowdkit import io, schema as S
from crowdkit.errors import ConfigError, InputError
from crowdkit.perception.affinity import Affinity
from crowdkit.perception.chain import (
    PerceptionParams,
    mot_by_density,
    perceive_robots,
    perception_schedule,
)
from crowdkit.perception.evaluation import summarize_detections
from crowdkit.perception.plot import plot_detector_by_distance, plot_mot_by_density
from crowdkit.perception.track import TrackerParams
from crowdkit.sensing.robot import LidarSensor
from pipelines.config import PROJECT_ROOT, config_keys, params_of, selected_datasets, stage_params
from pipelines.dag import Stage, StageContext
from pipelines.progress import progress
from pipelines.stages import ingest

TRACKS = "tracks.parquet"
TRACKS_NOISE_FREE = "tracks_noise_free.parquet"
DETECTIONS = "detections.parquet"
TRUTH = "truth.parquet"
FRAMES = "frames.parquet"
DETECTOR = "detector.csv"
MOT = "mot.csv"
STAGE_KEYS = ("robots", "test_fraction", "max_robots", "max_s_per_robot", "frame_stride",
              "distance_bin_m", "density_edges_per_m2", "sensor", "seed", "dataset", "workers",
              "noise_free_tracks")
MIN_AGENTS = 2  # the fewest agents this stage can work with (named by schema.require_agents)


def stage_name(dataset_name: str) -> str:
    return f"perception/{dataset_name}"


def build(cfg: DictConfig) -> list[Stage]:
    params = {**stage_params(cfg, "perception"), "sensor": stage_params(cfg, "sensor")}
    chain, _ = parse(params)  # refuse bad values before anything runs
    files = affinity_files(chain.tracker)
    stages, names = [], []
    for ds in selected_datasets(cfg, "perception"):
        names.append(str(ds.name))
        stages.append(Stage(name=stage_name(ds.name), run=run,
                            params={**params, "dataset": str(ds.name), "seed": int(cfg.seed)},
                            inputs={"traj": ingest.stage_name(ds.name)},
                            code=("crowdkit.perception", "crowdkit.sensing"), files=files,
                            tags={"dataset": str(ds.name)}))
    if len(names) > 1:
        stages.append(Stage(name="perception/summary", run=run_summary,
                            params={"datasets": names}, inputs={n: stage_name(n) for n in names},
                            code=("crowdkit.perception",)))
    return stages


def affinity_files(tracker: TrackerParams) -> tuple[Path, ...]:
    """The learned association's file (part of the stage's key), checked; none otherwise."""
    if tracker.association != "learned":
        return ()
    path = Path(tracker.affinity_path)
    key = "perception.tracker.affinity_path"
    if not path.is_file():
        raise ConfigError(f"no file {path} (python -m pipelines.fit_affinity --write makes "
                          "models/affinity/hermes.npz)", key=key)
    try:
        Affinity.load(path)
    except InputError as e:
        raise ConfigError(str(e), key=key) from e
    return (path,)


def parse(p: dict) -> tuple[PerceptionParams, dict]:
    """The chain's parameters and the scan's sense_crowd keyword arguments; errors name the key."""
    chain = params_of(PerceptionParams, p, "perception", ignore=STAGE_KEYS)
    path = chain.tracker.affinity_path
    if path and not Path(path).is_absolute():   # the config's path is the project's, kept short
        chain = dataclasses.replace(chain, tracker=dataclasses.replace(
            chain.tracker, affinity_path=str(PROJECT_ROOT / path)))
    scan = params_of(LidarSensor, p["sensor"], "sensor").sense_kwargs()
    if isinstance(p["distance_bin_m"], bool) or not (
            isinstance(p["distance_bin_m"], (int, float)) and p["distance_bin_m"] > 0):
        raise ConfigError(f"must be a width > 0 in m, got {p['distance_bin_m']!r}",
                          key="perception.distance_bin_m")
    return chain, scan


def run(ctx: StageContext) -> dict[str, float]:
    p = ctx.params
    params, scan = parse(dict(p))
    traj = io.read_parquet(ctx.input("traj") / io.TRAJECTORIES)
    S.require_agents(traj, MIN_AGENTS,
                     what="a robot replacing one pedestrian and someone to perceive")
    with config_keys("perception"):
        schedule = perception_schedule(
            traj, robots=p["robots"], test_fraction=p["test_fraction"], max_robots=p["max_robots"],
            seed=p["seed"], max_s_per_robot=p["max_s_per_robot"], frame_stride=p["frame_stride"])
    start = time.perf_counter()
    with progress(total=len(schedule), desc=ctx.name, unit="robot") as bar, \
            config_keys("perception"):
        runs = perceive_robots(traj, schedule, sensor=scan, params=params, seed=p["seed"],
                               workers=p["workers"], done=bar.update)
    seconds = time.perf_counter() - start
    if p["noise_free_tracks"]:
        clean = dataclasses.replace(params, range_noise_m=0.0, dropout=0.0)
        nf = perceive_robots(traj, schedule, sensor=scan, params=clean, seed=p["seed"],
                             workers=p["workers"])
        pd.concat([r.tracks for r in nf], ignore_index=True).to_parquet(
            ctx.out_dir / TRACKS_NOISE_FREE, index=False)
    n_frames = sum(len(r.frames) for r in runs)
    tables = {name: pd.concat([getattr(r, name) for r in runs], ignore_index=True)
              if runs else pd.DataFrame() for name in ("tracks", "detections", "truth", "frames")}
    for name, fn in (("tracks", TRACKS), ("detections", DETECTIONS), ("truth", TRUTH),
                     ("frames", FRAMES)):
        tables[name].to_parquet(ctx.out_dir / fn, index=False)
    if not runs:
        return {"robots": 0.0, "robot_frames": 0.0}
    det = summarize_detections(tables["truth"], tables["detections"],
                               distance_bin_m=p["distance_bin_m"],
                               range_max_m=p["sensor"]["range_max_m"])
    det.insert(0, "dataset", p["dataset"])
    det.to_csv(ctx.out_dir / DETECTOR, index=False, float_format="%.6g")
    with config_keys("perception"):
        mot = mot_by_density(runs, edges=p["density_edges_per_m2"], params=params)
    mot.insert(0, "dataset", p["dataset"])
    mot.to_csv(ctx.out_dir / MOT, index=False, float_format="%.6g")
    ctx.save_figure(plot_detector_by_distance({p["dataset"]: det}), "detector_by_distance.png")
    ctx.save_figure(plot_mot_by_density({p["dataset"]: mot}), "mot_by_density.png")
    return metrics_of(det, mot) | {
        "robots": float(len(runs)), "robot_frames": float(n_frames),
        "ms_per_robot_frame": 1e3 * seconds / n_frames}


def metrics_of(det: pd.DataFrame, mot: pd.DataFrame) -> dict[str, float]:
    """``mota``, ``idf1``, ... of the visible counting; ``mota_dontcare``, ``idf1_in_range``, ...
    of the others; ``<metric>.density_<bin>`` per local-density bin; the detector's scores."""
    out = {}
    for counting, part in mot.groupby("counting", sort=False):
        suffix = "" if counting == "visible" else f"_{counting}"
        o = part[part["scope"] == "overall"].iloc[0]
        keys = ("mota", "motp_m", "idf1", "id_switches", "fragmentations", "recall",
                "precision", "unique_objects") if not suffix else ("mota", "idf1", "id_switches")
        out.update({f"{k}{suffix}": float(o[k]) for k in keys})
        out[f"id_switches_per_person{suffix}"] = float(o["id_switches"] / o["unique_objects"]) \
            if o["unique_objects"] else float("nan")
        for _, r in part[part["scope"] != "overall"].iterrows():
            out[f"mota{suffix}.density_{r['scope']}"] = float(r["mota"])
            out[f"idf1{suffix}.density_{r['scope']}"] = float(r["idf1"])
    d = det[det["bin"] == "overall"].iloc[0]
    out.update({f"detector_{k}": float(d[k]) for k in ("precision", "recall", "recall_visible",
                                                       "centre_error_m")})
    return out


def run_summary(ctx: StageContext) -> dict[str, float]:
    names = ctx.params["datasets"]
    det = {n: pd.read_csv(ctx.input(n) / DETECTOR) for n in names
           if (ctx.input(n) / DETECTOR).is_file()}
    mot = {n: pd.read_csv(ctx.input(n) / MOT) for n in names if (ctx.input(n) / MOT).is_file()}
    if det:
        pd.concat(det.values(), ignore_index=True).to_csv(ctx.out_dir / DETECTOR, index=False,
                                                          float_format="%.6g")
        pd.concat(mot.values(), ignore_index=True).to_csv(ctx.out_dir / MOT, index=False,
                                                          float_format="%.6g")
        ctx.save_figure(plot_detector_by_distance(det), "detector_by_distance.png")
        ctx.save_figure(plot_mot_by_density(mot), "mot_by_density.png")
    out = {}
    for n, t in mot.items():
        for counting, part in t.groupby("counting", sort=False):
            suffix = "" if counting == "visible" else f"_{counting}"
            o = part[part["scope"] == "overall"].iloc[0]
            out.update({f"{n}.mota{suffix}": float(o["mota"]),
                        f"{n}.idf1{suffix}": float(o["idf1"])})
    return out


def summarize(cfg: DictConfig, results) -> dict[str, float]:
    res = results.get("perception/summary")
    if res is not None:
        return dict(res.metrics)
    return {f"perception.{k}": v for name, r in results.items()
            if name.startswith("perception/") for k, v in r.metrics.items()
            if k in ("mota", "idf1", "mota_dontcare", "idf1_dontcare", "motp_m", "id_switches",
                     "id_switches_per_person_dontcare", "detector_recall_visible")}
