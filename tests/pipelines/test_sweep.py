"""A Hydra multirun with the joblib launcher: 4 parallel jobs, one SQLite store, nothing lost."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from mlflow.tracking import MlflowClient

ROOT = Path(__file__).resolve().parents[2]
FILES = ["uo-050-180-180.txt", "uo-065-240-240.txt", "uo-100-300-300.txt", "uo-100-180-180.txt"]


def test_four_parallel_jobs_log_every_run_and_metric(tmp_path, data_dir):
    paths = []
    for name in FILES:
        dst = tmp_path / name
        shutil.copyfile(data_dir / "hermes" / "corridor_unidirectional" / name, dst)
        paths.append(str(dst))
    uri = f"sqlite:///{tmp_path / 'store.db'}"
    env = {k: v for k, v in os.environ.items() if k != "MLFLOW_TRACKING_URI"}
    cmd = [sys.executable, "-m", "pipelines.run", "-m", "hydra/launcher=joblib",
           "hydra.launcher.n_jobs=4", f"paths.output_dir={tmp_path / 'out'}",
           f"paths.reports_dir={tmp_path / 'reports'}", f"mlflow.tracking_uri={uri}",
           "experiment_name=test_sweep", "dataset.format=hermes_txt",
           f"dataset.path={','.join(paths)}"]
    done = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]

    client = MlflowClient(uri)
    exp = client.get_experiment_by_name("test_sweep")
    runs = client.search_runs([exp.experiment_id])
    parents = [r for r in runs if "mlflow.parentRunId" not in r.data.tags]
    children = [r for r in runs if "mlflow.parentRunId" in r.data.tags]
    assert len(parents) == 4 and len(children) == 4
    assert all(r.info.status == "FINISHED" for r in runs)
    agents = sorted(int(r.data.metrics["agents"]) for r in children)
    assert agents == [61, 70, 100, 121]  # MANIFEST.md pedestrian counts of the four files
