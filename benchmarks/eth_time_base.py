"""The Social-Ways weights on the test splits with biwi_eth at both time bases:

    python benchmarks/eth_time_base.py [--nll-samples 2000] [--nll-agents 500] [--jobs 2] \\
        [--work-dir DIR] [--docs]

A diagnosis of ETH's test (no choice is made from it). The benchmark file biwi_eth.txt samples
seq_eth every 0.667 s, and the published protocol reads it as 0.4 s (datasets/MANIFEST.md,
F-SGAN4); ``time="physical"`` reads seq_eth's own annotation instead, 0.4 s apart
(``crowdkit.prediction.build_benchmark``). Each benchmark is evaluated under both, as the evaluate
stage does (crowdkit.prediction.evaluation, seed 0: Social-Ways with the sampling of
``+experiment=eth_socialways_pretrained``, CV-K20 with 25 deg heading noise, ``anchors_k20``
fitted on that benchmark's training split, which holds biwi_eth's physical rows for the four
others under "physical"). Two tables:

- ETH's test under both, with the shipped weights (models/socialways): its size, every measure
  of the model card (the KDE-NLL from ``--nll-samples`` per agent on up to ``--nll-agents``),
  and a 95 % interval of Social-Ways' per-agent ADE minus the anchors', resampling pedestrians
  (``paired_interval``);
- best of 20 per agent on every benchmark and their average, for the shipped weights and for
  weights retrained with biwi_eth's physical rows in the training splits
  (``+experiment=eth_socialways prediction.time=physical``: the shipped recipe and choices,
  cached under ``--work-dir``, so a rerun reuses them).

The other benchmarks' test windows are the same under both time bases. ``--docs`` writes the
tables into docs/prediction.md's section ``eth_time_base``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from crowdkit.prediction import BENCHMARKS, build_benchmark, fit_anchors  # noqa: E402
from crowdkit.prediction.windows import TIMES  # noqa: E402

METHODS = ("socialways", "anchors_k20", "cv_k", "cv")


def loaded(bench: str, time: str, weights: Path, *, seed: int = 0):
    """(benchmark, Social-Ways of the checkpoint ``weights`` with the model card's sampling,
    ``anchors_k20`` fitted on its training split) of ``bench`` at the time base ``time``."""
    import torch
    from tune_socialways import resampled

    from crowdkit.prediction.train import load_model
    from pipelines.model_card import sampling_overrides

    torch.set_num_threads(1)
    b = build_benchmark(bench, data_dir=ROOT / "datasets" / "eth_ucy_sgan", time=time)
    checkpoint = load_model(weights)
    model = resampled(checkpoint.cfg, checkpoint.state_dict(), sampling_overrides())
    return b, model, fit_anchors(b.train.obs, b.train.fut, k=20, n_bins=6, seed=seed)


def evaluate(bench: str, time: str, weights: Path, *, nll_samples: int, nll_agents: int,
             seed: int = 0) -> tuple[dict, pd.DataFrame]:
    """({pedestrians, agents, windows, median speed}, the evaluation table) of ``bench``'s test
    for the checkpoint ``weights``."""
    from tune_socialways import protocols

    from crowdkit.prediction.evaluation import Method, baseline_methods, evaluate_benchmark
    from crowdkit.prediction.train import predict

    b, model, anchors = loaded(bench, time, weights, seed=seed)
    method = Method("socialways", lambda ws, k, s: predict(model, ws, k=k, seed=s))
    table = evaluate_benchmark(
        b.test, protocols(),
        lambda r: [method, *baseline_methods(r, sigma_deg=25.0, anchors=anchors)],
        nll_samples=nll_samples, nll_agents=nll_agents, seed=seed)
    step = np.linalg.norm(np.diff(b.test.obs, axis=1), axis=-1) / b.test.dt_s
    size = {"pedestrians": np.unique(b.test.agent_id).size, "agents": len(b.test),
            "windows": b.test.n_windows, "speed": float(np.median(step))}
    return size, table


def paired_interval(bench: str, time: str, weights: Path, *, seed: int = 0,
                    resamples: int = 2000) -> tuple[float, float]:
    """95 % interval of the mean per-agent best-of-20 ADE of Social-Ways minus ``anchors_k20`` on
    ``bench``'s test (the evaluate stage's samples), by a bootstrap that resamples pedestrians
    (an agent id's windows stay together; seed ``seed``)."""
    from crowdkit.metrics import ade_fde
    from crowdkit.prediction.train import predict

    b, model, anchors = loaded(bench, time, weights, seed=seed)
    diff = (ade_fde(np.asarray(predict(model, b.test, k=20, seed=seed)), b.test.fut).ade_per_agent
            - ade_fde(anchors.predict(b.test.obs), b.test.fut).ade_per_agent)
    _, who = np.unique(b.test.agent_id, return_inverse=True)
    total, count = np.bincount(who, weights=diff), np.bincount(who)
    pick = np.random.default_rng(seed).integers(0, total.size, (resamples, total.size))
    lo, hi = np.quantile(total[pick].sum(1) / count[pick].sum(1), [0.025, 0.975])
    return float(lo), float(hi)


def retrain(bench: str, work_dir: Path) -> Path:
    """The best.pt of ``bench`` trained by ``+experiment=eth_socialways`` at the physical time
    base, under ``work_dir`` (run or cached; its evaluation cut to a token KDE-NLL)."""
    from pipelines.model_card import run_benchmark
    from pipelines.stages.prediction import BEST

    out = run_benchmark("eth_socialways", bench, [
        "prediction.time=physical", f"paths.output_dir={work_dir}",
        f"paths.reports_dir={work_dir / 'reports'}", "prediction.nll_samples=2",
        "prediction.nll_agents=1"])
    return out[f"train/{bench}-physical"].out_dir / BEST


def value(table: pd.DataFrame, method: str, protocol: str, reduce: str) -> pd.Series:
    """The row of ``method``'s measure over all the test agents."""
    return table[(table.method == method) & (table.protocol == protocol)
                 & (table["reduce"] == reduce) & (table.scene == "all")].iloc[0]


def cell(table: pd.DataFrame, method: str, protocol: str, reduce: str) -> str:
    row = value(table, method, protocol, reduce)
    if reduce == "kde_nll":
        return "-" if np.isnan(row.nll) else f"{row.nll:.2f}"  # none for a deterministic method
    return f"{row.ade:.4f}/{row.fde:.4f}"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nll-samples", type=int, default=2000)
    ap.add_argument("--nll-agents", type=int, default=500)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--work-dir", type=Path, default=ROOT / "outputs" / "eth_time_base",
                    help="the pipeline's output folder of the retraining (cache, MLflow store)")
    ap.add_argument("--docs", action="store_true",
                    help="write the tables into docs/prediction.md (section eth_time_base)")
    argv = sys.argv[1:] if argv is None else argv
    args = ap.parse_args(argv)
    from joblib import Parallel, delayed

    from pipelines.model_card import MEASURES

    shipped = {b: ROOT / "models" / "socialways" / f"{b}.pt" for b in BENCHMARKS}
    retrained = dict(zip(BENCHMARKS, Parallel(n_jobs=args.jobs)(
        delayed(retrain)(b, args.work_dir.resolve()) for b in BENCHMARKS)))
    runs = [("shipped", t, b) for t in TIMES for b in BENCHMARKS]
    runs += [("retrained", "physical", b) for b in BENCHMARKS]
    out = dict(zip(runs, Parallel(n_jobs=args.jobs)(  # the KDE-NLL counts on ETH's only
        delayed(evaluate)(b, t, (shipped if w == "shipped" else retrained)[b],
                          nll_samples=args.nll_samples if (w, b) == ("shipped", "eth") else 2,
                          nll_agents=args.nll_agents if (w, b) == ("shipped", "eth") else 1)
        for w, t, b in runs)))
    paired = {t: paired_interval("eth", t, shipped["eth"]) for t in TIMES}
    head = ["time", "pedestrians", "agents", "windows", "median speed (m/s)", "method",
            *(label.split(" (")[0] for *_, label in MEASURES),
            "ADE per agent minus anchors_k20's, 95 % interval"]
    lines = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    for t in TIMES:
        size, table = out[("shipped", t, "eth")]
        for i, m in enumerate(METHODS):
            first = [t, str(size["pedestrians"]), str(size["agents"]), str(size["windows"]),
                     f"{size['speed']:.2f}"] if i == 0 else [""] * 5
            last = f"{paired[t][0]:+.4f} to {paired[t][1]:+.4f}" if i == 0 else ""
            lines.append("| " + " | ".join([*first, m, *(cell(table, m, p, r)
                                                         for p, r, _ in MEASURES), last]) + " |")
    lines += ["", "Best of 20 per agent (ADE/FDE in m) on each benchmark's test; weights: the "
              "shipped ones, or retrained with biwi_eth's physical rows in training:", "",
              "| weights | time | method | " + " | ".join(BENCHMARKS) + " | average |",
              "|---|---|---|" + "---|" * (len(BENCHMARKS) + 1)]
    for w, t in [("shipped", t) for t in TIMES] + [("retrained", "physical")]:
        for m in METHODS[:2]:
            ade_fde = [value(out[(w, t, b)][1], m, "socialways", "best_of_k")[["ade", "fde"]]
                       .to_numpy(float) for b in BENCHMARKS]
            mean = np.mean(ade_fde, axis=0)
            lines.append(f"| {w} | {t} | {m} | "
                         + " | ".join(f"{a:.4f}/{f:.4f}" for a, f in ade_fde)
                         + f" | {mean[0]:.3f}/{mean[1]:.3f} |")
    text = "\n".join(lines)
    print(text)
    if args.docs:
        from pipelines.docsection import write_command_section

        write_command_section(ROOT / "docs" / "prediction.md", "eth_time_base", text,
                              about="test splits; ETH's test at the benchmark file's time base "
                              "(published) and at seq_eth's own (physical); KDE-NLL in nats",
                              argv=argv)


if __name__ == "__main__":
    main()
