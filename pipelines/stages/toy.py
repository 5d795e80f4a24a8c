"""Stages ``toy/<variant>-seed<k>`` and ``toy/summary``: the multi-modal toy
benchmark (D4.3 2.1.4.4).

Per (variant, seed): the GAN variant (crowdkit.prediction.toy) trained for ``iterations``
generator updates on the Figure 9 toy set; every ``eval_every`` iterations |S_g| = ``n_fake``
samples per condition are scored against |S_r| = ``n_real`` real ones (1-NN accuracy and EMD
per condition and averaged), each logged to MLflow with ``ctx.log_step`` as ``curve.nn_acc``,
``curve.nn_acc_real``, ``curve.nn_acc_fake`` and ``curve.emd_<ground metric>`` (e.g.
``curve.emd_mean_euclidean_m``); the stage's final metrics drop the ``curve.`` prefix.
Outputs: ``curves.csv`` (one row per evaluation, per-condition columns too), ``samples.npz``
(the samples of the Figure 12 iterations) and ``final.json``.

Summary: Figure 9 (the toy set), Figure 12 (samples of each variant at ``snapshots``
iterations, first seed), Figure 13 (1-NN and EMD curves: mean and spread over seeds) and
``final_table.csv`` (variant -> mean and sd over seeds of the last 1-NN and EMD).

``+debug=smoke`` shrinks it to a few iterations and one seed (conf/debug/smoke.yaml).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from omegaconf import DictConfig, OmegaConf

from crowdkit.errors import ConfigError
from crowdkit.prediction import toy as T
from crowdkit.prediction.plot import plot_toy, plot_toy_curves, plot_toy_samples
from pipelines.config import config_keys, stage_params
from pipelines.dag import Stage, StageContext

CURVES = "curves.csv"
SAMPLES = "samples.npz"
FINAL = "final.json"
TABLE = "final_table.csv"
SUMMARY = "toy/summary"
REAL_SETS = ("train", "heldout")
_STAGE_KEYS = ("iterations", "eval_every", "n_real", "n_fake", "metric", "eval_seed", "real_set",
               "snapshots", "scale", "base", "device", "torch_threads", "model", "data")


def stage_name(variant: str, seed: int) -> str:
    return f"toy/{variant}-seed{seed}"


def toy_config(cfg: DictConfig) -> dict:
    """The ``toy`` config as plain values."""
    if OmegaConf.select(cfg, "toy") is None:
        raise ConfigError("missing; add `- toy: default` to the defaults or +toy=default",
                          key="toy")
    return stage_params(cfg, "toy")


def _check(p: dict) -> None:
    for v in p["variants"]:
        with config_keys("toy", {"name": "variants", "base": "base"}):
            with config_keys("toy.model"):  # an overridden field: toy.model.<field>
                T.variant_config(v, base=p["base"], **(p.get("model") or {}))
    if p["real_set"] not in REAL_SETS:
        raise ConfigError(f"{p['real_set']!r} is not one of {REAL_SETS}", key="toy.real_set")
    if not p["variants"] or not p["seeds"]:
        raise ConfigError("need at least one variant and one seed", key="toy.variants")
    if len(set(p["variants"])) != len(p["variants"]) or len(set(p["seeds"])) != len(p["seeds"]):
        raise ConfigError("variants and seeds must not repeat", key="toy.variants")
    T.eval_iterations(int(p["iterations"]), int(p["eval_every"]))
    with config_keys("toy.data"):
        T.toy_params_from_dict(p["data"])
    from crowdkit.prediction.train import resolve_device

    if p["device"] != "cuda":  # a bad name fails here; CUDA's presence when the stage runs
        with config_keys("toy", {"device": "device"}):
            resolve_device(p["device"])


def build(cfg: DictConfig) -> list[Stage]:
    p = toy_config(cfg)
    _check(p)
    shared = {k: p[k] for k in _STAGE_KEYS}
    stages, names = [], []
    for variant in p["variants"]:
        for seed in p["seeds"]:
            name = stage_name(variant, int(seed))
            names.append(name)
            stages.append(Stage(name=name, run=run, params={**shared, "variant": variant,
                                                            "seed": int(seed)},
                                code=("crowdkit.prediction", "crowdkit.metrics"),
                                tags={"variant": variant, "seed": str(seed)}))
    stages.append(Stage(
        name=SUMMARY, run=run_summary,
        params={"variants": list(p["variants"]), "seeds": [int(s) for s in p["seeds"]],
                "data": p["data"], "spread": p["spread"], "stages": names},
        inputs={n: n for n in names}, code=("crowdkit.prediction",)))
    return stages


def _real_set(toy: T.ToySet, p) -> tuple[np.ndarray, np.ndarray]:
    if p["real_set"] == "train":
        return toy.real_set(n_per_condition=int(p["n_real"]))
    fresh = T.generate_toy(params=T.toy_params_from_dict({**p["data"],
                                                          "seed": int(p["data"]["seed"]) + 1}))
    return fresh.real_set(n_per_condition=int(p["n_real"]))


def run(ctx: StageContext) -> dict[str, float]:
    import torch

    p = ctx.params
    toy = T.generate_toy(params=T.toy_params_from_dict(p["data"]))
    model_cfg = T.variant_config(p["variant"], base=p["base"], n_obs=toy.params.n_obs,
                                 n_pred=toy.params.n_pred, dt_s=toy.params.dt_s,
                                 **(p["model"] or {}))
    emd_key = None

    def log(ev: T.ToyEval) -> None:
        nonlocal emd_key
        emd_key = f"emd_{ev.metric}"
        for name, value in (("nn_acc", ev.nn_acc), ("nn_acc_real", ev.nn_acc_real),
                            ("nn_acc_fake", ev.nn_acc_fake), (emd_key, ev.emd)):
            ctx.log_step(f"curve.{name}", value, ev.iteration)

    threads = torch.get_num_threads()
    torch.set_num_threads(int(p["torch_threads"]))  # small models: more threads only add overhead
    try:
        with config_keys("toy", {"device": "device"}):
            res = T.train_toy(model_cfg, toy, iterations=int(p["iterations"]),
                              eval_every=int(p["eval_every"]),
                              seed=int(p["seed"]), real=_real_set(toy, p), n_fake=int(p["n_fake"]),
                              eval_seed=int(p["eval_seed"]), metric=p["metric"],
                              scale=float(p["scale"]), device=p["device"], on_eval=log)
    finally:
        torch.set_num_threads(threads)

    curves = pd.DataFrame([ev.row() for ev in res.evals])
    losses = pd.DataFrame(res.losses)
    if not losses.empty:
        curves = curves.merge(losses, on="iteration", how="left")
    curves.insert(0, "seed", int(p["seed"]))
    curves.insert(0, "variant", p["variant"])
    curves.to_csv(ctx.out_dir / CURVES, index=False, float_format="%.6g")
    snaps = T.snapshot_iterations(int(p["iterations"]), int(p["eval_every"]), n=int(p["snapshots"]))
    np.savez(ctx.out_dir / SAMPLES, iterations=np.asarray(snaps, dtype=np.int64),
             **{f"it{it}": res.samples[it] for it in snaps})
    first, last = res.evals[0], res.evals[-1]
    metrics = {
        "nn_acc": last.nn_acc, "nn_acc_real": last.nn_acc_real, "nn_acc_fake": last.nn_acc_fake,
        emd_key: last.emd, "nn_acc_init": first.nn_acc, f"{emd_key}_init": first.emd,
        "nn_acc_best": min(ev.nn_acc for ev in res.evals),
        f"{emd_key}_best": min(ev.emd for ev in res.evals), "train_seconds": res.seconds,
    }
    ctx.save_json({"variant": p["variant"], "seed": p["seed"], "iterations": p["iterations"],
                   "emd_metric": last.metric, "model": model_cfg.to_dict(), **metrics}, FINAL)
    return metrics


def run_summary(ctx: StageContext) -> dict[str, float]:
    p = ctx.params
    toy = T.generate_toy(params=T.toy_params_from_dict(p["data"]))
    curves = pd.concat([pd.read_csv(ctx.input(n) / CURVES) for n in p["stages"]], ignore_index=True)
    curves.to_csv(ctx.out_dir / CURVES, index=False, float_format="%.6g")
    table = T.summary_table(curves)
    table.to_csv(ctx.out_dir / TABLE, index=False, float_format="%.6g")

    first_seed = p["seeds"][0]
    samples = {}
    for v in p["variants"]:
        with np.load(ctx.input(stage_name(v, first_seed)) / SAMPLES) as z:
            samples[v] = {int(it): z[f"it{int(it)}"] for it in z["iterations"]}
    ctx.save_figure(plot_toy(toy), "fig09_toy_set.png")
    ctx.save_figure(plot_toy_samples(toy, samples), "fig12_toy_samples.png")
    ctx.save_figure(plot_toy_curves(curves, spread=p["spread"]), "fig13_toy_metrics.png")

    emd_key = "emd_" + str(pd.read_json(ctx.input(p["stages"][0]) / FINAL, typ="series")
                           ["emd_metric"])
    out: dict[str, float] = {}
    for row in table.itertuples():
        out[f"{row.variant}.nn_acc"] = float(row.nn_acc_mean)
        out[f"{row.variant}.{emd_key}"] = float(row.emd_mean)
    by = table.set_index("variant")
    if {"infogan", "vanilla_gan"} <= set(by.index):
        # D4.3: InfoGAN's 1-NN accuracy is closer to 50 % and its EMD lower than Vanilla-GAN's.
        diff = (by.loc["infogan", ["nn_acc_mean", "emd_mean"]]
                - by.loc["vanilla_gan", ["nn_acc_mean", "emd_mean"]])
        out["infogan_minus_vanilla.nn_acc"] = float(diff["nn_acc_mean"])
        out[f"infogan_minus_vanilla.{emd_key}"] = float(diff["emd_mean"])
    ctx.save_json({"emd_metric": emd_key[4:], "table": table.to_dict(orient="records"), **out},
                  "summary.json")
    return out


def summarize(cfg: DictConfig, results) -> dict[str, float]:
    res = results.get(SUMMARY)
    return dict(res.metrics) if res is not None else {}
