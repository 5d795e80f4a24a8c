"""A real ``mlflow server`` (SQLite backend, proxied artifacts) as the pipeline's store
(started and stopped by pipelines.mlflow_server)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import mlflow
import pytest
from mlflow.tracking import MlflowClient

from pipelines.compare import PRESETS, compare_table
from pipelines.mlflow_server import group_alive, start_server, stop_server
from pipelines.run import run

HERMES = "hermes/corridor_unidirectional"
START_TIMEOUT_S = 60.0


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    """A running ``mlflow server``: (url, its folder); stopped, with its workers, afterwards."""
    server_dir = tmp_path_factory.mktemp("server")
    proc, url = start_server(backend_uri=f"sqlite:///{server_dir / 'db.sqlite'}",
                             folder=server_dir, artifacts=server_dir / "artifacts",
                             timeout_s=START_TIMEOUT_S)
    try:
        yield url, server_dir
    finally:
        stop_server(proc)
        mlflow.set_tracking_uri(None)
    assert proc.returncode is not None and not group_alive(proc.pid)


@pytest.fixture
def no_proxy(monkeypatch):
    for var in ("NO_PROXY", "no_proxy"):
        monkeypatch.setenv(var, "127.0.0.1,localhost")


def test_pipeline_runs_against_a_real_mlflow_server(compose, tmp_path, data_dir, server,
                                                    no_proxy):
    url, server_dir = server
    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    shutil.copyfile(data_dir / HERMES / "uo-050-180-180.txt", a)
    shutil.copyfile(data_dir / HERMES / "uo-065-240-240.txt", b)
    cfg = compose([f"mlflow.tracking_uri={url}", "experiment_name=test_server",
                   "pipeline=[ingest]",
                   f"+datasets={{a: {{name: a, format: hermes_txt, path: '{a}', fps: null,"
                   f" unit: null}}, b: {{name: b, format: hermes_txt, path: '{b}', fps: null,"
                   f" unit: null}}}}"])
    results = run(cfg)

    client = MlflowClient(url)
    exp = client.get_experiment_by_name("test_server")
    runs = client.search_runs([exp.experiment_id])
    parents = [r for r in runs if "mlflow.parentRunId" not in r.data.tags]
    children = {r.data.tags["dataset"]: r for r in runs if r not in parents}
    assert len(parents) == 1 and sorted(children) == ["a", "b"]
    assert parents[0].info.status == "FINISHED"
    assert parents[0].data.tags["experiment"] == "test_server"
    assert parents[0].data.tags["datasets"] == "a,b"
    for ds, child in children.items():
        assert child.data.tags["mlflow.parentRunId"] == parents[0].info.run_id
        assert child.data.tags["stage_name"] == f"ingest/{ds}"
        assert child.data.metrics == results[f"ingest/{ds}"].metrics
    assert children["a"].data.metrics["agents"] == 61  # MANIFEST.md: 61 pedestrians

    # artifacts went through the server's proxy into its artifact folder
    figs = [f.path for f in client.list_artifacts(children["a"].info.run_id, "figures")]
    assert figs == ["figures/trajectories.png"]
    assert list((server_dir / "artifacts").rglob("trajectories.png"))
    assert [f.path for f in client.list_artifacts(parents[0].info.run_id)] == ["config.yaml"]

    # and the compare table reads the same numbers over HTTP
    table = compare_table(experiment="test_server", table="ingest", tracking_uri=url)
    for ds, child in children.items():
        for m in PRESETS["ingest"].metrics:
            assert table.loc[ds, m] == child.data.metrics[m]


def test_submitit_sweep_shares_the_server_store(tmp_path, server, no_proxy):
    """The SLURM launcher's code path, through submitit's local executor: 2 challenge jobs."""
    url, _ = server
    env = {k: v for k, v in os.environ.items() if k != "MLFLOW_TRACKING_URI"}
    env.update(NO_PROXY="127.0.0.1,localhost", no_proxy="127.0.0.1,localhost")
    cmd = [sys.executable, "-m", "pipelines.run", "-m", "hydra/launcher=submitit_local",
           "+experiment=umans_challenge", "+debug=smoke", "challenge.seeds=[0],[1]",
           "experiment_name=test_submitit", f"mlflow.tracking_uri={url}",
           f"paths.output_dir={tmp_path / 'out'}", f"paths.reports_dir={tmp_path / 'reports'}"]
    done = subprocess.run(cmd, cwd=Path(__file__).resolve().parents[2], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    client = MlflowClient(url)
    runs = client.search_runs([client.get_experiment_by_name("test_submitit").experiment_id])
    stages = [r for r in runs if r.data.tags.get("stage") == "challenge"]
    assert sorted(r.data.tags["stage_name"] for r in stages) == [
        "challenge/open_facing_s0", "challenge/open_facing_s1"]
    assert all(r.info.status == "FINISHED" and r.data.metrics["episodes"] == 2 for r in stages)
    sweep = [r for r in runs if r.data.tags.get("sweep") == "true"]
    jobs = [r for r in runs if r.data.tags.get("mlflow.parentRunId") == sweep[0].info.run_id]
    assert len(sweep) == 1 and len(jobs) == 2
