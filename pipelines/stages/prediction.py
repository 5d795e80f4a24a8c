"""Stages ``windows/<benchmark>``, ``train/<benchmark>``, ``evaluate/<benchmark>``: Social-Ways.

windows: the observation/prediction windows (8 + 12 steps at 0.4 s) of one ETH/UCY benchmark,
built from the Social-GAN files (leave-one-out by default, the reference code's within-scene
temporal split as ``prediction.split=temporal``), saved as ``benchmark.npz``.
train: Social-Ways (crowdkit.prediction.train) with its seed and the ``prediction.recipe``
(SocialWaysConfig fields and window augmentation, then ``model_overrides``) on ``torch_threads``
threads; per-epoch losses and validation metrics go to MLflow; checkpoints live in the stage's
work folder (a killed training resumes); the model kept is the best epoch on validation
(``best.pt``, with the facts of its training). ``prediction.pretrained`` takes a shipped file
instead (stage ``pretrained/<benchmark>``).
evaluate: crowdkit.prediction.evaluation on the test windows, every method under every protocol
of ``prediction.protocols`` (conf/protocol/) on the same samples: ``results.csv`` (best-of-K per
agent and per window, mean-of-K, KDE-NLL from ``nll_samples`` samples), the protocol records in
``protocols.json`` and a Figure 8-like plot.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from crowdkit.errors import ConfigError
from crowdkit.prediction import (
    BENCHMARKS,
    Benchmark,
    WindowSpec,
    build_benchmark,
    build_temporal_benchmark,
    constant_velocity,
    fit_anchors,
)
from crowdkit.prediction.evaluation import Method, baseline_methods, evaluate_benchmark
from crowdkit.prediction.plot import plot_predictions, turning_agent
from crowdkit.prediction.windows import ETH_OBSMAT, TIMES
from pipelines.config import config_keys, plain, stage_params
from pipelines.dag import Stage, StageContext
from pipelines.headline import Table

BENCHMARK = "benchmark.npz"
BEST = "best.pt"
HISTORY = "history.json"
RESULTS = "results.csv"
PROTOCOLS = "protocols.json"


def benchmark_id(p: dict) -> str:
    """The stages' and figures' name of the benchmark: eth (the default time base, matched),
    eth-published or eth-physical (the other time bases), eth-temporal (the within-scene split)."""
    if p["split"] != "leave_one_out":
        return f"{p['benchmark']}-temporal"
    return p["benchmark"] if p["time"] == "matched" else f"{p['benchmark']}-{p['time']}"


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
    if p["time"] not in TIMES or (p["time"] == "physical" and p["split"] != "leave_one_out"):
        raise ConfigError(f"expected one of {TIMES} (physical: leave_one_out split only; the "
                          f"temporal split trains and tests on one file), got {p['time']!r}",
                          key="prediction.time")
    bid = benchmark_id(p)
    data = Path(cfg.paths.data_dir) / "eth_ucy_sgan"
    files = tuple(sorted(data.rglob("*.txt")))
    if p["split"] == "leave_one_out" and p["time"] != "published":  # seq_eth's own annotation
        obsmat = Path(cfg.paths.data_dir) / ETH_OBSMAT
        if not obsmat.is_file():
            raise ConfigError(f"no file {obsmat} for time={p['time']}", key="paths.data_dir")
        files += (obsmat,)
    win = {k: p[k] for k in ("benchmark", "split", "obs_s", "pred_s", "step_s", "time",
                             "min_agents")}
    tags = {"dataset": f"eth_ucy:{bid}", "benchmark": bid}
    if p["recipe"] not in p["recipes"]:
        raise ConfigError(f"unknown recipe {p['recipe']!r}; known: {sorted(p['recipes'])}",
                          key="prediction.recipe")
    recipe = dict(p["recipes"][p["recipe"]])
    # the fields chosen per benchmark (conf/prediction by_benchmark), merged into the recipe
    per_benchmark = (recipe.pop("by_benchmark", None) or {}).get(p["benchmark"]) or {}
    recipe["model"] = {**(recipe.get("model") or {}), **per_benchmark}
    train_params = {"model": p["model"], "recipe": recipe, "recipe_name": p["recipe"],
                    "model_overrides": p["model_overrides"], "epochs": p["epochs"],
                    "iterations": p["iterations"], "device": p["device"],
                    "torch_threads": int(p["torch_threads"]), "seed": int(cfg.seed),
                    "time": p["time"]}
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
    if int(p["nll_samples"]) < 2:
        raise ConfigError(f"{p['nll_samples']} must be >= 2", key="prediction.nll_samples")
    if p["nll_agents"] is not None and int(p["nll_agents"]) < 1:
        raise ConfigError(f"{p['nll_agents']} must be >= 1 or null", key="prediction.nll_agents")
    eval_params = {"protocols": protocols, "cv_sigma_deg": p["cv_sigma_deg"],
                   "anchor_bins": int(p["anchor_bins"]), "torch_threads": int(p["torch_threads"]),
                   "nll_samples": int(p["nll_samples"]), "nll_agents": p["nll_agents"],
                   "device": p["device"], "plot_samples": p["plot_samples"], "seed": int(cfg.seed)}
    if p["pretrained"]:
        # a benchmark's weights serve it at either time base
        weights = Path(str(p["pretrained"]).format(
            benchmark=p["benchmark"] if p["split"] == "leave_one_out" else bid))
        if not weights.is_file():
            raise ConfigError(f"no file {weights}", key="prediction.pretrained")
        model_stage = Stage(f"pretrained/{bid}", run_pretrained,
                            params={"model_overrides": p["model_overrides"]},
                            files=(weights,), tags=tags)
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
    sgan = [str(f) for f in ctx.files if f.name != ETH_OBSMAT.name]
    data = Path(os.path.commonpath(sgan))  # the eth_ucy_sgan folder
    if p["split"] == "leave_one_out":
        obsmat = next((f for f in ctx.files if f.name == ETH_OBSMAT.name), None)
        bench = build_benchmark(p["benchmark"], data_dir=data, spec=_spec(p), time=p["time"],
                                eth_obsmat=obsmat)
    else:
        bench = build_temporal_benchmark(p["benchmark"], data_dir=data, spec=_spec(p))
    bench.to_npz(ctx.out_dir / BENCHMARK)
    return {f"{part}_agents": float(len(getattr(bench, part))) for part in ("train", "val", "test")}


def model_config(p: dict, base=None):
    """SocialWaysConfig of ``model`` (d43 | reference) or ``base``, then the recipe's fields, then
    ``model_overrides``."""
    from crowdkit.prediction.socialways import SocialWaysConfig

    if base is not None:
        cfg = base
    elif p["model"] in ("d43", "reference"):
        cfg = SocialWaysConfig() if p["model"] == "d43" else SocialWaysConfig.reference()
    else:
        raise ConfigError(f"expected d43 or reference, got {p['model']!r}", key="prediction.model")
    for key, changes in (("recipes", (p.get("recipe") or {}).get("model")),
                         ("model_overrides", p["model_overrides"])):
        try:
            cfg = cfg.with_(**(changes or {}))
        except TypeError as exc:  # an unknown field name
            raise ConfigError(f"{exc}; fields: {sorted(cfg.to_dict())}",
                              key=f"prediction.{key}") from None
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
    best = next((h for h in result.history if h["epoch"] == result.best_epoch), {})
    training = {"seed": p["seed"], "recipe_name": p["recipe_name"], "time": p["time"],
                "augment": bool(p["recipe"].get("augment", False)),
                "epochs": len(result.history), "iterations": result.iterations,
                "best_epoch": result.best_epoch,
                "val_ade": best.get("val_ade"), "val_fde": best.get("val_fde"),
                "train_seconds": float(sum(h.get("seconds", 0.0) for h in result.history))}
    torch.save({"config": cfg.to_dict(), "model": result.model.state_dict(),
                "epoch": result.best_epoch, "training": training}, ctx.out_dir / BEST)
    ctx.save_json(result.history, HISTORY)
    last = result.history[-1] if result.history else {}
    return {"iterations": float(result.iterations), "epochs": float(len(result.history)),
            "best_epoch": float(result.best_epoch), "best_val_ade": float(result.best_val_ade),
            **{f"last_{k}": float(v) for k, v in last.items() if k.startswith(("loss", "val"))}}


def run_pretrained(ctx: StageContext) -> dict[str, float]:
    """A shipped state_dict file as this benchmark's model, its config changed by
    ``model_overrides`` (sampling fields such as ``anchor_mix``; checked by loading it)."""
    import torch

    from crowdkit.prediction.socialways import SocialWaysConfig
    from crowdkit.prediction.train import load_model

    st = torch.load(ctx.files[0], map_location="cpu", weights_only=True)
    with config_keys("prediction.model_overrides"):  # invalid values (anchor_mix=2)
        cfg = model_config(ctx.params, base=SocialWaysConfig.from_dict(st["config"]))
    torch.save({**st, "config": cfg.to_dict()}, ctx.out_dir / BEST)
    try:
        load_model(ctx.out_dir / BEST)
    except RuntimeError as exc:  # an override that changes the architecture
        raise ConfigError(f"{ctx.files[0]} does not load with these overrides: {exc}",
                          key="prediction.model_overrides") from None
    return {}


def run_evaluate(ctx: StageContext) -> dict[str, float]:
    import torch

    from crowdkit.prediction.train import load_model, predict

    p = ctx.params
    torch.set_num_threads(p["torch_threads"])
    bench = Benchmark.from_npz(ctx.input("windows") / BENCHMARK)
    with config_keys("prediction", {"device": "device"}):
        model = load_model(ctx.input("model") / BEST, device=p["device"])
    anchors = {k: fit_anchors(bench.train.obs, bench.train.fut, k=k, n_bins=p["anchor_bins"],
                              seed=p["seed"])
               for k in sorted({int(r["k"]) for r in p["protocols"].values()})}
    socialways = Method("socialways", lambda ws, k, seed: predict(model, ws, k=k, seed=seed))
    table = evaluate_benchmark(
        bench.test, p["protocols"],
        lambda record: [socialways, *baseline_methods(record, sigma_deg=p["cv_sigma_deg"],
                                                      anchors=anchors[int(record["k"])])],
        nll_samples=p["nll_samples"], nll_agents=p["nll_agents"], seed=p["seed"])
    table.to_csv(ctx.out_dir / RESULTS, index=False, float_format="%.6g")
    ctx.save_json(p["protocols"], PROTOCOLS)
    _plot_example(ctx, model, bench.test, constant_velocity(bench.test.obs,
                                                            n_pred=bench.test.fut.shape[1]), p)
    overall = table[table["scene"] == "all"]
    out = {f"{r.protocol}.{r.method}.{r.reduce}.{m}": float(getattr(r, m))
           for r in overall.itertuples() if r.reduce != "kde_nll" for m in ("ade", "fde")}
    out |= {f"{r.protocol}.{r.method}.kde_nll": float(r.nll) for r in overall.itertuples()
            if r.reduce == "kde_nll" and np.isfinite(r.nll)}
    return out | {"test_agents": float(len(bench.test))}


def _plot_example(ctx: StageContext, model, test, cv: np.ndarray, p: dict) -> None:
    """Figure 8-like: the test agent whose walk turns most (``turning_agent``), 128 samples."""
    from crowdkit.prediction.train import predict

    i = turning_agent(test)
    window = test.subset(test.group == test.group[i])
    j = int(np.flatnonzero(window.agent_id == test.agent_id[i])[0])
    many = predict(model, window, k=p["plot_samples"], seed=p["seed"])[:, j]
    ctx.save_figure(plot_predictions(obs=test.obs[i:i + 1], truth=test.fut[i:i + 1],
                                     samples=many[:, None], cv=cv[i:i + 1],
                                     title=f"{test.scene[i]}, agent {test.agent_id[i]}"),
                    "fig08_predictions.png")


def headline(cfg: DictConfig, results) -> list[Table]:
    """Per evaluated benchmark: every method's best-of-K per agent and per window, mean-of-K and
    KDE-NLL (crowdkit.prediction.evaluation); the five-benchmark tables: docs/prediction.md."""
    import pandas as pd

    from crowdkit.prediction.evaluation import benchmark_table, format_cells

    tables = []
    for name, res in results.items():
        if not name.startswith("evaluate/") or not (res.out_dir / RESULTS).is_file():
            continue
        bench = name[len("evaluate/"):]
        t = {bench: pd.read_csv(res.out_dir / RESULTS)}
        columns = [(f"{reduce} ({protocol})",
                    format_cells(benchmark_table(t, protocol=protocol, reduce=reduce))[bench])
                   for protocol in sorted(set(t[bench]["protocol"]))
                   for reduce in ("best_of_k", "best_of_k_window", "mean_of_k", "kde_nll")]
        methods = list(columns[0][1].index)
        tables.append(Table(f"{name}: ADE/FDE (m) and KDE-NLL on the test windows",
                            ("method", *(c for c, _ in columns)),
                            tuple((m, *(col[m] for _, col in columns)) for m in methods)))
    return tables


def summarize(cfg: DictConfig, results) -> dict[str, float]:
    out = {}
    for name, res in results.items():
        if name.startswith("evaluate/"):
            out.update(res.metrics)
    return out


def read_history(stage_dir: Path) -> list[dict]:
    return json.loads((stage_dir / HISTORY).read_text())
