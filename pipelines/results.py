"""Result tables in docs/results.md, written from the cache, never typed.

    python -m pipelines.results SECTION [SECTION ...] [override ...]   (imputation, occlusion, ...)

A section is a list of jobs (an experiment and its overrides). For each job the stages are
planned as a run would plan them (nothing runs); every stage must be cached, else the command
says which run fills the cache. The section's tables are the stages' own headline tables (the
ones a run prints), in markdown, under the command that filled the cache and the git revision
of this checkout; they replace the section's marked block in docs/results.md.
"""

from __future__ import annotations

import argparse
import functools
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra

from pipelines.config import CONF_DIR, PROJECT_ROOT, shown_overrides
from pipelines.dag import MANIFEST, Runner, StageResult
from pipelines.docsection import replace_section
from pipelines.headline import Table
from pipelines.run import headline_tables, stages_by_kind
from pipelines.tracking import git_revision

RESULTS_MD = PROJECT_ROOT / "docs" / "results.md"


def imputation_diagnostics(results: dict[str, StageResult]) -> list[Table]:
    """Per impute stage and setting, what each method did: the persons the robot does not
    know, the agents ours and PCF place and the share of them within the kernel's half-mass
    radius of such a person (hit rate), communities and unknown ties per robot-frame."""
    from crowdkit.imputation.knowledge import SETTINGS

    keys = ("missing_per_frame", "imputed_per_frame_ours", "imputed_per_frame_pcf",
            "hit_rate_ours", "hit_rate_pcf", "communities_per_frame", "unknown_ties_per_frame")
    tables = []
    for name, res in results.items():
        m = res.metrics
        if name.startswith("perception/"):
            keys_p = ("mota_dontcare", "idf1_dontcare", "id_switches_per_person_dontcare",
                      "mota", "idf1", "detector_recall_visible")
            tables.append(Table(f"{name}: the tracker (CLEAR-MOT, occluded persons don't care, "
                                "then visible only)", keys_p,
                                (tuple(round(m[k], 3) for k in keys_p),)))
            continue
        if not name.startswith("impute/"):
            continue
        rows = tuple((s, *(round(m[f"{s}.{k}"], 3) for k in keys)) for s in SETTINGS
                     if f"{s}.{keys[0]}" in m)
        tables.append(Table(f"{name}: what each method did, per robot-frame",
                            ("setting", "persons unknown to the robot", "ours places",
                             "PCF places", "ours' hit rate", "PCF's hit rate", "communities",
                             "unknown ties"), rows))
    return tables


def by_prefix(results: dict[str, StageResult]) -> list[Table]:
    """Each stage's metrics named ``<row>/<metric>`` or ``<row>.<metric>`` (a controller's, a
    policy's) as one table: a row per prefix, a column per metric."""
    tables = []
    for name, res in results.items():
        cells = {}
        for key, value in res.metrics.items():
            row, sep, metric = key.replace("/", ".", 1).partition(".")
            if sep:
                cells[row, metric] = value
        if not cells:
            continue
        rows, cols = sorted({r for r, _ in cells}), sorted({c for _, c in cells})
        tables.append(Table(name, ("", *cols),
                            tuple((r, *(cells.get((r, c), "") for c in cols)) for r in rows)))
    return tables


def prediction_summary(results: dict[str, StageResult]) -> list[Table]:
    """The model card's test tables (pipelines.model_card) from the evaluate stages of all
    benchmarks: the four measures, the goals, the published numbers beside ours."""
    from pipelines.model_card import evaluation_tables

    evaluated = {name.split("/", 1)[1]: pd.read_csv(res.out_dir / "results.csv")
                 for name, res in results.items() if name.startswith("evaluate/")}
    return [Table(title.removesuffix(":"), (str(t.index.name or ""), *map(str, t.columns)),
                  tuple((i, *row) for i, row in zip(t.index, t.itertuples(index=False))))
            for title, t in evaluation_tables(evaluated)]


def toy_summary(results: dict[str, StageResult]) -> list[Table]:
    """The toy study's final table (toy/summary's final_table.csv): per GAN variant the 1-NN
    two-sample accuracy (0.5 is ideal) and the EMD (toy units) at the last iteration, mean and
    standard deviation over the seeds."""
    t = pd.read_csv(results["toy/summary"].out_dir / "final_table.csv")
    return [Table("toy/summary: 1-NN accuracy (0.5 is ideal) and EMD (toy units) at iteration "
                  f"{t['iteration'].max()}, mean and standard deviation over "
                  f"{t['seeds'].max()} seeds",
                  ("variant", "1-NN accuracy", "sd", "EMD", "sd"),
                  tuple((r.variant, round(r.nn_acc_mean, 3), round(r.nn_acc_std, 3),
                         round(r.emd_mean, 4), round(r.emd_std, 4)) for r in t.itertuples()))]


@dataclass(frozen=True)
class Section:
    """The jobs of a section: ``experiment`` with ``fixed`` overrides, once per value of the
    override ``varied`` (None: one job). Each job shows its stages' headline tables (unless
    ``headline`` is False) and ``tables(results)``; ``summary(results of all jobs)`` follows."""

    experiment: str
    varied: str | None = None
    values: tuple[str, ...] = ()
    fixed: tuple[str, ...] = ()
    tables: Callable | None = None
    headline: bool = True
    summary: Callable | None = None


SECTIONS = {
    "imputation": Section("hermes_impute", "dataset",
                          ("hermes_bo_360_050_050", "hermes_bo_360_090_090",
                           "hermes_bo_360_160_160", "eth_univ"), ("impute.ablation=true",),
                          tables=imputation_diagnostics),
    "occlusion": Section("occlusion_severity"),
    "ties": Section("tie_patterns"),
    "prediction": Section("eth_socialways_pretrained", "prediction.benchmark",
                          ("eth", "hotel", "univ", "zara1", "zara2"), headline=False,
                          summary=prediction_summary),
    "toy": Section("toy_modes", tables=toy_summary, headline=False),
    "simulator": Section("umans_scenario", tables=by_prefix, headline=False),
    "challenge": Section("crowdnav_circle", tables=by_prefix, headline=False),
    "challenge_grid": Section("umans_challenge", tables=by_prefix, headline=False),
}


def markdown(table: Table) -> str:
    """``table`` as a markdown table under its title."""
    def cell(c) -> str:
        return f"{c:.4g}" if isinstance(c, float) else str(c)

    def row(cells) -> str:
        return "| " + " | ".join(cell(c) for c in cells) + " |"
    return "\n".join([f"{table.title}:", "", row(table.header),
                      row(["---"] * len(table.header)), *(row(r) for r in table.rows)])


def cached_results(overrides: list[str]) -> tuple[object, dict[str, StageResult]]:
    """(config, its stages' results from the cache) of one job (SystemExit naming the run to do
    when a stage is not cached)."""
    if GlobalHydra.instance().is_initialized():           # called from a run (paper_figures)
        cfg = compose("config", overrides=overrides)
    else:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose("config", overrides=overrides)
    runner = Runner(Path(cfg.paths.cache_dir))
    results: dict[str, StageResult] = {}
    for stage, key, cached in runner.plan([s for g in stages_by_kind(cfg).values() for s in g]):
        if not cached:
            raise SystemExit(f"{stage.name} is not in the cache {cfg.paths.cache_dir}: run "
                             f"python -m pipelines.run {' '.join(overrides)} first")
        folder = runner.stage_dir(stage, key)
        manifest = json.loads((folder / MANIFEST).read_text())
        results[stage.name] = StageResult(stage.name, key, folder, True, manifest["metrics"], 0.0)
    return cfg, results


def job_tables(cfg, results: dict[str, StageResult], section: Section) -> list[Table]:
    """One job's tables: its last stage kind's headline tables, then ``section.tables``."""
    by_kind = stages_by_kind(cfg)
    shown = {k: v for k, v in by_kind.items() if k == by_kind_shown(cfg)}
    tables = headline_tables(cfg, results, shown, max_rows=None) if section.headline else []
    return tables + (section.tables(results) if section.tables else [])


def by_kind_shown(cfg) -> str:
    """The stage kind whose headline a section shows: the pipeline's last."""
    return str(list(cfg.pipeline)[-1])


@functools.cache
def revision() -> str:
    """This checkout's git revision, read once: the sections written by one command name the
    revision before the first of them changed results.md."""
    return git_revision(PROJECT_ROOT)


def section_text(name: str, extra: list[str]) -> str:
    sec = SECTIONS[name]
    shown = [*sec.fixed, *shown_overrides(extra)]
    jobs = [[f"{sec.varied}={v}"] for v in sec.values] if sec.varied else [[]]
    sweep = ["-m", f"{sec.varied}={','.join(sec.values)}"] if sec.varied else []
    command = " ".join(["python -m pipelines.run", *sweep[:1], f"+experiment={sec.experiment}",
                        *sweep[1:], *shown])
    parts = [f"Made by `{command}`, written by `python -m pipelines.results {name}` at git "
             f"revision {revision()}."]
    every: dict[str, StageResult] = {}
    for job in jobs:
        cfg, results = cached_results([f"+experiment={sec.experiment}", *job, *sec.fixed, *extra])
        every.update(results)
        parts += [markdown(t) for t in job_tables(cfg, results, sec)]
    parts += [markdown(t) for t in (sec.summary(every) if sec.summary else [])]
    return "\n\n".join(parts)


def write_section(name: str, extra: list[str], path: Path = RESULTS_MD) -> str:
    """Replace section ``name``'s marked block of ``path`` (appended if absent)."""
    text = section_text(name, extra)
    if not path.exists():
        path.write_text("# Results\n")
    replace_section(path, f"results.{name}", text, heading=name)
    return text


def write_cached_sections(extra: list[str], path: Path = RESULTS_MD) -> list[str]:
    """Rewrite every section whose jobs are all cached (``extra``: overrides of every job, e.g.
    the paths); print one line per section; the names of the sections written."""
    written = []
    for name in SECTIONS:
        try:
            write_section(name, extra, path)
        except SystemExit as missing:
            print(f"{path.name}: section {name} kept as it is ({missing})")
            continue
        print(f"{path.name}: section {name} rewritten from the cache")
        written.append(name)
    return written


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("words", nargs="+", metavar="SECTION|OVERRIDE",
                    help=f"sections ({', '.join(SECTIONS)}), then Hydra overrides of every job "
                         "(key=value, e.g. paths)")
    ap.add_argument("--out", type=Path, default=RESULTS_MD)
    args = ap.parse_args(argv)
    sections = [w for w in args.words if "=" not in w]
    overrides = [w for w in args.words if "=" in w]
    unknown = [w for w in sections if w not in SECTIONS]
    if unknown or not sections:
        ap.error(f"unknown section {unknown[0]!r}" if unknown else "no section named")
    for name in sections:
        print(write_section(name, overrides, args.out))


if __name__ == "__main__":
    main()
