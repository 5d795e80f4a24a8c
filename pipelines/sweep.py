"""Hydra callbacks: output folders checked before Hydra writes into them, and multirun glue
(one MLflow run per sweep, with every job's run nested under it).

``on_multirun_start`` creates the sweep's run and writes its id to ``<sweep dir>/mlflow_sweep_run``;
each job (any launcher: basic, joblib, submitit) reads it and tags its own parent run with
``mlflow.parentRunId``. A failing job is listed in ``<sweep dir>/failed_jobs.txt``; with
``sweep.fail_fast=true`` the sweep stops at the first failure instead, with that job's error
printed first. A killed sweep rerun with the same command skips every stage already cached.
"""

from __future__ import annotations

import sys
from contextlib import contextmanager
from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from hydra.experimental.callback import Callback
from hydra.types import RunMode
from omegaconf import DictConfig

from pipelines.config import check_output_folders  # also registers the project_root resolver

SWEEP_RUN_FILE = "mlflow_sweep_run"
FAILED_FILE = "failed_jobs.txt"


def _tracker(config: DictConfig):
    from pipelines.tracking import Tracker, resolve_tracking_uri

    return Tracker(tracking_uri=resolve_tracking_uri(config.mlflow.tracking_uri,
                                                     Path(config.paths.output_dir)),
                   experiment=str(config.experiment_name),
                   artifact_dir=Path(config.paths.artifact_dir))


@contextmanager
def _one_line_errors():
    """A CrowdkitError raised in a callback as the command line prints it (not Hydra's trace)."""
    from crowdkit.errors import CrowdkitError

    try:
        yield
    except CrowdkitError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)


class MlflowSweep(Callback):
    def on_run_start(self, config: DictConfig, **kwargs) -> None:
        with _one_line_errors():  # before Hydra creates its run folder under them
            check_output_folders(config)

    def on_multirun_start(self, config: DictConfig, **kwargs) -> None:
        with _one_line_errors():
            check_output_folders(config)
            tracker = _tracker(config)
        sweep_dir = Path(config.hydra.sweep.dir)
        sweep_dir.mkdir(parents=True, exist_ok=True)
        overrides = " ".join(config.hydra.overrides.task)
        run = tracker.client.create_run(tracker.experiment_id, run_name=f"sweep: {overrides}"[:250],
                                        tags={"sweep": "true",
                                              "experiment": str(config.experiment_name),
                                              "overrides": overrides[:5000]})
        (sweep_dir / SWEEP_RUN_FILE).write_text(run.info.run_id)

    def on_multirun_end(self, config: DictConfig, **kwargs) -> None:
        sweep_dir = Path(config.hydra.sweep.dir)
        run_file = sweep_dir / SWEEP_RUN_FILE
        failed = sweep_dir / FAILED_FILE
        if run_file.is_file():
            _tracker(config).client.set_terminated(run_file.read_text().strip(),
                                                   "FAILED" if failed.is_file() else "FINISHED")
        if failed.is_file():
            print(f"sweep finished with failed jobs ({failed}):\n{failed.read_text()}",
                  file=sys.stderr)
            sys.exit(1)


def sweep_parent_run() -> str | None:
    """The sweep's MLflow run id when this process is a multirun job, else None."""
    if not HydraConfig.initialized() or HydraConfig.get().mode != RunMode.MULTIRUN:
        return None
    path = Path(HydraConfig.get().sweep.dir) / SWEEP_RUN_FILE
    return path.read_text().strip() if path.is_file() else None


def record_failure(message: str) -> bool:
    """In a multirun job, note the failure for the sweep; True if the sweep should go on."""
    if not HydraConfig.initialized() or HydraConfig.get().mode != RunMode.MULTIRUN:
        return False
    hc = HydraConfig.get()
    with open(Path(hc.sweep.dir) / FAILED_FILE, "a") as f:
        f.write(f"#{hc.job.num} {hc.job.override_dirname}: {message}\n")
    return True
