"""Entry point: ``python -m pipelines.run +experiment=<name> [key=value ...]``.

``run(cfg)`` is the testable core; ``main`` is the thin Hydra wrapper.
"""

from __future__ import annotations

import sys
from pathlib import Path

import hydra
from omegaconf import DictConfig, OmegaConf

from crowdkit.errors import CrowdkitError
from pipelines import report
from pipelines.config import (
    PROJECT_ROOT,
    name_datasets_after_their_files,
    plain,
    require,
    selected_datasets,
    typed,
)
from pipelines.dag import Runner, Stage, StageResult
from pipelines.headline import MAX_ROWS, Table, metrics_table, result_block
from pipelines.stages import module
from pipelines.sweep import record_failure, sweep_parent_run
from pipelines.tracking import Tracker, check_reachable, flatten, resolve_tracking_uri, run_tags


def stages_by_kind(cfg: DictConfig) -> dict[str, list[Stage]]:
    return {str(kind): module(str(kind)).build(cfg) for kind in require(cfg, "pipeline")}


def build_stages(cfg: DictConfig) -> list[Stage]:
    return [s for stages in stages_by_kind(cfg).values() for s in stages]


def print_plan(runner: Runner, stages: list[Stage]) -> None:
    print(f"{'stage':48s} {'key':22s} status")
    for stage, key, cached in runner.plan(stages):
        print(f"{stage.name:48s} {key or '(after inputs)':22s} {'cached' if cached else 'to run'}")


def dataset_names(cfg: DictConfig) -> list[str]:
    """Datasets an invocation touches, for the run's tags (a stage module may say its own)."""
    names: list[str] = []
    for kind in cfg.pipeline:
        mod = module(str(kind))
        more = (mod.dataset_names(cfg) if hasattr(mod, "dataset_names")
                else [str(d.name) for d in selected_datasets(cfg)])
        names += [n for n in more if n not in names]
    return names


def headline_metrics(cfg: DictConfig, results: dict[str, StageResult]) -> dict[str, float]:
    """Parent-run metrics: each stage module may define ``summarize(cfg, results)``."""
    out: dict[str, float] = {}
    for kind in cfg.pipeline:
        mod = module(str(kind))
        if hasattr(mod, "summarize"):
            out.update(mod.summarize(cfg, results))
    return out


def headline_tables(cfg: DictConfig, results: dict[str, StageResult],
                    by_kind: dict[str, list[Stage]], max_rows: int
                    | None = MAX_ROWS) -> list[Table]:
    """Each stage kind's ``headline`` tables, else its ``summarize`` metrics, else its stages'
    (at most ``max_rows`` metrics per table; None: all)."""
    tables: list[Table] = []
    for kind, stages in by_kind.items():
        mod = module(kind)
        if hasattr(mod, "headline"):
            tables += mod.headline(cfg, results)
            continue
        summary = mod.summarize(cfg, results) if hasattr(mod, "summarize") else {}
        if summary:
            tables.append(metrics_table(kind, summary, max_rows))
        else:
            tables += [metrics_table(s.name, results[s.name].metrics, max_rows) for s in stages
                       if s.name in results and results[s.name].metrics]
    return tables


def run(cfg: DictConfig) -> dict[str, StageResult]:
    typed(cfg, "seed", int)
    typed(cfg, "force", bool)
    dry_run = bool(OmegaConf.select(cfg, "dag.dry_run", default=False))
    output_dir = Path(require(cfg, "paths.output_dir"))
    tracking_uri = resolve_tracking_uri(OmegaConf.select(cfg, "mlflow.tracking_uri"), output_dir)
    if not dry_run:
        check_reachable(tracking_uri)  # before the stages are even built
    name_datasets_after_their_files(cfg)
    by_kind = stages_by_kind(cfg)
    stages = [s for group in by_kind.values() for s in group]
    runner = Runner(Path(require(cfg, "paths.cache_dir")), force=bool(cfg.force))
    if dry_run:
        print_plan(runner, stages)
        return {}

    output_dir.mkdir(parents=True, exist_ok=True)
    tracker = Tracker(
        tracking_uri=tracking_uri,
        experiment=str(require(cfg, "experiment_name")),
        artifact_dir=Path(require(cfg, "paths.artifact_dir")),
    )
    runner.tracker = tracker
    tags = run_tags(experiment=str(cfg.experiment_name), datasets=dataset_names(cfg),
                    root=PROJECT_ROOT, seed=int(cfg.seed))
    if cfg.get("debug"):
        tags["debug"] = str(cfg.debug)
    sweep_run = sweep_parent_run()
    if sweep_run:
        tags["mlflow.parentRunId"] = sweep_run
    with tracker.parent(run_name=str(cfg.experiment_name), tags=tags, params=flatten(plain(cfg)),
                        config_yaml=OmegaConf.to_yaml(cfg, resolve=True)):
        results = runner.run(stages)
        tracker.log_parent_metrics(headline_metrics(cfg, results))
        reports_dir = Path(require(cfg, "paths.reports_dir"))
        figures = report.publish_figures(results, {s.name: s for s in stages},
                                         reports_dir=reports_dir,
                                         experiment_id=tracker.experiment_id,
                                         git_revision=tags["git_revision"],
                                         run_exists=tracker.run_exists)
        if OmegaConf.select(cfg, "report.index", default=False):
            index = report.write_index(results, reports_dir=reports_dir,
                                       title=f"crowdkit: {cfg.experiment_name}",
                                       ui_url=str(cfg.report.ui_url),
                                       experiment_id=tracker.experiment_id)
            tracker.log_parent_artifact(index)
        if OmegaConf.select(cfg, "report.results_md", default=None):
            from pipelines.results import write_cached_sections
            write_cached_sections([f"paths.output_dir={cfg.paths.output_dir}",
                                   f"paths.cache_dir={cfg.paths.cache_dir}"],
                                  Path(cfg.report.results_md))
    n_cached = sum(r.cached for r in results.values())
    print(f"done: {len(results)} stages, {n_cached} cached\n")
    print(result_block(headline_tables(cfg, results, by_kind),
                       figure_dirs=sorted({f.parent for f in figures}),
                       tracking_uri=tracker.tracking_uri,
                       ui_url=str(OmegaConf.select(cfg, "report.ui_url")),
                       experiment=str(cfg.experiment_name)))
    return results


@hydra.main(version_base="1.3", config_path="../conf", config_name="config")
def main(cfg: DictConfig) -> None:
    try:
        run(cfg)
    except CrowdkitError as exc:
        print(f"error: {exc}", file=sys.stderr)
        if (bool(OmegaConf.select(cfg, "sweep.fail_fast", default=False))
                or not record_failure(str(exc))):
            sys.exit(2)


if __name__ == "__main__":
    main()
