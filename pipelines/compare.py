"""Compare runs: ``python -m pipelines.compare --experiment hermes_impute [--table imputation]``.

Reads an MLflow experiment written by ``pipelines.run`` and prints one table: a row per value
of the ``--by`` keys (default: the ``dataset`` tag of each stage run), a column per metric.
Which runs count (``--all-runs`` switches this off): FINISHED parent runs, optionally narrowed
by ``--tag key=value``; of those, the latest per identity ``IDENTITY_TAGS`` (datasets, seed,
debug: a rerun replaces the earlier one, a sweep keeps one run per point); their nested stage
runs whose ``stage`` tag is the table's stage kind. Several kept runs on one row are averaged
(column ``runs``). A ``--by`` key is looked up in the stage run's tags, its parent's tags, the
stage's params, then the parent's params. Metrics are each run's latest value.
``--all-runs`` lists every stage run of every parent (any status), one row each, with run ids,
start time and status. A new preset is one entry in ``PRESETS``, provided its stages carry the
row keys as tags. Options, and the same rows in the MLflow UI: docs/compare.md.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

import pandas as pd

from crowdkit.errors import CrowdkitError, InputError
from pipelines.config import PROJECT_ROOT

IDENTITY_TAGS = ("datasets", "seed", "debug")
"""Parent-run tags that name "the same run again": the latest FINISHED one of each is kept."""

RUNS = "runs"


@dataclass(frozen=True)
class Preset:
    """One built-in table: stage runs of kind ``stage``, rows ``by``, columns ``metrics``.

    ``stage=None`` takes the kind from ``--stage``; ``metrics=()`` shows every metric found.
    """

    stage: str | None
    metrics: tuple[str, ...] = ()
    by: tuple[str, ...] = ("dataset",)
    description: str = ""


PRESETS: dict[str, Preset] = {
    "imputation": Preset(
        stage="impute",
        metrics=("mse_ours", "mse_pcf", "mse_vanilla_mot", "improvement_ours_over_vanilla",
                 "improvement_pcf_over_vanilla", "robot_frames"),
        description="occupancy-map MSE of ours, PCF and Vanilla-MOT (D4.3 Fig. 23) per dataset"),
    "ingest": Preset(
        stage="ingest",
        metrics=("rows", "agents", "frames", "duration_s", "speed_mean_m_s"),
        description="size, duration and mean speed of each ingested dataset"),
    "stage": Preset(stage=None, description="every metric of the stage kind given by --stage"),
}


# -- where the runs are ---------------------------------------------------------------------

def default_output_dir() -> Path:
    """``paths.output_dir`` of conf/paths/default.yaml: ``<project root>/outputs``."""
    return PROJECT_ROOT / "outputs"


def tracking_uri_for(tracking_uri: str | None = None, *, output_dir: Path | None = None) -> str:
    """The store ``pipelines.run`` writes to: same order as ``pipelines.tracking`` resolves it.

    An embedded SQLite store must already exist: opening a missing one would create an empty
    database and report "no such experiment" for what is really a wrong folder.
    """
    from pipelines.tracking import resolve_tracking_uri

    uri = resolve_tracking_uri(tracking_uri, Path(output_dir or default_output_dir()))
    if uri.startswith("sqlite:///"):
        db = Path(uri[len("sqlite:///"):].split("?", 1)[0])
        if not db.is_file():
            raise InputError(f"no MLflow store at {db}: run `python -m pipelines.run` first, "
                             "or pass --tracking-uri / --output-dir")
    return uri


def _client(tracking_uri: str):
    from mlflow.tracking import MlflowClient

    return MlflowClient(tracking_uri)


def _search_all(client, experiment_id: str) -> list:
    """Every active run of the experiment, newest first (follows MLflow's page tokens)."""
    from mlflow.entities import ViewType

    runs, token = [], None
    while True:
        page = client.search_runs([experiment_id], "", run_view_type=ViewType.ACTIVE_ONLY,
                                  max_results=1000, order_by=["attributes.start_time DESC"],
                                  page_token=token)
        runs.extend(page)
        token = page.token
        if not token:
            return runs


# -- selection ------------------------------------------------------------------------------

def select_parents(parents: Sequence, *, tags: Mapping[str, str] | None = None,
                   all_runs: bool = False) -> list:
    """Parent runs that count: see the module docstring. Input and output newest first."""
    wanted = dict(tags or {})
    chosen = [r for r in parents
              if all(r.data.tags.get(k) == str(v) for k, v in wanted.items())]
    if all_runs:
        return chosen
    latest: dict[tuple[str, ...], object] = {}
    for r in sorted(chosen, key=lambda r: r.info.start_time or 0, reverse=True):
        if r.info.status != "FINISHED":
            continue
        latest.setdefault(tuple(r.data.tags.get(k, "") for k in IDENTITY_TAGS), r)
    return list(latest.values())


def _key_value(key: str, child, parent) -> str:
    for source in (child.data.tags, parent.data.tags, child.data.params, parent.data.params):
        if key in source:
            return str(source[key])
    return ""


def _iso(ms: int | None) -> str:
    if not ms:
        return ""
    return datetime.fromtimestamp(ms / 1000, tz=UTC).isoformat(timespec="seconds")


# -- the table ------------------------------------------------------------------------------

def compare_table(*, experiment: str, table: str = "stage", stage: str | None = None,
                  metrics: Sequence[str] | None = None, by: Sequence[str] | None = None,
                  tags: Mapping[str, str] | None = None, all_runs: bool = False,
                  tracking_uri: str | None = None, output_dir: Path | None = None,
                  client=None) -> pd.DataFrame:
    """One comparison table of an MLflow experiment as a DataFrame.

    Index: the ``by`` keys (plus ``run_id`` with ``all_runs``); columns: ``runs`` (how many
    stage runs were averaged into the row), or ``parent_run_id``, ``start_time``, ``status``
    with ``all_runs``; then one float column per metric, NaN where a run did not log it.
    ``table`` names a preset of ``PRESETS``; ``stage``, ``metrics`` and ``by`` override it.
    ``client`` (an MlflowClient) wins over ``tracking_uri``/``output_dir``.
    """
    if table not in PRESETS:
        raise InputError(f"unknown table '{table}'; known: {sorted(PRESETS)}")
    preset = PRESETS[table]
    stage = stage or preset.stage
    by = tuple(by or preset.by)
    if not by:
        raise InputError("by: name at least one row key (a tag or param, e.g. dataset)")
    if client is None:
        client = _client(tracking_uri_for(tracking_uri, output_dir=output_dir))

    exp = client.get_experiment_by_name(experiment)
    if exp is None:
        known = sorted(e.name for e in client.search_experiments())
        raise InputError(f"no MLflow experiment '{experiment}'; known: {known}")
    runs = _search_all(client, exp.experiment_id)
    parents = [r for r in runs if "mlflow.parentRunId" not in r.data.tags]
    children = [r for r in runs if "mlflow.parentRunId" in r.data.tags]
    kinds = sorted({r.data.tags.get("stage", "") for r in children} - {""})
    if stage is None:
        raise InputError(f"table '{table}' needs a stage kind (--stage); "
                         f"experiment '{experiment}' has {kinds}")

    kept = {r.info.run_id: r for r in select_parents(parents, tags=tags, all_runs=all_runs)}
    if not kept:
        status = "" if all_runs else "FINISHED "
        raise InputError(f"experiment '{experiment}' has no {status}parent runs"
                         + (f" with tags {dict(tags)}" if tags else ""))
    mine = [r for r in children
            if r.data.tags.get("stage") == stage and r.data.tags["mlflow.parentRunId"] in kept]
    if not mine:
        raise InputError(f"no '{stage}' stage runs in the selected runs of '{experiment}'; "
                         f"stage kinds there: {kinds}")

    found = sorted({m for r in mine for m in r.data.metrics})
    if metrics:
        columns = list(metrics)
        absent = [m for m in columns if m not in found]
        if absent:
            raise InputError(f"metrics {absent} are logged by no '{stage}' run; "
                             f"logged: {found}")
    else:
        columns = list(preset.metrics) if preset.metrics else found

    rows = []
    for r in mine:
        parent = kept[r.data.tags["mlflow.parentRunId"]]
        row = {k: _key_value(k, r, parent) for k in by}
        if all_runs:
            row.update(run_id=r.info.run_id, parent_run_id=parent.info.run_id,
                       start_time=_iso(r.info.start_time), status=r.info.status)
        row.update({m: float(r.data.metrics.get(m, math.nan)) for m in columns})
        rows.append(row)
    frame = pd.DataFrame(rows, columns=[*by, *(["run_id", "parent_run_id", "start_time",
                                                  "status"] if all_runs else []), *columns])
    if all_runs:
        return frame.set_index([*by, "run_id"]).sort_index()
    grouped = frame.groupby(list(by), sort=True, dropna=False)
    out = grouped[columns].mean() if columns else grouped.size().to_frame().iloc[:, :0]
    out.insert(0, RUNS, grouped.size().astype("int64"))
    return out


# -- output ---------------------------------------------------------------------------------

def _cell(value, digits: int) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return ""
        return f"{value:.{digits}g}"
    return str(value)


def to_markdown(frame: pd.DataFrame, *, digits: int = 6) -> str:
    """A GitHub markdown table of ``frame`` with its index as leading columns (no tabulate)."""
    flat = frame.reset_index()
    header = [str(c) for c in flat.columns]
    body = [[_cell(v, digits) for v in row] for row in flat.itertuples(index=False)]
    numeric = [pd.api.types.is_numeric_dtype(flat[c]) for c in flat.columns]
    widths = [max([len(h), 3, *(len(row[i]) for row in body)]) for i, h in enumerate(header)]

    def line(cells):
        return "| " + " | ".join(c.rjust(w) if num else c.ljust(w)
                                 for c, w, num in zip(cells, widths, numeric)) + " |"

    rule = "|" + "|".join(("-" * (w + 1) + ":") if num else ("-" * (w + 2))
                          for w, num in zip(widths, numeric)) + "|"
    return "\n".join([line(header), rule, *(line(row) for row in body)]) + "\n"


def write_table(frame: pd.DataFrame, path: Path, *, digits: int = 6) -> Path:
    """``.csv`` (full float precision) or ``.md`` (``digits`` significant digits)."""
    path = Path(path)
    if path.suffix not in (".csv", ".md"):
        raise InputError(f"--out {path}: the file must end in .csv or .md")
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".csv":
        frame.to_csv(path, float_format="%.17g")
    else:
        path.write_text(to_markdown(frame, digits=digits))
    return path


# -- command line ---------------------------------------------------------------------------

def _parse_tags(items: Sequence[str]) -> dict[str, str]:
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise InputError(f"--tag {item!r}: expected key=value")
        out[key] = value
    return out


def _split(text: str | None) -> list[str] | None:
    return [s.strip() for s in text.split(",") if s.strip()] if text else None


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m pipelines.compare",
        description="Tables of the metrics that pipelines.run logged to MLflow.",
        epilog="tables: " + "; ".join(f"{k}: {v.description}" for k, v in PRESETS.items()))
    p.add_argument("--experiment", required=True, help="MLflow experiment (experiment_name)")
    p.add_argument("--table", default="stage", choices=sorted(PRESETS))
    p.add_argument("--stage", help="stage kind (the runs' `stage` tag), e.g. impute")
    p.add_argument("--metrics", help="comma-separated metric columns (default: the preset's)")
    p.add_argument("--by", help="comma-separated row keys: tags or params (default: dataset)")
    p.add_argument("--tag", action="append", default=[], metavar="KEY=VALUE",
                   help="only parent runs with this tag (repeatable), e.g. seed=0")
    p.add_argument("--all-runs", action="store_true",
                   help="every stage run of every parent run, one row each, no averaging")
    p.add_argument("--tracking-uri", help="MLflow store (default: as pipelines.run: "
                   "MLFLOW_TRACKING_URI, else sqlite:///<output dir>/mlflow.db)")
    p.add_argument("--output-dir", type=Path,
                   help="paths.output_dir of the runs (default: outputs/ of the project)")
    p.add_argument("--out", type=Path, help="also write the table to this .csv or .md file")
    p.add_argument("--digits", type=int, default=6, help="significant digits printed")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        frame = compare_table(
            experiment=args.experiment, table=args.table, stage=args.stage,
            metrics=_split(args.metrics), by=_split(args.by), tags=_parse_tags(args.tag),
            all_runs=args.all_runs, tracking_uri=args.tracking_uri, output_dir=args.output_dir)
        print(to_markdown(frame, digits=args.digits), end="")
        if args.out:
            print(f"written: {write_table(frame, args.out, digits=args.digits)}")
    except CrowdkitError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
