"""Stages ``windows/<benchmark>``, ``train/<benchmark>``, ``evaluate/<benchmark>``: Social-Ways.

windows: the observation/prediction windows (8 + 12 steps at 0.4 s) of one ETH/UCY benchmark,
built from the Social-GAN files (leave-one-out by default, the reference code's within-scene
temporal split as ``prediction.split=temporal``), saved as ``benchmark.npz``.
train: Social-Ways (crowdkit.prediction.socialways) trained with its seed; per-epoch losses and
validation ADE/FDE go to MLflow; checkpoints live in the stage's work folder, so a killed
training resumes; the model kept is the best on validation (``best.pt``, a state_dict file).
evaluate: best-of-K and mean-of-K ADE/FDE (m) of Social-Ways and of the baselines (constant
velocity, deterministic and K samples with heading noise; linear fit), per scene and averaged
(``results.csv``), and a Figure 8-like plot.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from crowdkit.errors import ConfigError
from crowdkit.metrics import ade_fde
from crowdkit.prediction import (
    BENCHMARKS,
    Benchmark,
    WindowSpec,
    build_benchmark,
    build_temporal_benchmark,
    constant_velocity,
    constant_velocity_samples,
    linear_fit,
)
from crowdkit.prediction.plot import plot_predictions
from pipelines.config import plain
from pipelines.dag import Stage, StageContext

BENCHMARK = "benchmark.npz"
BEST = "best.pt"
HISTORY = "history.json"
RESULTS = "results.csv"


def benchmark_id(p: dict) -> str:
    return p["benchmark"] if p["split"] == "leave_one_out" else f"{p['benchmark']}-temporal"


def dataset_names(cfg: DictConfig) -> list[str]:
    return [f"eth_ucy:{benchmark_id(plain(cfg.prediction))}"]


def build(cfg: DictConfig) -> list[Stage]:
    p = plain(cfg.prediction)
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
    train_params = {"model": p["model"], "model_overrides": p["model_overrides"],
                    "epochs": p["epochs"], "iterations": p["iterations"], "device": p["device"],
                    "seed": int(cfg.seed)}
    eval_params = {k: p[k] for k in ("k", "cv_sigma_deg", "plot_samples")} | {"seed": int(cfg.seed)}
    return [
        Stage(f"windows/{bid}", run_windows, params=win,
              files=files, code=("crowdkit.prediction.windows", "crowdkit.io"), tags=tags),
        Stage(f"train/{bid}", run_train, params=train_params, inputs={"windows": f"windows/{bid}"},
              code=("crowdkit.prediction",), tags=tags),
        Stage(f"evaluate/{bid}", run_evaluate, params=eval_params,
              inputs={"windows": f"windows/{bid}", "model": f"train/{bid}"},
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
    from crowdkit.prediction.socialways import SocialWaysConfig

    cfg = SocialWaysConfig() if p["model"] == "d43" else SocialWaysConfig.reference()
    return cfg.with_(**(p["model_overrides"] or {}))


def run_train(ctx: StageContext) -> dict[str, float]:
    import torch

    from crowdkit.prediction.train import train

    p = ctx.params
    bench = Benchmark.from_npz(ctx.input("windows") / BENCHMARK)
    cfg = model_config(p)

    def on_epoch(epoch: int, metrics: dict) -> None:
        for name, value in metrics.items():
            ctx.log_step(name, float(value), int(epoch))

    result = train(cfg, bench, epochs=p["epochs"], iterations=p["iterations"], seed=p["seed"],
                   checkpoint_dir=ctx.work_dir, device=p["device"], on_epoch=on_epoch,
                   progress=True)
    torch.save({"config": cfg.to_dict(), "model": result.model.state_dict(),
                "epoch": result.best_epoch}, ctx.out_dir / BEST)
    ctx.save_json(result.history, HISTORY)
    last = result.history[-1] if result.history else {}
    return {"iterations": float(result.iterations), "epochs": float(len(result.history)),
            "best_epoch": float(result.best_epoch), "best_val_ade": float(result.best_val_ade),
            **{f"last_{k}": float(v) for k, v in last.items() if k.startswith(("loss", "val"))}}


def _rows(method: str, reduce: str, err) -> list[dict]:
    rows = [{"method": method, "reduce": reduce, "scene": "all", "ade": err.ade, "fde": err.fde}]
    rows += [{"method": method, "reduce": reduce, "scene": s, "ade": a, "fde": f}
             for s, (a, f) in sorted(err.per_scene.items())]
    return rows


def run_evaluate(ctx: StageContext) -> dict[str, float]:
    from crowdkit.prediction.train import load_model, predict

    p = ctx.params
    bench = Benchmark.from_npz(ctx.input("windows") / BENCHMARK)
    test = bench.test
    n_pred = test.fut.shape[1]
    model = load_model(ctx.input("model") / BEST)
    samples = predict(model, test, k=p["k"], seed=p["seed"])
    predictions = {
        "socialways": samples,
        "cv": constant_velocity(test.obs, n_pred=n_pred),
        "cv_k": constant_velocity_samples(test.obs, n_pred=n_pred, k=p["k"],
                                          sigma_deg=p["cv_sigma_deg"], seed=p["seed"]),
        "linear": linear_fit(test.obs, n_pred=n_pred),
    }
    rows = []
    for method, pred in predictions.items():
        reductions = ("best_of_k", "mean_of_k") if np.ndim(pred) == 4 else ("best_of_k",)
        for reduce in reductions:
            rows += _rows(method, reduce, ade_fde(pred, test.fut, reduce=reduce, scene=test.scene))
    table = pd.DataFrame(rows)
    table.to_csv(ctx.out_dir / RESULTS, index=False, float_format="%.6g")
    _plot_example(ctx, model, test, predictions["cv"], p)
    overall = table[table["scene"] == "all"]
    return {f"{r.method}.{r.reduce}.{m}": float(getattr(r, m))
            for r in overall.itertuples() for m in ("ade", "fde")} | {"test_agents": float(len(test))}


def _plot_example(ctx: StageContext, model, test, cv: np.ndarray, p: dict) -> None:
    """Figure 8-like: the test agent whose future turns most, with 128 samples."""
    from crowdkit.prediction.train import predict

    heading_change = np.abs(np.arctan2(*(test.fut[:, -1] - test.fut[:, 0]).T[::-1])
                            - np.arctan2(*(test.obs[:, -1] - test.obs[:, 0]).T[::-1]))
    i = int(np.argmax(np.minimum(heading_change, 2 * np.pi - heading_change)))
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
