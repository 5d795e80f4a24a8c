"""``python -m pipelines.model_card [--ship] [override ...]``: models/socialways/README.md, written
from the checkpoints and their evaluation (no number typed by hand).

``--ship`` first takes the weights that ``+experiment=eth_socialways`` trained (each benchmark's
train stage, from the cache of that multirun) into models/socialways/<benchmark>.pt, with the
training record of the stage, the git revision and the command. Then the shipped weights are
evaluated by ``+experiment=eth_socialways_pretrained`` (cached stages are reused; the benchmarks
in ``--jobs`` parallel processes, one per core by default) and the README is written: the
training record of every checkpoint and the test tables of crowdkit.prediction.evaluation.
Overrides (``paths.output_dir=...``) go to every run.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from pipelines.compare import to_markdown
from pipelines.config import CONF_DIR, PROJECT_ROOT, shown_overrides

README = "README.md"
MEASURES = (("socialways", "best_of_k",
             "best of 20 per agent (Trajectron++'s and AgentFormer's counting)"),
            ("sgan", "best_of_k_window", "best of 20 per window (Social-GAN's counting)"),
            ("socialways", "mean_of_k",
             "mean of 20 (the mean over the 20 samples, then over agents)"),
            ("socialways", "kde_nll", "KDE-NLL (nats; Trajectron++'s)"))


def compose(overrides: list[str]):
    from hydra import compose as hydra_compose, initialize_config_dir

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return hydra_compose("config", overrides=overrides)


def sampling_overrides(overrides=()) -> dict:
    """The ``prediction.model_overrides`` that ``+experiment=eth_socialways_pretrained`` puts on
    the shipped checkpoints (their sampling fields)."""
    from omegaconf import OmegaConf

    cfg = compose(["+experiment=eth_socialways_pretrained", *overrides])
    return OmegaConf.to_container(cfg.prediction.model_overrides)


def trained_time(checkpoint: Path) -> str:
    """The time base (``prediction.time``) a checkpoint was trained at, from its training record
    (published for checkpoints older than the record's field)."""
    import torch

    st = torch.load(checkpoint, map_location="cpu", weights_only=True)
    return st.get("training", {}).get("time", "published")


def run_benchmark(experiment: str, benchmark: str, overrides: list[str]):
    from pipelines.run import run

    return run(compose([f"+experiment={experiment}", f"prediction.benchmark={benchmark}",
                        *overrides]))


def trained_stage_dir(benchmark: str, overrides: list[str]) -> tuple[Path, str]:
    """(folder, key) of the cached ``train/<benchmark>`` stage of ``+experiment=eth_socialways``
    (nothing is run: the training multirun must have run with the same overrides)."""
    from pipelines.dag import Runner
    from pipelines.run import build_stages

    cfg = compose(["+experiment=eth_socialways", f"prediction.benchmark={benchmark}", *overrides])
    runner = Runner(Path(cfg.paths.cache_dir))
    for stage, key, cached in runner.plan(build_stages(cfg)):
        if stage.name == f"train/{benchmark}":
            if not cached:
                raise SystemExit(f"train/{benchmark} is not in the cache {cfg.paths.cache_dir}: "
                                 "run python -m pipelines.run -m +experiment=eth_socialways ... "
                                 "first")
            return runner.stage_dir(stage, key), key
    raise SystemExit(f"no train/{benchmark} stage (is prediction.pretrained set?)")


def ship(models_dir: Path, overrides: list[str]) -> None:
    """Copy each benchmark's trained best.pt into ``models_dir`` with its provenance (the git
    revision read once, before any file is written: the new weights do not make it dirty)."""
    import torch

    from crowdkit.prediction import BENCHMARKS
    from pipelines.tracking import git_revision

    command = " ".join(["python -m pipelines.run -m +experiment=eth_socialways",
                        "prediction.benchmark=" + ",".join(BENCHMARKS),
                        *shown_overrides(overrides)])
    revision = git_revision(PROJECT_ROOT)
    # all present, or none written
    trained = {bench: trained_stage_dir(bench, overrides) for bench in BENCHMARKS}
    models_dir.mkdir(parents=True, exist_ok=True)
    for bench, (folder, key) in trained.items():
        st = torch.load(folder / "best.pt", map_location="cpu", weights_only=True)
        st["training"] = {**st.get("training", {}), "command": command, "git_revision": revision,
                          "cache_key": key}
        torch.save(st, models_dir / f"{bench}.pt")


def training_table(models_dir: Path) -> pd.DataFrame:
    """One row per checkpoint: its training record (kept epoch, validation best-of-20, budget)."""
    import torch

    from crowdkit.prediction import BENCHMARKS

    rows = []
    for bench in BENCHMARKS:
        st = torch.load(models_dir / f"{bench}.pt", map_location="cpu", weights_only=True)
        t = st.get("training", {})
        c = st["config"]
        rows.append({"benchmark": bench, "epochs": t.get("epochs"),
                     "generator updates": t.get("iterations"), "epoch kept": st.get("epoch"),
                     "anchor_mix": (f"{c.get('anchor_mix', 0.0):g} to "
                                    f"{c.get('anchor_mix_to', 'uniform')}"),
                     "slow_residual": c.get("slow_residual", True),
                     "anchor_neighbours": c.get("anchor_neighbours", 0),
                     "validation best of 20 ADE/FDE (m)": _pair(t.get("val_ade"), t.get("val_fde")),
                     "training time (s)": (None if t.get("train_seconds") is None
                                           else round(t["train_seconds"]))})
    return pd.DataFrame(rows).set_index("benchmark")


def _pair(a, b) -> str:
    return "" if a is None or b is None else f"{a:.2f}/{b:.2f}"


def provenance(models_dir: Path) -> dict:
    """The training record shared by the checkpoints (command, revision, seed, recipe), from
    eth's."""
    import torch

    st = torch.load(models_dir / "eth.pt", map_location="cpu", weights_only=True)
    return {"config": st["config"], **st.get("training", {})}


def card(models_dir: Path, results: dict[str, pd.DataFrame] | None,
         overrides: tuple[str, ...] = ()) -> str:
    """The README text: the checkpoints' records and the evaluation tables (evaluated with the
    Hydra ``overrides``, named in the text; ``results`` None: a note that the test evaluation is
    still to be run)."""
    prov = provenance(models_dir)
    cfg = prov["config"]
    sampling = {**cfg, **sampling_overrides(overrides)}
    lines = [
        "# Social-Ways weights for the five ETH/UCY leave-one-out benchmarks",
        "",
        "Written by `python -m pipelines.model_card` from the checkpoints and their evaluation; do "
        "not edit by hand. `<benchmark>.pt` (eth, hotel, univ, zara1, zara2) is a torch file "
        "`{\"config\", \"model\", \"epoch\", \"training\"}` (the `SocialWaysConfig`, the "
        "state_dict with the anchors the generator refines, the epoch kept, the training record), "
        "loaded by `crowdkit.prediction.train.load_model` with `torch.load(..., "
        "weights_only=True)`. Recipe and protocols: docs/prediction.md.",
        "",
        f"- training command: `{prov.get('command', 'unknown')}` at git revision "
        f"`{prov.get('git_revision', 'unknown')}`, seed {prov.get('seed')}, recipe "
        f"`{prov.get('recipe_name')}`; the epoch kept is the best on the validation split (best of "
        "20 ADE);",
        f"- time base `{prov.get('time', 'published')}`: "
        + ("the published test files; training and validation at the test file's sampling "
           "interval (biwi_eth.txt's samples are 0.667 s apart, read as 0.4 s: for eth the other "
           "sequences are added resampled so, for the others biwi_eth from seq_eth's own 0.4 s "
           "annotation). The published methods below train on the files as they are; "
           "docs/prediction.md, \"ETH's time base\";"
           if prov.get("time") == "matched" else "every file as published;"),
        f"- model: {cfg['encoder_size']}-unit LSTM encoder and decoder, noise {cfg['noise_size']} "
        f"+ code {cfg['code_size']}, attention pooling {'on' if cfg['use_social'] else 'off'}, "
        f"{cfg['anchors']} anchors per speed bin ({cfg['anchor_bins']} bins), anchor head "
        f"`{cfg.get('anchor_head', 'encoder')}` pre-fitted for "
        f"{cfg.get('anchor_prefit_epochs', 0)} passes, batch "
        f"{cfg['batch_size']}, Adam lr G {cfg['lr_g']:g} / D {cfg['lr_d']:g};",
        f"- sampling in the evaluation: `anchor_select` "
        f"`{sampling.get('anchor_select', 'quantile')}`, `slow_anchor_mix` "
        f"{sampling.get('slow_anchor_mix')}, `anchor_mix` and `slow_residual` per benchmark in "
        "the table below (as `anchor_neighbours`, the neighbours the anchor head reads), chosen "
        "on folds like its test at the weights' time base (docs/socialways_folds_matched.md; "
        "eth's `anchor_neighbours` and `slow_residual` in docs/socialways_folds.md, its "
        "`anchor_mix` on its folds at the test file's interval, docs/prediction.md; the "
        "checkpoints' values, changed only by the pretrained experiment's "
        "`prediction.model_overrides`);",
        "- the training time is the stage's own (epochs and validation), one torch thread per "
        "benchmark; the five-benchmark wall time on two cores is measured by "
        "benchmarks/bench_training_budget.py.",
        "",
        to_markdown(training_table(models_dir)),
        "",
    ]
    if results is None:
        lines += ["The test-set evaluation of these weights has not been written yet: "
                  "`python -m pipelines.model_card` runs it and rewrites this file."]
        return "\n".join(lines) + "\n"
    lines += [
        "Test sets, from `"
        + " ".join(["python -m pipelines.run -m +experiment=eth_socialways_pretrained",
                    "prediction.benchmark=eth,hotel,univ,zara1,zara2",
                    *shown_overrides(overrides)])
        + "` (ADE/FDE in m; avg = mean over benchmarks):",
    ]
    for title, table in evaluation_tables(results):
        lines += ["", title, "", to_markdown(table)]
    return "\n".join(lines) + "\n"


def evaluation_tables(results: dict[str, pd.DataFrame]) -> list[tuple[str, pd.DataFrame]]:
    """(title, table) of the test evaluation (``results``: results.csv per benchmark): the four
    measures over benchmarks, the goals, and the published numbers beside ours."""
    from crowdkit.prediction.evaluation import benchmark_table, format_cells, goals, published_table

    tables = []
    for protocol, reduce, title in MEASURES:
        counts = nll_counts(results, protocol) if reduce == "kde_nll" else ""
        tables.append((f"**{title}**, `{protocol}` protocol{counts}:",
                       format_cells(benchmark_table(results, protocol=protocol, reduce=reduce))))
    published = published_table(results).set_index("published")
    numbers = ["published avg", "ours avg"]  # the other columns are text
    published[numbers] = format_cells(published[numbers])
    return tables + [("Goals (crowdkit.prediction.evaluation.goals):",
                      goals(results).set_index("goal")),
                     ("Published numbers beside ours on the same counting (ours: the "
                      "five-benchmark average; our training's time base differs from all of "
                      "theirs, above):", published)]


def nll_counts(results: dict[str, pd.DataFrame], protocol: str) -> str:
    """The samples and agents of Social-Ways' KDE-NLL per benchmark, as results.csv records them."""
    rows = {b: t[(t["protocol"] == protocol) & (t["method"] == "socialways")
                 & (t["reduce"] == "kde_nll") & (t["scene"] == "all")].iloc[0]
            for b, t in results.items()}
    samples = sorted({int(r["samples"]) for r in rows.values()})
    agents = ", ".join(f"{b} {int(r['agents'])}" for b, r in rows.items())
    return (f" ({'/'.join(map(str, samples))} samples per agent, anchors_k20 its 20 members; "
            f"agents of whole test windows: {agents})")


def evaluation(models_dir: Path, benchmark: str, overrides: list[str]) -> pd.DataFrame:
    """results.csv of ``+experiment=eth_socialways_pretrained``'s evaluate stage on
    ``models_dir/<benchmark>.pt`` (run or cached)."""
    weights = f"prediction.pretrained={models_dir.resolve() / f'{benchmark}.pt'}"
    out = run_benchmark("eth_socialways_pretrained", benchmark, [weights, *overrides])
    return pd.read_csv(out[f"evaluate/{benchmark}"].out_dir / "results.csv")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ship", action="store_true",
                        help="copy the trained weights into models/ first")
    parser.add_argument("--models-dir", type=Path, default=PROJECT_ROOT / "models" / "socialways")
    parser.add_argument("--training-only", action="store_true",
                        help="write the checkpoints' records without the test evaluation")
    parser.add_argument("--jobs", type=int, default=-1,
                        help="benchmarks evaluated in parallel (-1: one per core)")
    parser.add_argument("overrides", nargs="*", help="Hydra overrides for every run")
    args = parser.parse_args(argv)
    from crowdkit.prediction import BENCHMARKS

    if compose(["+experiment=eth_socialways_pretrained", *args.overrides]).prediction.time != \
            "matched":
        raise SystemExit("the model card counts the published test files with the shipped "
                         "training time base (prediction.time=matched); the others: "
                         "benchmarks/eth_time_base.py")

    if args.ship:
        ship(args.models_dir, args.overrides)
    results = None
    if not args.training_only:
        from joblib import Parallel, delayed

        tables = Parallel(n_jobs=args.jobs)(
            delayed(evaluation)(args.models_dir, bench, args.overrides) for bench in BENCHMARKS)
        results = dict(zip(BENCHMARKS, tables))
    (args.models_dir / README).write_text(card(args.models_dir, results, tuple(args.overrides)))
    print(f"wrote {args.models_dir / README}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
