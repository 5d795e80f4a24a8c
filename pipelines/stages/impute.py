"""Stage ``impute/<dataset>``: crowd imputation against PCF and Vanilla-MOT (D4.3 2.2.6.4.3).

The protocol (robots, windows, walkable floor, prior occupancy, spacing, scoring) is
:mod:`crowdkit.imputation.protocol`; this stage builds its parameters from ``impute``,
``sensor``, ``ties`` and, for the tracked setting, ``perception`` (whose stage's tracks it
reads), loads the recording and the tie histograms, runs every robot-frame in each perception
setting (``impute.perception``, and the other one with ``impute.compare_perception``) and saves
``results.parquet`` (perception, robot_id, frame, method, hypothesis, mse, density, counts),
``examples.npz`` (the Figure 24 frames, the same robot-frames in each setting) and Figures 23
and 24 with the settings side by side. Metrics without a prefix are the chosen setting's;
``<setting>.<metric>`` gives each setting's.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from crowdkit import io, schema as S
from crowdkit.errors import ConfigError
from crowdkit.perception.track import TRACK_COLUMNS
from crowdkit.imputation.baselines import PCFParams, learn_pcf_prior
from crowdkit.imputation.likelihood import StyledLookup
from crowdkit.imputation.plot import plot_imputation_frames, plot_mse_vs_density
from crowdkit.imputation.protocol import (METHODS, ProtocolParams, calibrate, evaluate_robot_frame,
                                          PERCEPTION, robot_frames, robot_schedule, settings,
                                          tracked_robot_frames)
from crowdkit.imputation.sampling import ImputationParams
from crowdkit.perception.chain import PerceptionParams
from crowdkit.sensing.robot import LidarSensor
from crowdkit.ties.communities import strong_pairs_by_frame
from crowdkit.ties.histogram import HISTOGRAMS_NPZ, TieHistograms, training_frames
from crowdkit.ties.ties import TieParams, compute_ties
from pipelines.config import config_keys, params_of, selected_datasets, stage_params
from pipelines.dag import Stage, StageContext
from pipelines.headline import Table, percent
from pipelines.progress import progress
from pipelines.stages import ingest, perception as perception_stage, ties as ties_stage

RESULTS = "results.parquet"
TRACKS = "tracks.parquet"    # written by the perception stage
FRAMES = "frames.parquet"
EXAMPLES = "examples.npz"
N_EXAMPLES = 3  # the most occluded robot-frames, for Figure 24
MIN_AGENTS = 2  # the fewest agents this stage can work with (named by schema.require_agents)


def build(cfg: DictConfig) -> list[Stage]:
    params = {**stage_params(cfg, "impute"), "sensor": stage_params(cfg, "sensor"),
              "ties": stage_params(cfg, "ties"), "seed": int(cfg.seed)}
    protocol = _parse(params)[0]
    tracked = "tracked" in settings(protocol)
    if tracked and "perception" not in [str(k) for k in cfg.pipeline]:
        raise ConfigError("the tracked setting (impute.perception=tracked or "
                          "impute.compare_perception=true) reads the perception stage's tracks: "
                          "add `perception` to the pipeline, or set impute.perception="
                          "ground_truth impute.compare_perception=false", key="pipeline")
    if tracked:  # the perception scan and chain (its tracks come from the perception stage)
        params["perception_chain"] = stage_params(cfg, "perception")
        _perception(params)
    stages = []
    for ds in selected_datasets(cfg, "impute"):
        inputs = {"traj": ingest.stage_name(ds.name), "ties": ties_stage.stage_name(ds.name)}
        if tracked:
            inputs["perception"] = perception_stage.stage_name(ds.name)
        stages.append(Stage(
            name=f"impute/{ds.name}", run=run, params={**params, "dataset": str(ds.name)},
            inputs=inputs,
            code=("crowdkit.imputation", "crowdkit.sensing", "crowdkit.ties", "crowdkit.grid",
                  "crowdkit.perception"),
            tags={"dataset": str(ds.name)}))
    return stages


def _parse(p: dict):
    protocol = params_of(ProtocolParams, p, "impute",
                         ignore=("algorithm", "pcf", "sensor", "ties", "seed", "dataset",
                                 "perception_chain"))
    return (protocol, params_of(ImputationParams, p["algorithm"], "impute.algorithm"),
            params_of(PCFParams, p["pcf"], "impute.pcf"),
            params_of(LidarSensor, p["sensor"], "sensor"),
            params_of(TieParams, p["ties"], "ties", ignore=("train_fraction", "dataset")))


def _perception(p: dict) -> tuple[PerceptionParams, dict]:
    """The perception chain's parameters (the ``perception`` group) and its scan: the ``sensor``
    group's, the one the ground-truth setting sees."""
    chain = p["perception_chain"]
    own = {f.name for f in dataclasses.fields(PerceptionParams)}
    params = params_of(PerceptionParams, chain, "perception", ignore=tuple(set(chain) - own))
    return params, params_of(LidarSensor, p["sensor"], "sensor").sense_kwargs()


def run(ctx: StageContext) -> dict[str, float]:
    p = ctx.params
    protocol, algorithm, pcf, sensor, tie_params = _parse(dict(p))
    sets = settings(protocol)
    traj = io.read_parquet(ctx.input("traj") / io.TRAJECTORIES)
    S.require_agents(traj, MIN_AGENTS, what="a robot replacing one pedestrian and a crowd to impute")
    hist = StyledLookup(TieHistograms.from_npz(ctx.input("ties") / HISTOGRAMS_NPZ),
                        {"style": protocol.pdf_style})
    train = training_frames(traj[S.FRAME].to_numpy(), train_fraction=p["ties"]["train_fraction"])
    calib = calibrate(traj, train, protocol=protocol, body_radius_m=sensor.body_radius_m)
    train_rows = traj[traj[S.FRAME].isin(train)]
    pcf_prior = learn_pcf_prior(frames=[g[[S.X, S.Y]].to_numpy()
                                        for _, g in train_rows.groupby(S.FRAME, sort=True)])
    strong = strong_pairs_by_frame(compute_ties(traj, params=tie_params))
    if "tracked" in sets:
        chain, scan = _perception(dict(p))
        tracks = dict(tuple(pd.read_parquet(ctx.input("perception") / TRACKS).groupby("robot_id")))
        perceived = {int(r): g["frame"].to_numpy() for r, g in pd.read_parquet(
            ctx.input("perception") / FRAMES).groupby("robot_id")}

    def frames_of(setting, rid, frames):
        if setting == "ground_truth":
            return robot_frames(traj, robot_id=rid, frames=frames, sensor=sensor,
                                strong_pairs=strong)
        if rid not in perceived:
            raise ConfigError(f"robot {rid} was not perceived; perception.robots, test_fraction "
                              "and max_robots must cover the impute stage's robots",
                              key="perception.robots")
        return tracked_robot_frames(traj, robot_id=rid, frames=frames, perceived_frames=perceived[rid],
                                    tracks=tracks.get(rid, pd.DataFrame(columns=TRACK_COLUMNS)),
                                    scan=scan, perception=chain, tie_params=tie_params,
                                    seed=p["seed"])

    schedule = robot_schedule(traj, protocol=protocol, seed=p["seed"])
    by = "ground_truth" if "ground_truth" in sets else sets[0]  # occlusion by the sensor's rays
    rows, examples = [], {}
    with progress(total=len(sets) * sum(len(f) for _, f in schedule), desc=ctx.name,
                  unit="robot-frame") as bar:
        for rid, frames in schedule:
            for setting in sets:
                with config_keys("impute"):
                    for rf in frames_of(setting, rid, frames):
                        res = evaluate_robot_frame(rf, calibration=calib, protocol=protocol,
                                                   algorithm=algorithm, histograms=hist,
                                                   pcf_prior=pcf_prior, pcf=pcf, seed=p["seed"])
                        rows.extend({"perception": setting, **r} for r in res.rows)
                        examples.setdefault((rid, rf.frame), {})[setting] = res
                        bar.update(1)
            # keep the robot-frames where the LiDAR misses most pedestrians, for Figure 24
            keep = sorted(examples, key=lambda k: -examples[k][by].n_occluded)[:N_EXAMPLES]
            examples = {k: examples[k] for k in keep}
    results = pd.DataFrame(rows)
    results.insert(0, "dataset", p["dataset"])
    results.to_parquet(ctx.out_dir / RESULTS, index=False)
    chosen = sorted(examples.values(), key=lambda e: -e[by].n_occluded)
    _save_examples(ctx, [_titled(e[s].example, s) for e in chosen for s in sets])
    if not results.empty:
        ctx.save_figure(plot_mse_vs_density(_by_setting(results)), "fig23_mse_vs_density.png")
    out = metrics_of(results[results["perception"] == sets[0]]) if not results.empty else \
        metrics_of(results)
    for s in sets:
        part = results[results["perception"] == s] if not results.empty else results
        out.update({f"{s}.{k}": v for k, v in metrics_of(part).items()})
    return {**out, "prior_occupancy": calib.prior_occupancy,
            "rho_bar_per_m2": calib.rho_bar_per_m2, "min_separation_m": calib.min_separation_m}


def _titled(example, setting: str):
    return dataclasses.replace(example, title=f"{setting}: {example.title}")


def _by_setting(results: pd.DataFrame) -> pd.DataFrame:
    """One Figure 23 panel per (dataset, perception setting)."""
    out = results.copy()
    out["dataset"] = out["dataset"].astype(str) + " (" + out["perception"].astype(str) + ")"
    return out


def _save_examples(ctx: StageContext, frames) -> None:
    if not frames:
        return
    arrays = {}
    for k, fr in enumerate(frames):
        g = fr.grid
        arrays.update({f"{k}_grid": np.array([g.x_min_m, g.y_min_m, g.nx, g.ny, g.cells_per_m]),
                       f"{k}_robot": fr.robot_xy, f"{k}_truth": fr.truth_xy,
                       f"{k}_detected": fr.detected_xy, f"{k}_blind": fr.blind, f"{k}_q": fr.q,
                       f"{k}_imputed": fr.imputed_xy, f"{k}_title": np.array(fr.title)})
    np.savez(ctx.out_dir / EXAMPLES, **arrays)
    ctx.save_figure(plot_imputation_frames(frames), "fig24_imputation_frames.png")


def metrics_of(results: pd.DataFrame) -> dict[str, float]:
    if results.empty:
        return {"robot_frames": 0.0}
    per = results.groupby("method")["mse"].mean()
    out = {f"mse_{m}": float(per.get(m, np.nan)) for m in METHODS}
    van = out["mse_vanilla_mot"]
    for m in ("ours", "pcf"):
        out[f"improvement_{m}_over_vanilla"] = (van - out[f"mse_{m}"]) / van if van > 0 else 0.0
    rf = results[["robot_id", "frame"]].drop_duplicates()
    base = results[results["method"] == "vanilla_mot"]
    out.update({
        "robot_frames": float(len(rf)),
        "robots": float(results["robot_id"].nunique()),
        "density_mean": float(base["density"].mean()),
        "detected_fraction": float(base["n_detected"].sum() / max((base["n_true"] - 1).sum(), 1)),
        "imputed_per_frame_ours": float(results.loc[results["method"] == "ours", "n_imputed"].mean()),
        "imputed_per_frame_pcf": float(results.loc[results["method"] == "pcf", "n_imputed"].mean()),
    })
    return out


def summarize(cfg: DictConfig, results) -> dict[str, float]:
    out = {}
    for name, res in results.items():
        if name.startswith("impute/"):
            prefix = "" if len([n for n in results if n.startswith("impute/")]) == 1 else name[7:] + "."
            out.update({prefix + k: v for k, v in res.metrics.items()})
    return out


def headline(cfg: DictConfig, results) -> list[Table]:
    """The MSE table of each imputed dataset: ours, PCF, Vanilla-MOT and the improvement, per
    perception setting side by side, with the tracker's MOTA and IDF1."""
    tables = []
    for name, res in results.items():
        m = res.metrics
        if not name.startswith("impute/") or not m.get("robot_frames"):
            continue
        chosen = str(cfg.impute.perception)
        sets = [s for s in (chosen, *PERCEPTION) if f"{s}.mse_ours" in m]
        sets = list(dict.fromkeys(sets))                       # the chosen setting first
        header = ("method",) + tuple(h for s in sets for h in (f"MSE {s}", "vs Vanilla-MOT"))
        rows = tuple((label,) + tuple(v for s in sets for v in (
            m[f"{s}.mse_{key}"], percent(m[f"{s}.improvement_{key}_over_vanilla"])
            if key != "vanilla_mot" else ""))
            for key, label in (("ours", "ours"), ("pcf", "PCF"), ("vanilla_mot", "Vanilla-MOT")))
        mot = results.get(perception_stage.stage_name(name[len("impute/"):]))
        track = (f"; tracker MOTA {mot.metrics['mota']:.3f}, IDF1 {mot.metrics['idf1']:.3f}"
                 if mot is not None and "mota" in mot.metrics else "")
        tables.append(Table(
            f"{name}: occupancy-map MSE per robot-frame (D4.3 Table 1), "
            f"{int(m['robots'])} robots, {int(m['robot_frames'])} robot-frames{track}",
            header, rows))
    return tables
