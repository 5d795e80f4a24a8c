"""Social-Ways recipe candidates compared on the validation splits only (never on a test set):

    python benchmarks/tune_socialways.py --benchmarks zara1,eth --epochs 3 variety anchors \\
        anchors:anchor_mix=0.5

A candidate is ``recipe[:field=value,...]``: a recipe of conf/prediction/default.yaml (its
SocialWaysConfig fields on the D4.3 model and its augmentation) with fields changed. Each is
trained on a benchmark's training split as the train stage does (seed, epochs, the epoch kept by
validation best-of-20 ADE; checkpoints under --work-dir, so a rerun resumes or reuses), then
scored on the validation split by crowdkit.prediction.evaluation beside cv, cv_k and anchors_k20
(fitted on the training split). Prints, per candidate, each measure over the benchmarks and the
goals of docs/prediction.md counted on validation. ``--weights DIR`` instead scores trained
checkpoints ``DIR/<benchmark>.pt`` (e.g. models/socialways, the shipped weights) on the validation
splits the same way, without training; candidates are then ``field=value,...`` changes of
sampling on the same weights, e.g. ``anchor_mix=1.0`` (their epoch was kept by validation
best-of-20 ADE, so that measure is slightly optimistic for them). ``--frontier`` instead prints,
on the validation splits, best-of-20 per agent and mean-of-20 of constant velocity plus the
anchors' residuals scaled by alpha (alpha = 0: deterministic cv; 1: anchors_k20): how much spread
best-of-20 needs and what it costs mean-of-20; with ``--docs`` into docs/prediction.md.

``--unseen-place`` trains and scores on ``crowdkit.prediction.unseen_place_folds`` of each
benchmark instead (train without one place of its training split, validate on that place): the
leave-one-out test's condition, a place not seen in training, on training data only.
``--test-like`` does so on ``crowdkit.prediction.folds_like_test``: the unseen-place folds for
eth and hotel, whose test places have no other recording; for univ, zara1 and zara2, whose test
is a new recording of a place seen in training, a fold per training sequence with a sibling
recording there (train without it, validate on it).
``--time matched`` trains and scores at the shipped time base instead, the folds by
``crowdkit.prediction.matched_folds`` (checkpoints apart, ``<fold>-matched``).
``--sampling field=value,...`` (repeatable) also scores each trained candidate with those sampling
fields changed (e.g. ``anchor_mix=0.25``), without retraining.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # runnable from a checkout
    sys.path.insert(0, str(ROOT))

from crowdkit.prediction import (  # noqa: E402
    BENCHMARKS,
    build_benchmark,
    fit_anchors,
    folds_like_test,
    matched_folds,
    unseen_place_folds,
    unseen_recording_folds,
)
from crowdkit.prediction.evaluation import (  # noqa: E402
    Method,
    baseline_methods,
    benchmark_table,
    evaluate_benchmark,
    format_cells,
    goals,
)
from pipelines.compare import to_markdown  # noqa: E402
from pipelines.model_card import MEASURES, trained_time  # noqa: E402


def protocols() -> dict[str, dict]:
    """The sgan and socialways records of conf/protocol/."""
    from omegaconf import OmegaConf

    return {n: OmegaConf.to_container(OmegaConf.load(ROOT / f"conf/protocol/{n}.yaml"))
            for n in ("socialways", "sgan")}


def candidate(text: str) -> tuple[dict, bool]:
    """``recipe:field=value,...`` -> (SocialWaysConfig fields, augment)."""
    from omegaconf import OmegaConf

    name, _, kv = text.partition(":")
    recipes = OmegaConf.to_container(OmegaConf.load(ROOT / "conf/prediction/default.yaml").recipes)
    if name not in recipes:
        raise SystemExit(f"unknown recipe {name!r}; known: {sorted(recipes)}")
    return {**(recipes[name].get("model") or {}),
            **assignments(kv)}, bool(recipes[name].get("augment", False))


def assignments(kv: str) -> dict:
    """``field=value,...`` (values in JSON) -> {field: value}."""
    return {key: json.loads(value) for key, _, value in (item.partition("=")
                                                         for item in filter(None, kv.split(",")))}


def load_benchmark(name: str, time: str = "published"):
    """Benchmark ``name`` (eth, ...) or its fold ``<benchmark>/-<place>`` (unseen place) or
    ``<benchmark>/-<sequence>`` (unseen recording), at the time base ``time`` (published or
    matched: ``build_benchmark``, ``matched_folds``)."""
    base, _, place = name.partition("/-")
    data = ROOT / "datasets" / "eth_ucy_sgan"
    if not place:
        return build_benchmark(base, data_dir=data, time=time)
    every = lambda b: [*unseen_place_folds(b), *unseen_recording_folds(b)]  # noqa: E731
    folds = {f.name: f for f in (matched_folds(every, base, data_dir=data) if time == "matched"
                                 else every(build_benchmark(base, data_dir=data)))}
    if name not in folds:
        raise SystemExit(f"no fold {name!r}; known: {sorted(folds)}")
    return folds[name]


def run_one(text: str, bench: str, *, epochs: int, seed: int, work_dir: Path, nll_samples: int,
            nll_agents: int, samplings: list[str], time_base: str) -> list[pd.DataFrame]:
    """Train candidate ``text`` on ``bench`` at ``time_base`` (or reuse its checkpoint) and score
    it on the validation split with each sampling change of ``samplings`` ('' = as trained)."""
    import torch

    from crowdkit.prediction.socialways import SocialWaysConfig
    from crowdkit.prediction.train import train

    torch.set_num_threads(1)
    fields, augment = candidate(text)
    out = work_dir / text.replace("/", "_") / bench.replace("/", "_")
    if time_base != "published":
        out = out.with_name(f"{out.name}-{time_base}")
    cached = [out / f"val_results{'_' + s if s else ''}.csv" for s in samplings]
    if all(c.is_file() for c in cached):
        return [pd.read_csv(c) for c in cached]
    b = load_benchmark(bench, time_base)
    t0 = time.perf_counter()
    res = train(SocialWaysConfig(**fields), b, epochs=epochs, seed=seed, checkpoint_dir=out
                / "checkpoints", progress=False, augment_windows=augment,
                on_epoch=lambda e, m: print(f"{text} {bench} epoch {e}: validation best-of-20 "
                                            f"{m.get('val_ade', float('nan')):.3f}/"
                                            f"{m.get('val_fde', float('nan')):.3f}, "
                                            f"{m['seconds']:.0f} s", flush=True))
    train_s = time.perf_counter() - t0
    tables = []
    for sampling, path in zip(samplings, cached):
        if path.is_file():
            tables.append(pd.read_csv(path))
            continue
        model = resampled(res.model.cfg, res.model.state_dict(), assignments(sampling))
        table = score_on_validation(model, b, seed=seed, nll_samples=nll_samples,
                                    nll_agents=nll_agents)
        table["best_epoch"], table["train_s"] = res.best_epoch, train_s
        out.mkdir(parents=True, exist_ok=True)
        table.to_csv(path, index=False)
        tables.append(table)
    return tables


def resampled(cfg, state: dict, changes: dict):
    """The model of ``cfg`` and weights ``state`` with the sampling fields ``changes`` set, in
    evaluation mode."""
    from crowdkit.prediction.socialways import SocialWays

    model = SocialWays(cfg.with_(**changes))
    model.load_state_dict(state)
    return model.eval()


def score_on_validation(model, b, *, seed: int, nll_samples: int, nll_agents: int) -> pd.DataFrame:
    """crowdkit.prediction.evaluation on ``b.val``: ``model`` beside cv, cv_k and anchors_k20."""
    from crowdkit.prediction.train import predict

    anchors = fit_anchors(b.train.obs, b.train.fut, k=20, n_bins=6, seed=seed)
    method = Method("socialways", lambda ws, k, s: predict(model, ws, k=k, seed=s))
    return evaluate_benchmark(b.val, protocols(),
                              lambda r: [method, *baseline_methods(r, sigma_deg=25.0,
                                                                   anchors=anchors)],
                              nll_samples=nll_samples, nll_agents=nll_agents, seed=seed)


def score_weights(weights: Path, bench: str, changes: dict, *, seed: int, nll_samples: int,
                  nll_agents: int) -> pd.DataFrame:
    """``score_on_validation`` of the checkpoint ``weights/<bench>.pt`` with the sampling fields
    ``changes`` (e.g. anchor_mix) set, its kept epoch as best_epoch."""
    import torch

    from crowdkit.prediction.socialways import SocialWaysConfig

    torch.set_num_threads(1)
    st = torch.load(weights / f"{bench}.pt", map_location="cpu", weights_only=True)
    model = resampled(SocialWaysConfig.from_dict(st["config"]), st["model"], changes)
    b = build_benchmark(bench, data_dir=ROOT / "datasets" / "eth_ucy_sgan",  # its training's
                        time=trained_time(weights / f"{bench}.pt"))
    table = score_on_validation(model, b, seed=seed, nll_samples=nll_samples,
                                nll_agents=nll_agents)
    table["best_epoch"], table["train_s"] = int(st["epoch"]), 0.0
    return table


def fold_choice(by_candidate: dict[str, dict[str, pd.DataFrame]]) -> str:
    """Per benchmark, each candidate's per-agent best-of-20 relative to ``anchors_k20`` (the mean
    of ADE / ADE_anchors and FDE / FDE_anchors), averaged over the benchmark's folds (which never
    hold its test sequences), and the candidate with the lowest: a markdown table."""
    ratio: dict[str, dict[str, list[float]]] = {}
    for c, results in by_candidate.items():
        for fold, t in results.items():
            t = t[(t["protocol"] == "socialways") & (t["reduce"] == "best_of_k")
                  & (t["scene"] == "all")].set_index("method")
            r = (t.loc["socialways", ["ade", "fde"]] / t.loc["anchors_k20", ["ade", "fde"]]).mean()
            ratio.setdefault(fold.partition("/-")[0], {}).setdefault(c, []).append(float(r))
    names = list(by_candidate)
    lines = ["| benchmark | folds | " + " | ".join(names) + " | lowest |",
             "|---" * (len(names) + 3) + "|"]
    for bench, per in ratio.items():
        mean = {c: sum(v) / len(v) for c, v in per.items()}
        lines.append(f"| {bench} | {len(per[names[0]])} | "
                     + " | ".join(f"{mean[c]:.3f}" for c in names)
                     + f" | {min(names, key=mean.get)} |")
    return "\n".join(lines)


def speed_profile() -> str:
    """Per place (``PLACES``, all windows of its sequences' all_data files), and for eth also at
    seq_eth's own time base (``time="physical"``): median speed (m/s) at the last observed step
    and at predicted steps 6 and 12, and the median ratio of the last predicted speed to the last
    observed one (walkers above 0.2 m/s): a markdown table."""
    import numpy as np

    from crowdkit.io import read_trajectories
    from crowdkit.prediction import PLACES, build_windows, concat_windows

    data = ROOT / "datasets" / "eth_ucy_sgan"
    places = {place: concat_windows([build_windows(read_trajectories(
        data / "all_data" / f"{q}.txt", format="sgan_txt", scene=q, time="published"), scene=q)
        for q in seqs]) for place, seqs in PLACES.items()}
    places["eth (physical time)"] = build_benchmark("eth", data_dir=data, time="physical").test
    lines = ["| place | windows | observed | step 6 | step 12 | ratio |", "|---" * 6 + "|"]
    for place, ws in places.items():
        path = np.concatenate([ws.obs[:, -2:], ws.fut], axis=1)
        speed = np.linalg.norm(np.diff(path, axis=1), axis=-1) / ws.dt_s  # (N, 1 + n_pred)
        moving = speed[:, 0] > 0.2
        ratio = np.median(speed[moving, -1] / speed[moving, 0])
        lines.append(f"| {place} | {len(ws)} | {np.median(speed[:, 0]):.2f} | "
                     f"{np.median(speed[:, 6]):.2f} | {np.median(speed[:, -1]):.2f} | "
                     f"{ratio:.2f} |")
    return "\n".join(lines)


def frontier(benches: list[str], seed: int) -> str:
    """The spread frontier (module docstring) as a markdown table, one row per alpha."""
    from crowdkit.metrics import ade_fde
    from crowdkit.prediction import constant_velocity

    alphas = (0.0, 0.25, 0.5, 0.75, 1.0)
    best, mean = {}, {}  # (alpha, benchmark) -> ADE/FDE
    for bench in benches:
        b = build_benchmark(bench, data_dir=ROOT / "datasets" / "eth_ucy_sgan")
        cv = constant_velocity(b.val.obs, n_pred=b.val.fut.shape[1])[None]
        anchors = fit_anchors(b.train.obs, b.train.fut, k=20, n_bins=6,
                              seed=seed).predict(b.val.obs)
        for alpha in alphas:
            pred = cv + alpha * (anchors - cv)
            best[alpha, bench] = ade_fde(pred, b.val.fut)
            mean[alpha, bench] = ade_fde(pred, b.val.fut, reduce="mean_of_k")
    header = ["alpha"] + [f"{m} {b}" for m in ("best of 20", "mean of 20") for b in benches]
    lines = ["| " + " | ".join(header) + " |", "|---" * len(header) + "|"]
    for alpha in alphas:
        cells = [f"{m[alpha, b].ade:.3f}/{m[alpha, b].fde:.3f}" for m in (best, mean)
                 for b in benches]
        lines.append(f"| {alpha:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def shown_argv(argv: list[str]) -> list[str]:
    """``argv`` with the --work-dir path shown as DIR (no machine paths in written files)."""
    return ["DIR" if prev == "--work-dir" else "--work-dir=DIR" if arg.startswith("--work-dir=")
            else arg for prev, arg in zip([None, *argv], argv)]


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("candidates", nargs="*")
    ap.add_argument("--frontier", action="store_true",
                    help="print the spread frontier of the anchors and stop")
    ap.add_argument("--speed-profile", action="store_true",
                    help="print each place's speed over the window and stop")
    ap.add_argument("--benchmarks", default=",".join(BENCHMARKS))
    ap.add_argument("--epochs", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=2,
                    help="parallel trainings (one torch thread each)")
    ap.add_argument("--nll-samples", type=int, default=2000)
    ap.add_argument("--nll-agents", type=int, default=300)
    ap.add_argument("--weights", type=Path,
                    help="score DIR/<benchmark>.pt on validation instead of training")
    ap.add_argument("--write", type=Path, help="also write the tables (markdown) to this file")
    ap.add_argument("--docs", action="store_true",
                    help="with --frontier or --speed-profile: write the table into "
                    "docs/prediction.md")
    fold_kind = ap.add_mutually_exclusive_group()
    fold_kind.add_argument("--unseen-place", action="store_true",
                           help="train and score on each benchmark's unseen-place folds")
    fold_kind.add_argument("--test-like", action="store_true",
                           help="train and score on each benchmark's folds like its test "
                           "(crowdkit.prediction.folds_like_test)")
    ap.add_argument("--time", choices=("published", "matched"), default="published",
                    help="time base of the benchmarks and folds (crowdkit.prediction."
                    "build_benchmark); --weights: each checkpoint's own")
    ap.add_argument("--sampling", action="append", default=[],
                    help="field=value,... sampling change also scored on each trained candidate")
    ap.add_argument("--work-dir", type=Path, default=ROOT / "outputs" / "tune_socialways")
    argv = sys.argv[1:] if argv is None else argv
    args = ap.parse_args(argv)
    from joblib import Parallel, delayed

    from pipelines.tracking import git_revision

    revision = git_revision(ROOT)  # at the start: the code that made the numbers
    if args.time != "published" and (args.frontier or args.speed_profile
                                      or args.weights is not None):
        raise SystemExit("--time applies to trained candidates; --weights scores each checkpoint "
                         "at its own time base")

    if args.speed_profile:
        table = speed_profile()
        print(table)
        if args.docs:
            from pipelines.docsection import write_command_section

            write_command_section(ROOT / "docs" / "prediction.md", "speed_profile", table,
                                  about="all windows of each place's sequences, median speeds "
                                  "in m/s", argv=argv)
        return
    benches = args.benchmarks.split(",")
    folds = (folds_like_test if args.test_like else unseen_place_folds if args.unseen_place
             else None)
    if folds is not None:
        benches = [f.name for b in benches
                   for f in folds(build_benchmark(b, data_dir=ROOT / "datasets" / "eth_ucy_sgan"))]
    if args.frontier:
        table = frontier(benches, args.seed)
        print(table)
        if args.docs:
            from pipelines.docsection import write_command_section

            write_command_section(ROOT / "docs" / "prediction.md", "spread_frontier", table,
                                  about="validation splits, ADE/FDE in m", argv=argv)
        return
    nll = {"seed": args.seed, "nll_samples": args.nll_samples, "nll_agents": args.nll_agents}
    if args.weights is not None:
        settings = args.candidates or [""]  # field=value,... of sampling, on the same weights
        jobs = [(f"{args.weights} {c}".strip(), b) for c in settings for b in benches]
        tables = Parallel(n_jobs=args.jobs)(
            delayed(score_weights)(args.weights, b, assignments(c), **nll)
            for c in settings for b in benches)
    else:
        samplings = ["", *args.sampling]
        trained = Parallel(n_jobs=args.jobs)(delayed(run_one)(c, b, epochs=args.epochs,
                                                              work_dir=args.work_dir,
                                                              samplings=samplings,
                                                              time_base=args.time, **nll)
                                             for c in args.candidates for b in benches)
        jobs = [(f"{c} {s}".strip(), b) for c in args.candidates for b in benches
                for s in samplings]
        # the training time is the candidate's (its first scoring), not that of a later
        # re-scoring that found the checkpoint trained
        tables = [t.assign(train_s=ts[0]["train_s"].iloc[0]) for ts in trained for t in ts]
    by_candidate: dict[str, dict[str, pd.DataFrame]] = {}
    for (c, b), t in zip(jobs, tables):
        by_candidate.setdefault(c, {})[b] = t
    trained = "" if args.weights is not None else f"{args.epochs} epochs, "
    where = ("Folds like each benchmark's test" if args.test_like else "Unseen-place folds"
             if args.unseen_place else "Validation splits")
    if args.weights is None and args.time != "published":
        where += f" at the {args.time} time base"
    lines = [f"{where}, {trained}seed {args.seed}, KDE-NLL from {args.nll_samples} "
             f"samples on {args.nll_agents} agents; written by `python "
             f"benchmarks/tune_socialways.py {' '.join(shown_argv(argv))}` (revision "
             f"{revision})."]
    for c, results in by_candidate.items():
        epochs = {b: int(t["best_epoch"].iloc[0]) for b, t in results.items()}
        seconds = {b: float(t["train_s"].iloc[0]) for b, t in results.items()}
        spent = ("" if args.weights is not None
                 else f"; training s: { {b: round(v) for b, v in seconds.items()} }")
        lines += ["", f"## {c} (epoch kept: {epochs}{spent})"]
        for protocol, reduce, _ in MEASURES:
            table = format_cells(benchmark_table(results, protocol=protocol, reduce=reduce),
                                 digits=3)
            lines += ["", f"{reduce} ({protocol} protocol):", "", to_markdown(table)]
        if len(results) > 1:  # the goals count averages over benchmarks
            lines += ["", to_markdown(goals(results).set_index("goal"))]
    if folds is not None:
        lines += ["", "Per-agent best of 20 relative to anchors_k20 (mean of the ADE and FDE "
                  "ratios), averaged over each benchmark's folds:", "", fold_choice(by_candidate)]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.write is not None:
        args.write.write_text(text)

if __name__ == "__main__":
    main()
