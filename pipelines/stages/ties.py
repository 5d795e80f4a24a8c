"""Stages ``ties/<dataset>`` and ``ties/summary``: social-tie histograms and their entropies.

Per dataset: every directed tie of the recording classified strong/absent (crowdkit.ties,
``ties.parquet``, which the impute stage reads), histograms p(delta|tau=S,H) and p(delta|tau=A,H)
learned on the first ``train_fraction`` of frames (``histograms.npz``), tie counts and normalised
entropies, Figure 18 (polar heat maps) and a Figure 19-like frame (strong ties and communities). The
summary stage draws Figure 22 (entropy bars over datasets) and writes the entropy table.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from crowdkit import io, schema as S
from crowdkit.ties import plot as tie_plot
from crowdkit.ties.histogram import (
    HISTOGRAMS_NPZ as HISTOGRAMS,
    TieHistograms,
    learn_histograms,
    training_frames,
)
from crowdkit.ties.ties import TieParams, compute_ties
from pipelines.config import params_of, selected_datasets, stage_params
from pipelines.dag import Stage, StageContext
from pipelines.stages import ingest

TIES = "ties.parquet"      # every directed tie of the recording, classified (compute_ties)
SUMMARY = "ties_summary.json"
ENTROPIES = "entropies.csv"
MIN_AGENTS = 2  # the fewest agents this stage can work with (named by schema.require_agents)


def stage_name(dataset_name: str) -> str:
    return f"ties/{dataset_name}"


def tie_params(p: dict) -> TieParams:
    """TieParams from the ``ties`` config group (its names are TieParams' fields)."""
    return params_of(TieParams, p, "ties", ignore=("train_fraction", "dataset"))


def build(cfg: DictConfig) -> list[Stage]:
    params = stage_params(cfg, "ties")
    tie_params(params)  # refuse bad values before anything runs
    stages, names = [], []
    for ds in selected_datasets(cfg, "ties"):
        name = stage_name(ds.name)
        names.append(str(ds.name))
        stages.append(Stage(name=name, run=run, params={**params, "dataset": str(ds.name)},
                            inputs={"traj": ingest.stage_name(ds.name)},
                            code=("crowdkit.ties",), tags={"dataset": str(ds.name)}))
    if len(names) > 1:
        stages.append(Stage(name="ties/summary", run=run_summary, params={"datasets": names},
                            inputs={n: stage_name(n) for n in names}, code=("crowdkit.ties",)))
    return stages


def run(ctx: StageContext) -> dict[str, float]:
    traj = io.read_parquet(ctx.input("traj") / io.TRAJECTORIES)
    S.require_agents(traj, MIN_AGENTS, what="a social tie (a pair of agents)")
    p = ctx.params
    ties = compute_ties(traj, params=tie_params(p))
    ties.to_parquet(ctx.out_dir / TIES, index=False, compression="zstd")
    train = training_frames(traj[S.FRAME].to_numpy(), train_fraction=p["train_fraction"])
    hist = learn_histograms(ties, train_frames=train)
    hist.to_npz(ctx.out_dir / HISTOGRAMS, meta={"dataset": p["dataset"],
                                                "train_frames": [int(train[0]), int(train[-1])]})
    metrics = {
        "train_frames": float(train.size),
        "n_strong": float(hist.n_strong),
        "n_absent": float(hist.n_absent),
        "strong_fraction": hist.n_strong / max(hist.n_strong + hist.n_absent, 1),
        "entropy_strong": hist.entropy("strong"),
        "entropy_absent": hist.entropy("absent"),
    }
    ctx.save_json({"dataset": p["dataset"], **metrics}, SUMMARY)
    ctx.save_figure(tie_plot.plot_tie_histograms(histograms={p["dataset"]: hist}),
                    "fig18_tie_histograms.png")
    frame = _busiest_strong_frame(ties)
    if frame is not None:
        ctx.save_figure(tie_plot.plot_tie_frame(traj=traj, ties=ties, frame=frame),
                        "fig19_communities.png")
    return metrics


def _busiest_strong_frame(ties: pd.DataFrame) -> int | None:
    strong = ties[ties["tie"] == "strong"]
    if strong.empty:
        return None
    return int(strong.groupby("frame").size().idxmax())


def run_summary(ctx: StageContext) -> dict[str, float]:
    hists = {n: TieHistograms.from_npz(ctx.input(n) / HISTOGRAMS) for n in ctx.params["datasets"]}
    table = pd.DataFrame([{"dataset": n, "entropy_strong": h.entropy("strong"),
                           "entropy_absent": h.entropy("absent"), "n_strong": h.n_strong,
                           "n_absent": h.n_absent} for n, h in hists.items()])
    table.to_csv(ctx.out_dir / ENTROPIES, index=False, float_format="%.6g")
    bars = table.set_index("dataset").rename(
        columns={"entropy_strong": "strong", "entropy_absent": "absent"})
    ctx.save_figure(tie_plot.plot_entropy_bars(entropies=bars), "fig22_tie_entropies.png")
    ctx.save_figure(tie_plot.plot_tie_histograms(histograms=hists), "fig18_tie_histograms.png")
    hermes = table["dataset"].str.startswith("hermes")
    out = {
        "strong_more_structured_fraction": float(
            np.mean(table["entropy_strong"] < table["entropy_absent"])),
    }
    if hermes.any() and (~hermes).any():
        out["entropy_strong_hermes_mean"] = float(table.loc[hermes, "entropy_strong"].mean())
        out["entropy_strong_eth_ucy_mean"] = float(table.loc[~hermes, "entropy_strong"].mean())
    return out


def summarize(cfg: DictConfig, results) -> dict[str, float]:
    res = results.get("ties/summary")
    return dict(res.metrics) if res is not None else {}
