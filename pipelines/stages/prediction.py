"""Stages ``windows/<benchmark>``, ``train/<benchmark>``, ``evaluate/<benchmark>``: Social-Ways.

windows: the observation/prediction windows (8 + 12 steps at 0.4 s) of one ETH/UCY benchmark,
built from the Social-GAN files (leave-one-out by default, the reference code's within-scene
temporal split as ``prediction.split=temporal``), saved as ``benchmark.npz``.
train: Social-Ways (crowdkit.prediction.socialways) trained with its seed and the
``prediction.recipe`` (SocialWaysConfig fields and window augmentation, then
``model_overrides``), on ``torch_threads`` threads; per-epoch losses and validation ADE/FDE go
to MLflow; checkpoints live in the stage's work folder, so a killed training resumes; the model
kept is the best on validation (``best.pt``, a state_dict file).
evaluate: best-of-K and mean-of-K ADE/FDE (m) and the KDE-NLL (crowdkit.metrics.kde_nll) of
Social-Ways and of the baselines (constant velocity; CV-K20 = K samples with heading noise,
``cv_k``; the anchors_k<K> residual set fitted on the training split; linear fit), per scene and
averaged,
under each evaluation protocol of ``prediction.protocols`` (conf/protocol/: which windows count,
best of K per agent or per window, the constant-velocity lag), all on the same checkpoint and
the same samples (``results.csv`` with a protocol column, the records in ``protocols.json``),
and a Figure 8-like plot. ``prediction.pretrained`` evaluates a shipped state_dict instead of
training (stage ``pretrained/<benchmark>``).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig, OmegaConf

from crowdkit.errors import ConfigError
from crowdkit.metrics import ade_fde, kde_nll
from crowdkit.prediction import (
    BENCHMARKS,
    Benchmark,
    WindowSpec,
    build_benchmark,
    build_temporal_benchmark,
    constant_velocity,
    constant_velocity_samples,
    fit_anchors,
    linear_fit,
)
from crowdkit.prediction.plot import plot_predictions
from pipelines.config import config_keys, plain, stage_params
from pipelines.dag import Stage, StageContext

BENCHMARK = "benchmark.npz"
BEST = "best.pt"
HISTORY = "history.json"
RESULTS = "results.csv"
PROTOCOLS = "protocols.json"


def benchmark_id(p: dict) -> str:
    return p["benchmark"] if p["split"] == "leave_one_out" else f"{p['benchmark']}-temporal"


def dataset_names(cfg: DictConfig) -> list[str]:
    return [f"eth_ucy:{benchmark_id(stage_params(cfg, 'prediction'))}"]


def build(cfg: DictConfig) -> list[Stage]:
    p = stage_params(cfg, "prediction")
    if p["split"] not in ("leave_one_out", "temporal"):
        raise ConfigError(f"expected leave_one_out or temporal, got {p['split']!r}",
                          key="prediction.split")
    if p["split"] == "leave_one_out" and p["benchmark"] not in BENCHMARKS:
        raise ConfigError(f"unknown benchmark {p['benchmark']!r}; known: {sorted(BENCHMARKS)}",
                          key="prediction.benchmark")
    bid = benchmark_id(p)
    data = Path(cfg.paths.data_dir) / "eth_ucy_sgan"
    files = tuple(sorted(data.rglob("*.txt")))
    win = {k: p[k] for k in ("benchmark", "split", "obs_s", "pred_s", "step_s", "time",
                             "min_agents")}
    tags = {"dataset": f"eth_ucy:{bid}", "benchmark": bid}
    if p["recipe"] not in p["recipes"]:
        raise ConfigError(f"unknown recipe {p['recipe']!r}; known: {sorted(p['recipes'])}",
                          key="prediction.recipe")
    train_params = {"model": p["model"], "recipe": p["recipes"][p["recipe"]],
                    "model_overrides": p["model_overrides"], "epochs": p["epochs"],
                    "iterations": p["iterations"], "device": p["device"],
                    "torch_threads": int(p["torch_threads"]), "seed": int(cfg.seed)}
    with config_keys("prediction.model_overrides"):
        model_config(train_params)  # refuses unknown fields and bad values before any stage runs
    from crowdkit.prediction.train import resolve_device

    if p["device"] != "cuda":  # a bad name fails here; CUDA's presence when the stage runs
        with config_keys("prediction", {"device": "device"}):
            resolve_device(p["device"])
    protocols = {}
    for name in p["protocols"]:
        record = plain(OmegaConf.select(cfg, f"protocols.{name}"))
        if record is None:
            raise ConfigError(f"unknown protocol {name!r}; known: {sorted(cfg.protocols)}",
                              key="prediction.protocols")
        for key, ours in (("obs_s", p["obs_s"]), ("pred_s", p["pred_s"]), ("dt_s", p["step_s"])):
            if abs(record[key] - ours) > 1e-9:
                raise ConfigError(f"protocol {name} has {key}={record[key]}, the windows {ours}",
                                  key=f"protocols.{name}.{key}")
        protocols[name] = record
    eval_params = {"protocols": protocols, "cv_sigma_deg": p["cv_sigma_deg"],
                   "anchor_bins": int(p["anchor_bins"]), "torch_threads": int(p["torch_threads"]),
                   "plot_samples": p["plot_samples"], "seed": int(cfg.seed)}
    if p["pretrained"]:
        weights = Path(str(p["pretrained"]).format(benchmark=bid))
        if not weights.is_file():
            raise ConfigError(f"no file {weights}", key="prediction.pretrained")
        model_stage = Stage(f"pretrained/{bid}", run_pretrained, files=(weights,), tags=tags)
    else:
        model_stage = Stage(f"train/{bid}", run_train, params=train_params,
                            inputs={"windows": f"windows/{bid}"}, code=("crowdkit.prediction",),
                            tags=tags)
    return [
        Stage(f"windows/{bid}", run_windows, params=win,
              files=files, code=("crowdkit.prediction.windows", "crowdkit.io"), tags=tags),
        model_stage,
        Stage(f"evaluate/{bid}", run_evaluate, params=eval_params,
              inputs={"windows": f"windows/{bid}", "model": model_stage.name},
              code=("crowdkit.prediction", "crowdkit.metrics"), tags=tags),
    ]


def _spec(p: dict) -> WindowSpec:
    return WindowSpec(obs_s=p["obs_s"], pred_s=p["pred_s"], step_s=p["step_s"],
                      min_agents=p["min_agents"])


def run_windows(ctx: StageContext) -> dict[str, float]:
    p = ctx.params
    data = Path(os.path.commonpath([str(f) for f in ctx.files]))  # the eth_ucy_sgan folder
    if p["split"] == "leave_one_out":
        bench = build_benchmark(p["benchmark"], data_dir=data, spec=_spec(p), time=p["time"])
    else:
        bench = build_temporal_benchmark(p["benchmark"], data_dir=data, spec=_spec(p))
    bench.to_npz(ctx.out_dir / BENCHMARK)
    return {f"{part}_agents": float(len(getattr(bench, part))) for part in ("train", "val", "test")}


def model_config(p: dict):
    """SocialWaysConfig of ``model`` (d43 | reference), then the recipe's fields, then overrides."""
    from crowdkit.prediction.socialways import SocialWaysConfig

    if p["model"] not in ("d43", "reference"):
        raise ConfigError(f"expected d43 or reference, got {p['model']!r}", key="prediction.model")
    cfg = SocialWaysConfig() if p["model"] == "d43" else SocialWaysConfig.reference()
    for key, changes in (("recipes", (p.get("recipe") or {}).get("model")), ("model_overrides", p["model_overrides"])):
        try:
            cfg = cfg.with_(**(changes or {}))
        except TypeError as exc:  # an unknown field name
            raise ConfigError(f"{exc}; fields: {sorted(cfg.to_dict())}", key=f"prediction.{key}") from None
    return cfg


def run_train(ctx: StageContext) -> dict[str, float]:
    import torch

    from crowdkit.prediction.train import train

    p = ctx.params
    torch.set_num_threads(p["torch_threads"])
    bench = Benchmark.from_npz(ctx.input("windows") / BENCHMARK)
    cfg = model_config(p)

    def on_epoch(epoch: int, metrics: dict) -> None:
        for name, value in metrics.items():
            ctx.log_step(name, float(value), int(epoch))

    with config_keys("prediction", {"device": "device"}):
        result = train(cfg, bench, epochs=p["epochs"], iterations=p["iterations"],
                       seed=p["seed"], checkpoint_dir=ctx.work_dir, device=p["device"],
                       on_epoch=on_epoch, progress=True,
                       augment_windows=bool(p["recipe"].get("augment", False)))
    torch.save({"config": cfg.to_dict(), "model": result.model.state_dict(),
                "epoch": result.best_epoch}, ctx.out_dir / BEST)
    ctx.save_json(result.history, HISTORY)
    last = result.history[-1] if result.history else {}
    return {"iterations": float(result.iterations), "epochs": float(len(result.history)),
            "best_epoch": float(result.best_epoch), "best_val_ade": float(result.best_val_ade),
            **{f"last_{k}": float(v) for k, v in last.items() if k.startswith(("loss", "val"))}}


def run_pretrained(ctx: StageContext) -> dict[str, float]:
    """A shipped state_dict file as this benchmark's model (checked by loading it)."""
    import shutil

    from crowdkit.prediction.train import load_model

    load_model(ctx.files[0])
    shutil.copyfile(ctx.files[0], ctx.out_dir / BEST)
    return {}


def _rows(protocol: str, method: str, reduce: str, err) -> list[dict]:
    base = {"protocol": protocol, "method": method, "reduce": reduce}
    rows = [{**base, "scene": "all", "ade": err.ade, "fde": err.fde, "agents": len(err.ade_per_agent)}]
    rows += [{**base, "scene": s, "ade": a, "fde": f, "agents": None}
             for s, (a, f) in sorted(err.per_scene.items())]
    return rows


def evaluate_protocol(name: str, record: dict, test, samples: np.ndarray, *, sigma_deg: float,
                      seed: int, anchors=None) -> list[dict]:
    """ADE/FDE rows (and KDE-NLL rows for sampled methods) of every method under one protocol
    record (conf/protocol/); ``anchors``: a fitted ResidualAnchors (the anchors_k<K> method)."""
    _, inverse, size = np.unique(test.group, return_inverse=True, return_counts=True)
    keep = size[inverse] >= record["min_agents"]
    sub = test.subset(keep)
    k, n_pred = record["k"], sub.fut.shape[1]
    best = "best_of_k" if record["min_over"] == "agent" else "best_of_k_window"
    predictions = {
        "socialways": samples[:k, keep],
        "cv": constant_velocity(sub.obs, n_pred=n_pred, lag=record["cv_lag"]),
        "cv_k": constant_velocity_samples(sub.obs, n_pred=n_pred, k=k, sigma_deg=sigma_deg,
                                          seed=seed),
        "linear": linear_fit(sub.obs, n_pred=n_pred),
    }
    if anchors is not None and anchors.anchors.shape[1] == k:
        predictions[f"anchors_k{k}"] = anchors.predict(sub.obs)
    rows = []
    for method, pred in predictions.items():
        for reduce in (best, "mean_of_k") if np.ndim(pred) == 4 else ("best_of_k",):
            err = ade_fde(pred, sub.fut, reduce=reduce, scene=sub.scene, group=sub.group)
            rows += _rows(name, method, reduce, err)
        if np.ndim(pred) == 4 and pred.shape[0] >= 2:
            nll = kde_nll(pred, sub.fut, scene=sub.scene)
            base = {"protocol": name, "method": method, "reduce": "kde_nll", "fde": np.nan}
            rows.append({**base, "scene": "all", "ade": np.nan, "nll": nll.value, "agents": len(sub)})
            rows += [{**base, "scene": sc, "ade": np.nan, "nll": v, "agents": None}
                     for sc, v in sorted(nll.per_scene.items())]
    return rows


def run_evaluate(ctx: StageContext) -> dict[str, float]:
    from crowdkit.prediction.train import load_model, predict

    import torch

    p = ctx.params
    torch.set_num_threads(p["torch_threads"])
    bench = Benchmark.from_npz(ctx.input("windows") / BENCHMARK)
    test = bench.test
    model = load_model(ctx.input("model") / BEST)
    k = max(r["k"] for r in p["protocols"].values())
    samples = predict(model, test, k=k, seed=p["seed"])
    anchors = {kk: fit_anchors(bench.train.obs, bench.train.fut, k=kk, n_bins=p["anchor_bins"], seed=p["seed"])
               for kk in sorted({r["k"] for r in p["protocols"].values()})}
    rows = []
    for name, record in p["protocols"].items():
        rows += evaluate_protocol(name, record, test, samples, sigma_deg=p["cv_sigma_deg"],
                                  seed=p["seed"], anchors=anchors[record["k"]])
    table = pd.DataFrame(rows)
    table.to_csv(ctx.out_dir / RESULTS, index=False, float_format="%.6g")
    ctx.save_json(p["protocols"], PROTOCOLS)
    _plot_example(ctx, model, test, constant_velocity(test.obs, n_pred=test.fut.shape[1]), p)
    overall = table[table["scene"] == "all"]
    out = {f"{r.protocol}.{r.method}.{r.reduce}.{m}": float(getattr(r, m))
           for r in overall.itertuples() if r.reduce != "kde_nll" for m in ("ade", "fde")}
    out |= {f"{r.protocol}.{r.method}.kde_nll": float(r.nll) for r in overall.itertuples() if r.reduce == "kde_nll"}
    return out | {"test_agents": float(len(test))}


def _plot_example(ctx: StageContext, model, test, cv: np.ndarray, p: dict) -> None:
    """Figure 8-like: among walking test agents, the one whose path turns most; 128 samples."""
    from crowdkit.prediction.train import predict

    d_obs = test.obs[:, -1] - test.obs[:, 0]
    d_fut = test.fut[:, -1] - test.fut[:, 0]
    turn = np.abs(np.angle(np.exp(1j * (np.arctan2(d_fut[:, 1], d_fut[:, 0])
                                        - np.arctan2(d_obs[:, 1], d_obs[:, 0])))))
    walking = (np.hypot(*d_obs.T) > 1.0) & (np.hypot(*d_fut.T) > 2.0)
    i = int(np.argmax(np.where(walking, turn, -1.0)))
    window = test.subset(test.group == test.group[i])
    j = int(np.flatnonzero(window.agent_id == test.agent_id[i])[0])
    many = predict(model, window, k=p["plot_samples"], seed=p["seed"])[:, j]
    ctx.save_figure(plot_predictions(obs=test.obs[i:i + 1], truth=test.fut[i:i + 1],
                                     samples=many[:, None], cv=cv[i:i + 1],
                                     title=f"{test.scene[i]}, agent {test.agent_id[i]}"),
                    "fig08_predictions.png")


def summarize(cfg: DictConfig, results) -> dict[str, float]:
    out = {}
    for name, res in results.items():
        if name.startswith("evaluate/"):
            out.update(res.metrics)
    return out


def read_history(stage_dir: Path) -> list[dict]:
    return json.loads((stage_dir / HISTORY).read_text())
