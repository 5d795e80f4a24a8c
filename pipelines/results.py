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
from pathlib import Path

from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra

from pipelines.config import CONF_DIR, PROJECT_ROOT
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


# section -> (experiment, the sweep's override that varies (None: one job), its values, fixed
#             overrides, tables beyond (or, with the last item False, instead of) the stages'
#             headline ones, whether the headline tables are shown)
SECTIONS = {
    "imputation": ("hermes_impute", "dataset",
                   ["hermes_bo_360_050_050", "hermes_bo_360_090_090", "hermes_bo_360_160_160",
                    "eth_univ"], ["impute.ablation=true"], imputation_diagnostics, True),
    "occlusion": ("occlusion_severity", None, [], [], None, True),
    "ties": ("tie_patterns", None, [], [], None, True),
    "simulator": ("umans_scenario", None, [], [], by_prefix, False),
    "challenge": ("crowdnav_circle", None, [], [], by_prefix, False),
}


def markdown(table: Table) -> str:
    """``table`` as a markdown table under its title."""
    def cell(c) -> str:
        return f"{c:.4g}" if isinstance(c, float) else str(c)

    def row(cells) -> str:
        return "| " + " | ".join(cell(c) for c in cells) + " |"
    return "\n".join([f"{table.title}:", "", row(table.header),
                      row(["---"] * len(table.header)), *(row(r) for r in table.rows)])


def cached_tables(overrides: list[str], extra=None, headline: bool = True) -> list[Table]:
    """The headline tables of one job, from its cached stages (SystemExit naming the run to do
    when a stage is not cached)."""
    if GlobalHydra.instance().is_initialized():           # called from a run (paper_figures)
        cfg = compose("config", overrides=overrides)
    else:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose("config", overrides=overrides)
    by_kind = stages_by_kind(cfg)
    runner = Runner(Path(cfg.paths.cache_dir))
    results: dict[str, StageResult] = {}
    for stage, key, cached in runner.plan([s for g in by_kind.values() for s in g]):
        if not cached:
            raise SystemExit(f"{stage.name} is not in the cache {cfg.paths.cache_dir}: run "
                             f"python -m pipelines.run {' '.join(overrides)} first")
        folder = runner.stage_dir(stage, key)
        manifest = json.loads((folder / MANIFEST).read_text())
        results[stage.name] = StageResult(stage.name, key, folder, True, manifest["metrics"], 0.0)
    shown = {k: v for k, v in by_kind.items() if k == by_kind_shown(cfg)}
    tables = headline_tables(cfg, results, shown, max_rows=None) if headline else []
    return tables + (extra(results) if extra else [])


def by_kind_shown(cfg) -> str:
    """The stage kind whose headline a section shows: the pipeline's last."""
    return str(list(cfg.pipeline)[-1])


@functools.cache
def revision() -> str:
    """This checkout's git revision, read once: the sections written by one command name the
    revision before the first of them changed results.md."""
    return git_revision(PROJECT_ROOT)


def section_text(name: str, extra: list[str]) -> str:
    experiment, varied, values, fixed, tables, headline = SECTIONS[name]
    shown = [*fixed, *(o for o in extra if not o.startswith("paths."))]
    jobs = [[f"{varied}={v}"] for v in values] if varied else [[]]
    sweep = ["-m", f"{varied}={','.join(values)}"] if varied else []
    command = " ".join(["python -m pipelines.run", *sweep[:1], f"+experiment={experiment}",
                        *sweep[1:], *shown])
    parts = [f"Made by `{command}`, written by `python -m pipelines.results {name}` at git "
             f"revision {revision()}."]
    for job in jobs:
        parts += [markdown(t) for t in cached_tables(
            [f"+experiment={experiment}", *job, *fixed, *extra], tables, headline)]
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
