"""Stage ``impute/<dataset>``: crowd imputation against PCF and Vanilla-MOT (D4.3 2.2.6.4.3).

The protocol (robots, windows, walkable floor, prior occupancy, spacing, scoring) is
:mod:`crowdkit.imputation.protocol`, what the robot knows in each perception setting
:mod:`crowdkit.imputation.knowledge`. This stage builds their parameters from ``impute``,
``sensor``, ``ties`` and ``perception``, loads the recording, the tie histograms and ties (the
ties stage's) and the perception stage's tracks and sightings, scores every robot-frame in each
setting (``impute.perception``; ground_truth too with ``compare_perception``; all four with
``ablation``) on ``impute.workers`` processes, and saves ``results.parquet`` (perception,
robot_id, frame, method, hypothesis, mse, density, counts), ``examples.npz`` (the Figure 24
frames, the same robot-frames in each setting) and Figures 23 and 24. Metrics without a prefix
are the chosen setting's, ``<setting>.<metric>`` each setting's; every MSE and improvement has
a 95 % bootstrap interval over robots (``_lo``, ``_hi``; crowdkit.metrics.bootstrap).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from crowdkit import io, schema as S
from crowdkit.errors import ConfigError
from crowdkit.imputation.baselines import PCFParams
from crowdkit.imputation.knowledge import SETTINGS, TRACKED
from crowdkit.imputation.likelihood import StyledLookup
from crowdkit.imputation.plot import plot_imputation_frames, plot_mse_vs_density
from crowdkit.imputation.protocol import (
    METHODS,
    DatasetInputs,
    ProtocolParams,
    RobotInputs,
    evaluate_robots,
    prepare_inputs,
    settings,
)
from crowdkit.imputation.sampling import ImputationParams
from crowdkit.metrics.bootstrap import cluster_bootstrap, percentile_interval
from crowdkit.perception.chain import PerceptionParams
from crowdkit.sensing.robot import LidarSensor
from crowdkit.ties.histogram import HISTOGRAMS_NPZ, TieHistograms, training_frames
from crowdkit.ties.ties import TieParams
from pipelines.config import config_keys, params_of, selected_datasets, stage_params
from pipelines.dag import Stage, StageContext
from pipelines.headline import Table, percent
from pipelines.progress import progress
from pipelines.stages import ingest, perception as perception_stage, ties as ties_stage

RESULTS = "results.parquet"
TRACKS = perception_stage.TRACKS
FRAMES = perception_stage.FRAMES
TIES = ties_stage.TIES
EXAMPLES = "examples.npz"
N_EXAMPLES = 3  # the most occluded robot-frames, for Figure 24
MIN_AGENTS = 2  # the fewest agents this stage can work with (named by schema.require_agents)


def build(cfg: DictConfig) -> list[Stage]:
    params = {**stage_params(cfg, "impute"), "sensor": stage_params(cfg, "sensor"),
              "ties": stage_params(cfg, "ties"), "seed": int(cfg.seed)}
    protocol = _parse(params)[0]
    perceived = [s for s in settings(protocol) if s != "ground_truth"]
    if perceived and "perception" not in [str(k) for k in cfg.pipeline]:
        raise ConfigError(f"the settings {perceived} read the perception stage's tracks and "
                          "sightings: add `perception` to the pipeline, or set impute.perception="
                          "ground_truth impute.compare_perception=false", key="pipeline")
    if protocol.ablation and not cfg.perception.noise_free_tracks:
        raise ConfigError("the ablation's tracked_noise_free setting needs the perception "
                          "stage's noise-free tracks", key="perception.noise_free_tracks")
    if perceived:  # the perception chain (its tracks come from the perception stage)
        params["perception_chain"] = stage_params(cfg, "perception")
        _perception(params)
    stages = []
    for ds in selected_datasets(cfg, "impute"):
        inputs = {"traj": ingest.stage_name(ds.name), "ties": ties_stage.stage_name(ds.name)}
        if perceived:
            inputs["perception"] = perception_stage.stage_name(ds.name)
        stages.append(Stage(
            name=f"impute/{ds.name}", run=run, params={**params, "dataset": str(ds.name)},
            inputs=inputs,
            code=("crowdkit.imputation", "crowdkit.sensing", "crowdkit.ties", "crowdkit.grid",
                  "crowdkit.perception", "crowdkit.metrics", "crowdkit.parallel"),
            tags={"dataset": str(ds.name)}))
    return stages


STAGE_KEYS = ("algorithm", "pcf", "sensor", "ties", "seed", "dataset", "perception_chain",
              "workers", "n_bootstrap")


def _parse(p: dict):
    protocol = params_of(ProtocolParams, p, "impute", ignore=STAGE_KEYS)
    return (protocol, params_of(ImputationParams, p["algorithm"], "impute.algorithm"),
            params_of(PCFParams, p["pcf"], "impute.pcf"),
            params_of(LidarSensor, p["sensor"], "sensor"),
            params_of(TieParams, p["ties"], "ties", ignore=("train_fraction", "dataset")))


def _perception(p: dict) -> PerceptionParams:
    """The perception chain's parameters (the ``perception`` group): the realism of its scan."""
    chain = p["perception_chain"]
    own = {f.name for f in dataclasses.fields(PerceptionParams)}
    return params_of(PerceptionParams, chain, "perception", ignore=tuple(set(chain) - own))


def dataset_inputs(ctx: StageContext) -> tuple[DatasetInputs, list[RobotInputs]]:
    """The protocol's inputs from this stage's input folders (crowdkit's prepare_inputs)."""
    p = ctx.params
    protocol, algorithm, pcf, sensor, tie_params = _parse(dict(p))
    sets = settings(protocol)
    traj = io.read_parquet(ctx.input("traj") / io.TRAJECTORIES)
    S.require_agents(traj, MIN_AGENTS,
                     what="a robot replacing one pedestrian and a crowd to impute")
    hist = StyledLookup(TieHistograms.from_npz(ctx.input("ties") / HISTOGRAMS_NPZ),
                        {"style": protocol.pdf_style})
    train = training_frames(traj[S.FRAME].to_numpy(), train_fraction=p["ties"]["train_fraction"])
    ties = pd.read_parquet(ctx.input("ties") / TIES, columns=["frame", "i", "j", "tie"])
    found = {}
    if any(s != "ground_truth" for s in sets):
        d = ctx.input("perception")
        found["perceived"] = pd.read_parquet(d / FRAMES, columns=["robot_id", S.FRAME])
        found["tracks"] = {s: pd.read_parquet(d / (TRACKS if s == "tracked" else
                                                   perception_stage.TRACKS_NOISE_FREE))
                           for s in sets if s in TRACKED}
        if "oracle" in sets:
            found["truth"] = pd.read_parquet(d / perception_stage.TRUTH, columns=[
                "robot_id", S.FRAME, S.AGENT_ID, "visible"])
    with config_keys("impute"):
        return prepare_inputs(traj, protocol=protocol, algorithm=algorithm, pcf=pcf,
                              sensor=sensor, tie_params=tie_params, histograms=hist,
                              train_frames=train, ties=ties, seed=p["seed"],
                              realism=_perception(dict(p)) if "tracked" in sets
                              else PerceptionParams(), **found)


def run(ctx: StageContext) -> dict[str, float]:
    p = ctx.params
    data, robots = dataset_inputs(ctx)
    sets = settings(data.protocol)
    with progress(total=len(robots), desc=ctx.name, unit="robot") as bar, config_keys("impute"):
        out = evaluate_robots(robots, data, workers=p["workers"], n_examples=N_EXAMPLES,
                              done=bar.update)
    results = pd.DataFrame([r for rows, _ in out for r in rows])
    results.insert(0, "dataset", p["dataset"])
    results.to_parquet(ctx.out_dir / RESULTS, index=False)
    # the robot-frames where the LiDAR misses most pedestrians, for Figure 24
    by = "ground_truth" if "ground_truth" in sets else sets[0]
    chosen = sorted((e for _, ex in out for e in ex), key=lambda e: -e[by].n_occluded)
    _save_examples(ctx, [_titled(e[s].example, s) for e in chosen[:N_EXAMPLES] for s in sets])
    if not results.empty:
        ctx.save_figure(plot_mse_vs_density(_by_setting(results)), "fig23_mse_vs_density.png")
    metrics = {}
    for s in sets:
        part = results[results["perception"] == s] if not results.empty else results
        m = metrics_of(part, n_bootstrap=p["n_bootstrap"], seed=p["seed"])
        metrics.update({f"{s}.{k}": v for k, v in m.items()})
        if s == sets[0]:
            metrics.update(m)
    return {**metrics, "prior_occupancy": data.calibration.prior_occupancy,
            "rho_bar_per_m2": data.calibration.rho_bar_per_m2,
            "min_separation_m": data.calibration.min_separation_m}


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


def metrics_of(results: pd.DataFrame, *, n_bootstrap: int = 2000, seed: int = 0
               ) -> dict[str, float]:
    """Mean MSE per method over the robot-frames (ours: over its hypotheses too) with 95 %
    bootstrap intervals over robots (``_lo``, ``_hi``), and the paired relative improvements
    of ours and PCF over Vanilla-MOT and of ours over PCF with theirs."""
    if results.empty:
        return {"robot_frames": 0.0}
    per = (results.groupby(["robot_id", "frame", "method"])["mse"].mean()
           .unstack("method")[list(METHODS)])
    sums = per.groupby(level="robot_id").sum().to_numpy()
    counts = per.groupby(level="robot_id").size().to_numpy()
    draws = cluster_bootstrap(sums, counts, n_boot=n_bootstrap, seed=seed)
    mean = sums.sum(axis=0) / counts.sum()
    out = {}
    for k, m in enumerate(METHODS):
        lo, hi = percentile_interval(draws[:, k])
        out.update({f"mse_{m}": float(mean[k]), f"mse_{m}_lo": lo, f"mse_{m}_hi": hi})
    col = {m: k for k, m in enumerate(METHODS)}
    for a, b, name in (("ours", "vanilla_mot", "ours_over_vanilla"),
                       ("pcf", "vanilla_mot", "pcf_over_vanilla"),
                       ("ours", "pcf", "ours_over_pcf")):
        def gain(x, a=a, b=b):
            return (x[..., col[b]] - x[..., col[a]]) / x[..., col[b]]
        lo, hi = percentile_interval(gain(draws))
        out.update({f"improvement_{name}": float(gain(mean)),
                    f"improvement_{name}_lo": lo, f"improvement_{name}_hi": hi})
    base = results[results["method"] == "vanilla_mot"]
    out.update({
        "robot_frames": float(len(per)),
        "robots": float(len(counts)),
        "density_mean": float(base["density"].mean()),
        "detected_fraction": float(base["n_detected"].sum() / max((base["n_true"] - 1).sum(), 1)),
        "communities_per_frame": float(base["n_communities"].mean()),
        "unknown_ties_per_frame": float(base["n_unknown_ties"].mean()),
        "imputed_per_frame_ours": float(results.loc[results["method"] == "ours",
                                                    "n_imputed"].mean()),
        "imputed_per_frame_pcf": float(results.loc[results["method"] == "pcf", "n_imputed"].mean()),
        "missing_per_frame": float(base["n_missing"].mean()),
    })
    for m in ("ours", "pcf"):   # share of virtual agents within r_k of a person nobody knows
        part = results[results["method"] == m]
        out[f"hit_rate_{m}"] = float(part["n_hits"].sum() / max(part["n_imputed"].sum(), 1))
    return out


def summarize(cfg: DictConfig, results) -> dict[str, float]:
    out = {}
    for name, res in results.items():
        if name.startswith("impute/"):
            prefix = ("" if len([n for n in results if n.startswith("impute/")]) == 1
                      else name[7:] + ".")
            out.update({prefix + k: v for k, v in res.metrics.items()})
    return out


def headline(cfg: DictConfig, results) -> list[Table]:
    """Per imputed dataset, one row per perception setting (the chosen one first): the MSE of
    ours, PCF and Vanilla-MOT and the paired improvements of ours over both, each with its
    95 % bootstrap interval over robots, and the tracker's MOTA / IDF1 (don't-care counting)."""
    tables = []
    for name, res in results.items():
        m = res.metrics
        if not name.startswith("impute/") or not m.get("robot_frames"):
            continue
        sets = [s for s in dict.fromkeys((str(cfg.impute.perception), *SETTINGS))
                if f"{s}.mse_ours" in m]

        def mse(s, key, m=m):
            return (f"{m[f'{s}.mse_{key}']:.4g} [{m[f'{s}.mse_{key}_lo']:.4g}, "
                    f"{m[f'{s}.mse_{key}_hi']:.4g}]")

        def gain(s, key, m=m):
            lo, hi = m[f"{s}.improvement_{key}_lo"], m[f"{s}.improvement_{key}_hi"]
            return (f"{percent(m[f'{s}.improvement_{key}'])} "
                    f"[{100 * lo:+.1f}, {100 * hi:+.1f}]")

        rows = tuple((s, mse(s, "ours"), mse(s, "pcf"), mse(s, "vanilla_mot"),
                      gain(s, "ours_over_vanilla"), gain(s, "pcf_over_vanilla"),
                      gain(s, "ours_over_pcf")) for s in sets)
        mot = results.get(perception_stage.stage_name(name[len("impute/"):]))
        track = (f"; tracker MOTA {mot.metrics['mota_dontcare']:.3f}, IDF1 "
                 f"{mot.metrics['idf1_dontcare']:.3f} (occluded persons don't care)"
                 if mot is not None and "mota_dontcare" in mot.metrics else "")
        tables.append(Table(
            f"{name}: occupancy-map MSE per robot-frame (D4.3 Table 1), {int(m['robots'])} "
            f"robots, {int(m['robot_frames'])} robot-frames, [95 % bootstrap interval over "
            f"robots]{track}",
            ("setting", "ours", "PCF", "Vanilla-MOT", "ours vs Vanilla-MOT",
             "PCF vs Vanilla-MOT", "ours vs PCF"), rows))
    return tables
