"""Stage ``impute/<dataset>``: crowd imputation against PCF and Vanilla-MOT (D4.3 2.2.6.4.3).

The protocol (robots, windows, walkable floor, prior occupancy, spacing, scoring) is
:mod:`crowdkit.imputation.protocol`; this stage builds its parameters from ``impute``,
``sensor`` and ``ties``, loads the recording and the tie histograms, runs every robot-frame and
saves ``results.parquet`` (robot_id, frame, method, hypothesis, mse, density, counts),
``examples.npz`` (the Figure 24 frames) and Figures 23 and 24.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from crowdkit import io, schema as S
from crowdkit.imputation.baselines import PCFParams, learn_pcf_prior
from crowdkit.imputation.likelihood import StyledLookup
from crowdkit.imputation.plot import plot_imputation_frames, plot_mse_vs_density
from crowdkit.imputation.protocol import (METHODS, ProtocolParams, calibrate, evaluate_robot_frame,
                                          robot_frames, robot_schedule)
from crowdkit.imputation.sampling import ImputationParams
from crowdkit.sensing.robot import LidarSensor
from crowdkit.ties.communities import strong_pairs_by_frame
from crowdkit.ties.histogram import HISTOGRAMS_NPZ, TieHistograms, training_frames
from crowdkit.ties.ties import TieParams, compute_ties
from pipelines.config import params_of, selected_datasets, stage_params
from pipelines.dag import Stage, StageContext
from pipelines.headline import Table, percent
from pipelines.progress import progress
from pipelines.stages import ingest, ties as ties_stage

RESULTS = "results.parquet"
EXAMPLES = "examples.npz"
N_EXAMPLES = 3  # the most occluded robot-frames, for Figure 24


def build(cfg: DictConfig) -> list[Stage]:
    params = {**stage_params(cfg, "impute"), "sensor": stage_params(cfg, "sensor"),
              "ties": stage_params(cfg, "ties"), "seed": int(cfg.seed)}
    _parse(params)  # refuse bad values before anything runs
    stages = []
    for ds in selected_datasets(cfg, "impute"):
        stages.append(Stage(
            name=f"impute/{ds.name}", run=run, params={**params, "dataset": str(ds.name)},
            inputs={"traj": ingest.stage_name(ds.name), "ties": ties_stage.stage_name(ds.name)},
            code=("crowdkit.imputation", "crowdkit.sensing", "crowdkit.ties", "crowdkit.grid"),
            tags={"dataset": str(ds.name)}))
    return stages


def _parse(p: dict):
    protocol = params_of(ProtocolParams, p, "impute",
                         ignore=("algorithm", "pcf", "sensor", "ties", "seed", "dataset"))
    return (protocol, params_of(ImputationParams, p["algorithm"], "impute.algorithm"),
            params_of(PCFParams, p["pcf"], "impute.pcf"),
            params_of(LidarSensor, p["sensor"], "sensor"),
            params_of(TieParams, p["ties"], "ties", ignore=("train_fraction", "dataset")))


def run(ctx: StageContext) -> dict[str, float]:
    p = ctx.params
    protocol, algorithm, pcf, sensor, tie_params = _parse(dict(p))
    traj = io.read_parquet(ctx.input("traj") / io.TRAJECTORIES)
    hist = StyledLookup(TieHistograms.from_npz(ctx.input("ties") / HISTOGRAMS_NPZ),
                        {"style": protocol.pdf_style})
    train = training_frames(traj[S.FRAME].to_numpy(), train_fraction=p["ties"]["train_fraction"])
    calib = calibrate(traj, train, protocol=protocol, body_radius_m=sensor.body_radius_m)
    train_rows = traj[traj[S.FRAME].isin(train)]
    pcf_prior = learn_pcf_prior(frames=[g[[S.X, S.Y]].to_numpy()
                                        for _, g in train_rows.groupby(S.FRAME, sort=True)])
    strong = strong_pairs_by_frame(compute_ties(traj, params=tie_params))

    schedule = robot_schedule(traj, protocol=protocol, seed=p["seed"])
    rows, examples = [], []
    with progress(total=sum(len(f) for _, f in schedule), desc=ctx.name,
                  unit="robot-frame") as bar:
        for rid, frames in schedule:
            for rf in robot_frames(traj, robot_id=rid, frames=frames, sensor=sensor,
                                   strong_pairs=strong):
                res = evaluate_robot_frame(rf, calibration=calib, protocol=protocol,
                                           algorithm=algorithm, histograms=hist,
                                           pcf_prior=pcf_prior, pcf=pcf, seed=p["seed"])
                rows.extend(res.rows)
                examples.append(res)
                examples = sorted(examples, key=lambda e: -e.n_occluded)[:N_EXAMPLES]
                bar.update(1)
    results = pd.DataFrame(rows)
    results.insert(0, "dataset", p["dataset"])
    results.to_parquet(ctx.out_dir / RESULTS, index=False)
    _save_examples(ctx, [e.example for e in examples])
    if not results.empty:
        ctx.save_figure(plot_mse_vs_density(results), "fig23_mse_vs_density.png")
    return {**metrics_of(results), "prior_occupancy": calib.prior_occupancy,
            "rho_bar_per_m2": calib.rho_bar_per_m2, "min_separation_m": calib.min_separation_m}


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
    """The MSE table of each imputed dataset: ours, PCF, Vanilla-MOT and the improvement."""
    tables = []
    for name, res in results.items():
        m = res.metrics
        if not name.startswith("impute/") or not m.get("robot_frames"):
            continue
        rows = ((label, m[f"mse_{key}"], percent(m[f"improvement_{key}_over_vanilla"])
                 if key != "vanilla_mot" else "")
                for key, label in (("ours", "ours"), ("pcf", "PCF"), ("vanilla_mot", "Vanilla-MOT")))
        tables.append(Table(
            f"{name}: occupancy-map MSE per robot-frame (D4.3 Table 1), "
            f"{int(m['robots'])} robots, {int(m['robot_frames'])} robot-frames",
            ("method", "MSE", "improvement over Vanilla-MOT"), tuple(rows)))
    return tables
