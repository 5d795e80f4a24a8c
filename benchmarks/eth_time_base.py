"""ETH's time base: the choice of eth's training on its folds, and the test at three time bases:

    python benchmarks/eth_time_base.py [--nll-samples 2000] [--nll-agents 500] [--jobs 2] \\
        [--work-dir DIR] [--docs]

The benchmark file biwi_eth.txt samples seq_eth every 0.667 s, and the published protocol reads it
as 0.4 s (datasets/MANIFEST.md, F-SGAN4). Time bases (``crowdkit.prediction.build_benchmark``):
published (every file at 0.4 s, training too), matched (the shipped one: the published test
files, training and validation at the test file's sampling interval), physical (biwi_eth from
seq_eth's obsmat, 0.4 s apart, its test too). Three tables:

- the choice, on validation data only: eth's unseen-place folds (``unseen_place_folds``: train
  without one place, validate on all its windows) with the validation place at biwi_eth.txt's
  interval (``stretch``-ed by 25/15: the test's condition), Social-Ways trained (the shipped
  recipe, seed 0) on the fold's training split as published, stretched, or both (matched), at
  each ``anchor_mix``; the score is the mean over folds of Social-Ways' per-agent best-of-20 ADE
  and FDE relative to ``anchors_k20`` fitted on the fold's published training split (one
  reference for every candidate), and the lowest is eth's choice (conf/prediction/default.yaml:
  ``time``, eth's ``anchor_mix``);
- ETH's test under each time base, with weights trained at it (matched: the shipped ones,
  models/socialways; published and physical: ``+experiment=eth_socialways prediction.time=...``,
  the shipped recipe and choices, cached under ``--work-dir``): its size, every measure of the
  model card (the KDE-NLL from ``--nll-samples`` per agent on up to ``--nll-agents``), and a 95 %
  interval of Social-Ways' per-agent ADE minus the anchors', resampling pedestrians
  (``paired_interval``). Each evaluation is the evaluate stage's (crowdkit.prediction.evaluation,
  seed 0: Social-Ways with the sampling of ``+experiment=eth_socialways_pretrained``, CV-K20 with
  25 deg heading noise, ``anchors_k20`` fitted on that time base's training split);
- best of 20 per agent on every benchmark and their average, under each time base.

Folds, checkpoints and the retrained weights are cached under ``--work-dir``, so a rerun reuses
them. ``--docs`` writes the tables into docs/prediction.md's section ``eth_time_base``.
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

DATA = ROOT / "datasets" / "eth_ucy_sgan"
METHODS = ("socialways", "anchors_k20", "cv_k", "cv")
VARIANTS = ("published", "stretched", "matched")  # eth's fold training: the published, both
MIXES = (0.0, 0.25, 0.5, 0.75)
FOLD_PLACES = ("hotel", "univ", "zara")  # eth's training places


def shipped_recipe():
    """(SocialWaysConfig, epochs, augment) of ``+experiment=eth_socialways`` on eth."""
    from pipelines.model_card import compose
    from pipelines.stages import prediction as P

    stage = next(s for s in P.build(compose(["+experiment=eth_socialways",
                                             "prediction.benchmark=eth"]))
                 if s.name.startswith("train/"))
    p = stage.params
    return P.model_config(p), int(p["epochs"]), bool(p["recipe"].get("augment", False))


def fold_sets(place: str):
    """({variant: training windows}, validation windows) of eth's fold without ``place``: the
    training split of the other places as published (``unseen_place_folds``), stretched by
    biwi_eth's 25/15, or both (``crowdkit.prediction.matched_folds``, the published windows
    first); validation: the matched fold's, all of ``place``'s windows stretched."""
    from crowdkit.prediction import concat_windows, matched_folds, unseen_place_folds

    name = f"eth/-{place}"
    published = next(f for f in unseen_place_folds(build_benchmark("eth", data_dir=DATA))
                     if f.name == name).train
    matched = next(f for f in matched_folds(unseen_place_folds, "eth", data_dir=DATA)
                   if f.name == name)
    stretched = matched.train.subset(np.arange(len(matched.train)) >= len(published))
    numbered = lambda ws: concat_windows([ws])  # noqa: E731  (windows numbered from 0)
    return ({"published": numbered(published), "stretched": numbered(stretched),
             "matched": numbered(matched.train)}, matched.val)


def score_fold(variant: str, place: str, work_dir: Path) -> pd.DataFrame:
    """Social-Ways trained on ``variant`` of eth's fold without ``place`` (checkpoint cached under
    ``work_dir``), per ``anchor_mix``: per-agent best of 20 on the stretched validation place,
    beside ``anchors_k20`` fitted on the fold's published training split."""
    out = work_dir / "folds" / f"{variant}-{place}.csv"
    if out.is_file():
        return pd.read_csv(out)
    import torch
    from tune_socialways import protocols, resampled

    from crowdkit.prediction.evaluation import Method, evaluate_benchmark
    from crowdkit.prediction.train import predict, train
    from crowdkit.prediction.windows import Benchmark
    from pipelines.model_card import sampling_overrides

    torch.set_num_threads(1)
    cfg, epochs, augment = shipped_recipe()
    trains, val = fold_sets(place)
    b = Benchmark(f"eth/-{place}", trains[variant], val, val.subset(np.zeros(len(val), bool)))
    res = train(cfg, b, epochs=epochs, seed=0, checkpoint_dir=work_dir / "folds" /
                f"{variant}-{place}", progress=False, augment_windows=augment)
    reference = fit_anchors(trains["published"].obs, trains["published"].fut, k=20, n_bins=6,
                            seed=0)
    rows = []
    for mix in MIXES:
        model = resampled(res.model.cfg, res.model.state_dict(),
                          {**sampling_overrides(), "anchor_mix": mix})
        methods = [Method("socialways", lambda ws, k, s, m=model: predict(m, ws, k=k, seed=s)),
                   Method("anchors_k20", lambda ws, k, s: reference.predict(ws.obs), fixed_k=20)]
        t = evaluate_benchmark(val, protocols(), lambda r, m=methods: m, nll_samples=2,
                               nll_agents=1, seed=0)
        t = t[(t.protocol == "socialways") & (t["reduce"] == "best_of_k")
              & (t.scene == "all")].set_index("method")
        rows.append({"variant": variant, "place": place, "anchor_mix": mix,
                     "agents": len(val), **{f"{m}_{e}": float(t.loc[m, e])
                                            for m in ("socialways", "anchors_k20")
                                            for e in ("ade", "fde")}})
    table = pd.DataFrame(rows)
    out.parent.mkdir(parents=True, exist_ok=True)
    table.to_csv(out, index=False)
    return table


def fold_table(folds: pd.DataFrame) -> tuple[str, tuple[str, float]]:
    """The markdown table of ``score_fold``'s rows and the (variant, anchor_mix) of the lowest
    mean relative score."""
    f = folds.assign(score=(folds.socialways_ade / folds.anchors_k20_ade
                            + folds.socialways_fde / folds.anchors_k20_fde) / 2)
    head = ["training", "anchor_mix", *(f"eth/-{q}" for q in FOLD_PLACES),
            "mean of ADE/ADE_ref and FDE/FDE_ref"]
    lines = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    ref = f[f.variant == VARIANTS[0]].groupby("place").first()
    lines.append("| anchors_k20 (the reference) | | " + " | ".join(
        f"{ref.loc[q, 'anchors_k20_ade']:.4f}/{ref.loc[q, 'anchors_k20_fde']:.4f}"
        for q in FOLD_PLACES) + " | 1 |")
    mean = f.groupby(["variant", "anchor_mix"]).score.mean()
    for (v, mix), g in f.groupby(["variant", "anchor_mix"], sort=False):
        g = g.set_index("place")
        lines.append(f"| {v} | {mix:g} | " + " | ".join(
            f"{g.loc[q, 'socialways_ade']:.4f}/{g.loc[q, 'socialways_fde']:.4f}"
            for q in FOLD_PLACES) + f" | {mean[v, mix]:.3f} |")
    best = mean.idxmin()
    agents = f.groupby("place").agents.first()
    lines += ["", "Validation agents: " + ", ".join(f"eth/-{q} {agents[q]}" for q in FOLD_PLACES)
              + f". Lowest: {best[0]}, anchor_mix={best[1]:g}."]
    return "\n".join(lines), (best[0], float(best[1]))


def loaded(bench: str, time: str, weights: Path, *, seed: int = 0):
    """(benchmark, Social-Ways of the checkpoint ``weights`` with the model card's sampling,
    ``anchors_k20`` fitted on its training split) of ``bench`` at the time base ``time``."""
    import torch
    from tune_socialways import resampled

    from crowdkit.prediction.train import load_model
    from pipelines.model_card import sampling_overrides

    torch.set_num_threads(1)
    b = build_benchmark(bench, data_dir=DATA, time=time)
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


def weights_at(bench: str, time: str, work_dir: Path) -> Path:
    """The checkpoint of ``bench`` trained at ``time``: the shipped one at matched, else the
    best.pt of ``+experiment=eth_socialways prediction.time=<time>`` under ``work_dir`` (run or
    cached; its evaluation cut to a token KDE-NLL)."""
    if time == "matched":
        return ROOT / "models" / "socialways" / f"{bench}.pt"
    from pipelines.model_card import run_benchmark
    from pipelines.stages.prediction import BEST

    out = run_benchmark("eth_socialways", bench, [
        f"prediction.time={time}", f"paths.output_dir={work_dir}",
        f"paths.reports_dir={work_dir / 'reports'}", "prediction.nll_samples=2",
        "prediction.nll_agents=1"])
    return out[f"train/{bench}-{time}"].out_dir / BEST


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
                    help="the folds' checkpoints and the retraining's pipeline output folder")
    ap.add_argument("--docs", action="store_true",
                    help="write the tables into docs/prediction.md (section eth_time_base)")
    argv = sys.argv[1:] if argv is None else argv
    args = ap.parse_args(argv)
    from joblib import Parallel, delayed

    from pipelines.model_card import MEASURES

    work = args.work_dir.resolve()
    folds = pd.concat(Parallel(n_jobs=args.jobs)(
        delayed(score_fold)(v, q, work) for v in VARIANTS for q in FOLD_PLACES))
    choice_text, _ = fold_table(folds)
    runs = [(t, b) for t in TIMES for b in BENCHMARKS]
    weights = dict(zip(runs, Parallel(n_jobs=args.jobs)(
        delayed(weights_at)(b, t, work) for t, b in runs)))
    out = dict(zip(runs, Parallel(n_jobs=args.jobs)(  # the KDE-NLL counts on ETH's only
        delayed(evaluate)(b, t, weights[t, b], nll_samples=args.nll_samples if b == "eth" else 2,
                          nll_agents=args.nll_agents if b == "eth" else 1) for t, b in runs)))
    paired = {t: paired_interval("eth", t, weights[t, "eth"]) for t in TIMES}
    head = ["time", "pedestrians", "agents", "windows", "median speed (m/s)", "method",
            *(label.split(" (")[0] for *_, label in MEASURES),
            "ADE per agent minus anchors_k20's, 95 % interval"]
    lines = ["Eth's folds, validation at biwi_eth.txt's interval; per-agent best of 20 ADE/FDE "
             "in m:", "", choice_text, "", "ETH's test, weights trained at each time base:", "",
             "| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    for t in TIMES:
        size, table = out[t, "eth"]
        for i, m in enumerate(METHODS):
            first = [t, str(size["pedestrians"]), str(size["agents"]), str(size["windows"]),
                     f"{size['speed']:.2f}"] if i == 0 else [""] * 5
            last = f"{paired[t][0]:+.4f} to {paired[t][1]:+.4f}" if i == 0 else ""
            lines.append("| " + " | ".join([*first, m, *(cell(table, m, p, r)
                                                         for p, r, _ in MEASURES), last]) + " |")
    lines += ["", "Best of 20 per agent (ADE/FDE in m) on each benchmark's test, weights trained "
              "at each time base:", "",
              "| time | method | " + " | ".join(BENCHMARKS) + " | average |",
              "|---|---|" + "---|" * (len(BENCHMARKS) + 1)]
    for t in TIMES:
        for m in METHODS[:2]:
            ade_fde = [value(out[t, b][1], m, "socialways", "best_of_k")[["ade", "fde"]]
                       .to_numpy(float) for b in BENCHMARKS]
            mean = np.mean(ade_fde, axis=0)
            lines.append(f"| {t} | {m} | " + " | ".join(f"{a:.4f}/{f:.4f}" for a, f in ade_fde)
                         + f" | {mean[0]:.4f}/{mean[1]:.4f} |")
    text = "\n".join(lines)
    print(text)
    if args.docs:
        from pipelines.docsection import write_command_section

        write_command_section(ROOT / "docs" / "prediction.md", "eth_time_base", text,
                              about="eth's folds (validation) and the test splits at each time "
                              "base; KDE-NLL in nats", argv=argv)


if __name__ == "__main__":
    main()
