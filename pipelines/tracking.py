"""Everything MLflow: one parent run per invocation, one nested run per stage.

The default store is an embedded SQLite file under ``paths.output_dir``; ``mlflow.tracking_uri``
in the config, or the MLFLOW_TRACKING_URI environment variable, points it anywhere else
(a real ``mlflow server`` included). Artifacts of a SQLite store go to
``<output_dir>/mlartifacts`` so that nothing lands in the current working directory.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from collections.abc import Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import mlflow
from mlflow.entities import Metric, Param
from mlflow.tracking import MlflowClient

from crowdkit.errors import CrowdkitError
from pipelines.dag import FIGURES, Stage

MAX_PARAM_CHARS = 500
_SMALL_ARTIFACT_BYTES = 2_000_000
PROBE_TIMEOUT_S = 5.0  # an http(s) tracking server must answer within this, before any stage


class TrackingError(CrowdkitError):
    """An MLflow store that cannot be used: an unreachable server, a corrupt SQLite file."""


def warn(message: str) -> None:
    print(f"warning: {message}", file=sys.stderr)


def check_reachable(uri: str, timeout_s: float = PROBE_TIMEOUT_S) -> None:
    """One request to an http(s) tracking server's ``/health``; TrackingError naming the URI
    when nothing answers within ``timeout_s`` (MLflow's own client retries for minutes)."""
    if not uri.startswith(("http://", "https://")):
        return
    import urllib.error
    import urllib.request

    try:
        urllib.request.urlopen(uri.rstrip("/") + "/health", timeout=timeout_s).close()
    except urllib.error.HTTPError:
        return  # something answers (a server or a proxy without /health)
    except (OSError, ValueError) as exc:  # URLError, refused, timeout, a malformed URI
        reason = getattr(exc, "reason", None) or exc
        raise TrackingError(f"MLflow tracking server {uri} does not answer within {timeout_s:g} s "
                            f"({reason}): start it, or point mlflow.tracking_uri (or "
                            "MLFLOW_TRACKING_URI) at a store that exists") from None


def sqlite_path(uri: str) -> Path | None:
    """The database file of a ``sqlite:///`` URI, else None."""
    if not uri.startswith("sqlite:///"):
        return None
    return Path(uri[len("sqlite:///"):].split("?", 1)[0])


@contextmanager
def _sqlite_init_lock(uri: str):
    db = sqlite_path(uri)
    if db is None:
        yield
        return
    import fcntl

    db.parent.mkdir(parents=True, exist_ok=True)
    with open(db.with_name(db.name + ".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def resolve_tracking_uri(configured: str | None, output_dir: Path) -> str:
    """Config first, then MLFLOW_TRACKING_URI, then ``sqlite:///<output_dir>/mlflow.db``."""
    if configured:
        return str(configured)
    if os.environ.get("MLFLOW_TRACKING_URI"):
        return os.environ["MLFLOW_TRACKING_URI"]
    return f"sqlite:///{Path(output_dir).resolve() / 'mlflow.db'}"


def flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, str]:
    """{"a": {"b": 1}} -> {"a.b": "1"}; values cut to MLflow's safe length."""
    out: dict[str, str] = {}
    for k, v in tree.items():
        name = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(flatten(v, name + "."))
        else:
            out[name] = str(v)[:MAX_PARAM_CHARS]
    return out


def git_revision(root: Path) -> str:
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True,
                             text=True, timeout=5)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                               capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    if rev.returncode != 0:
        return "unknown"
    return rev.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")


def versions() -> dict[str, str]:
    """Versions of Python and the main packages (from their metadata: nothing is imported)."""
    from importlib.metadata import PackageNotFoundError, version

    import crowdkit

    out = {"python": platform.python_version(), "crowdkit": crowdkit.__version__}
    for dist in ("numpy", "pandas", "scipy", "torch", "numba", "mlflow",
                 "hydra-core"):
        try:
            out[dist] = version(dist)
        except PackageNotFoundError:
            out[dist] = "not installed"
    return out


_fresh_stores: dict[Path, int] = {}  # database file -> fresh stores opened on it in this process


def _fresh_uri(db: Path) -> str:
    """A URI of ``db`` that this process has not opened: MLflow keeps one store (and its
    connection) per URI string, which would still point at a deleted file; an equivalent
    spelling of the path opens a fresh store on the new file."""
    n = _fresh_stores[db] = _fresh_stores.get(db, -1) + 1
    return f"sqlite:///{db.parent}/{'./' * n}{db.name}"


class Tracker:
    """Owns the MLflow parent run of one ``pipelines.run`` invocation.

    An unreachable server or a store that cannot be opened is a TrackingError before any stage
    runs. A SQLite store that vanishes while the invocation runs is recreated with a warning
    (the parent run too); a cached stage whose producing run is not in the store logs its
    artifacts again, to its new run.
    """

    def __init__(self, *, tracking_uri: str, experiment: str, artifact_dir: Path):
        self.tracking_uri = tracking_uri
        self.experiment = experiment
        self.artifact_dir = Path(artifact_dir)
        self.db = sqlite_path(tracking_uri)
        check_reachable(tracking_uri)
        mlflow.set_tracking_uri(tracking_uri)
        self._open(tracking_uri if self.db is None or self.db.exists() else _fresh_uri(self.db))
        self.parent_id: str | None = None
        self._parent_record: tuple | None = None
        self._missing_runs = 0  # cached stages whose producing run is not in the store
        self.shared_tags: dict[str, str] = {}

    def _open(self, uri: str) -> None:
        # Parallel sweep jobs share one SQLite file: creating its tables (Alembic migrations)
        # and the experiment must happen once, so they run under an exclusive file lock.
        with _sqlite_init_lock(uri):
            try:
                self.client = MlflowClient(uri)
                self.experiment_id = self._experiment_id()
            except Exception as exc:  # noqa: BLE001 - SQLAlchemy's and MLflow's errors alike
                if self.db is None:
                    raise
                reason = (str(exc).strip().splitlines()[0] if str(exc).strip()
                          else type(exc).__name__)
                raise TrackingError(f"MLflow store {self.db} cannot be opened ({reason}); move "
                                    "the file away to start a new store") from None

    def _reopen_if_vanished(self) -> None:
        """Recreate a SQLite store whose file was deleted since it was opened (and the parent)."""
        if self.db is None or self.db.exists():
            return
        warn(f"MLflow store {self.db} vanished during the run: recreated; the runs logged to it "
             "so far are lost, their figures' report links are dropped")
        self._open(_fresh_uri(self.db))
        if self._parent_record is not None:
            self._create_parent(*self._parent_record)

    def run_exists(self, run_id: str | None) -> bool:
        """Whether ``run_id`` is a run of the current store."""
        if not run_id:
            return False
        try:
            self.client.get_run(run_id)
        except mlflow.exceptions.MlflowException:
            return False
        return True

    def _experiment_id(self) -> str:
        exp = self.client.get_experiment_by_name(self.experiment)
        if exp is not None:
            return exp.experiment_id
        location = None
        if self.tracking_uri.startswith("sqlite:"):
            self.artifact_dir.mkdir(parents=True, exist_ok=True)
            location = self.artifact_dir.resolve().as_uri()
        try:
            return self.client.create_experiment(self.experiment, artifact_location=location)
        except mlflow.exceptions.MlflowException:  # created concurrently by a sweep sibling
            return self.client.get_experiment_by_name(self.experiment).experiment_id

    @contextmanager
    def parent(self, *, run_name: str, tags: Mapping[str, str], params: Mapping[str, str],
               config_yaml: str):
        self._parent_record = (run_name, dict(tags), dict(params), config_yaml)
        self._create_parent(*self._parent_record)
        # Stage runs carry the invocation's key tags too, so the UI filters them directly
        # (tags.stage = "impute" and tags.seed = "0").
        self.shared_tags = {k: str(tags[k]) for k in ("experiment", "seed", "debug", "git_revision")
                            if k in tags}
        status = "FAILED"
        try:
            yield self
            status = "FINISHED"
        except KeyboardInterrupt:
            status = "KILLED"
            raise
        finally:
            self._reopen_if_vanished()
            self.client.set_terminated(self.parent_id, status)

    def _create_parent(self, run_name: str, tags: Mapping[str, str], params: Mapping[str, str],
                       config_yaml: str) -> None:
        run = self.client.create_run(self.experiment_id, run_name=run_name,
                                     tags={"mlflow.runName": run_name, **tags})
        self.parent_id = run.info.run_id
        self._log_batch(self.parent_id, params=params)
        self.client.log_text(self.parent_id, config_yaml, "config.yaml")

    def log_parent_metrics(self, metrics: Mapping[str, float]) -> None:
        self._reopen_if_vanished()
        self._log_batch(self.parent_id, metrics=metrics)

    def log_parent_artifact(self, path: Path, artifact_path: str | None = None) -> None:
        self._reopen_if_vanished()
        self.client.log_artifact(self.parent_id, str(path), artifact_path)

    @contextmanager
    def stage(self, stage: Stage, key: str, *, cached: bool, source_run: str | None = None):
        """A nested run for ``stage``. A cached stage's artifacts stay with ``source_run``, the
        run that produced the entry, unless that run is not in the store (deleted or replaced):
        then they are logged again, to this run. The value's ``artifact_run_id`` says which."""
        self._reopen_if_vanished()
        tags = {
            "mlflow.parentRunId": self.parent_id,
            "mlflow.runName": stage.name,
            "stage": stage.name.split("/")[0],
            "stage_name": stage.name,
            "cache_key": key,
            "cached": str(cached).lower(),
            **self.shared_tags,
            **{k: str(v) for k, v in stage.tags.items()},
        }
        run = self.client.create_run(self.experiment_id, run_name=stage.name, tags=tags)
        handle = _StageRun(self, run.info.run_id, cached=cached, source_run=source_run)
        if cached and not self.run_exists(source_run):
            if not self._missing_runs:  # once per invocation
                warn(f"run {source_run} of cached stage {stage.name} is not in the MLflow store "
                     f"{self.tracking_uri} (deleted or replaced?): the artifacts of such cached "
                     "stages are logged again, to their new runs")
            self._missing_runs += 1
            handle.cached, handle.artifact_run_id = False, handle.run_id
        self._log_batch(handle.run_id, params=flatten(stage.params))
        status = "FAILED"
        try:
            yield handle
            status = "FINISHED"
        except KeyboardInterrupt:
            status = "KILLED"
            raise
        finally:
            self.client.set_terminated(handle.run_id, status)

    def _log_batch(self, run_id: str, *, params: Mapping[str, str] | None = None,
                   metrics: Mapping[str, float] | None = None, step: int = 0) -> None:
        import time

        now = int(time.time() * 1000)
        p = [Param(k, v) for k, v in (params or {}).items()]
        m = [Metric(k, float(v), now, step) for k, v in (metrics or {}).items()]
        for i in range(0, max(len(p), len(m), 1), 100):  # MLflow caps a batch at 100 params
            self.client.log_batch(run_id, metrics=m[i:i + 100], params=p[i:i + 100])


class _StageRun:
    def __init__(self, tracker: Tracker, run_id: str, *, cached: bool, source_run: str | None):
        self.tracker = tracker
        self.run_id = run_id
        self.cached = cached
        self.artifact_run_id = source_run if cached else run_id  # where the figures are

    def log(self, metrics: Mapping[str, float], out_dir: Path) -> None:
        self.tracker._log_batch(self.run_id, metrics=metrics)
        if self.cached:
            return  # artifacts were logged by the run that produced the cache entry
        for path in sorted(Path(out_dir).rglob("*")):
            if not path.is_file() or path.stat().st_size > _SMALL_ARTIFACT_BYTES:
                continue
            rel = path.relative_to(out_dir)
            if rel.parts[0] == FIGURES or path.suffix in {".json", ".csv"}:
                sub = rel.parent.as_posix()
                self.tracker.client.log_artifact(self.run_id, str(path),
                                                 None if sub == "." else sub)

    def log_step(self, name: str, value: float, step: int) -> None:
        self.tracker._log_batch(self.run_id, metrics={name: value}, step=step)


def run_tags(*, experiment: str, datasets: list[str], root: Path, seed: int) -> dict[str, str]:
    return {
        "experiment": experiment,
        "datasets": ",".join(datasets)[:MAX_PARAM_CHARS],
        "git_revision": git_revision(root),
        "seed": str(seed),
        "command": " ".join(sys.argv)[:MAX_PARAM_CHARS],
        **{f"version.{k}": v for k, v in versions().items()},
    }
