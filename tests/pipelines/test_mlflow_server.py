"""A real ``mlflow server`` (SQLite backend, proxied artifacts) as the pipeline's store.

The server runs in its own process group so that stopping it also stops the uvicorn worker it
spawns. Its job-execution runner (a dozen huey consumers, unused here) is switched off with
MLFLOW_SERVER_ENABLE_JOB_EXECUTION=false: it doubles the start-up time.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import mlflow
import pytest
from mlflow.tracking import MlflowClient

from pipelines.compare import PRESETS, compare_table
from pipelines.run import run

HERMES = "hermes/corridor_unidirectional"
START_TIMEOUT_S = 60.0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _healthy(url: str) -> bool:
    opener = urllib.request.build_opener(urllib.request.ProxyHandler({}))  # never via a proxy
    try:
        with opener.open(f"{url}/health", timeout=2) as resp:
            return resp.status == 200
    except OSError:
        return False


def _group_alive(pgid: int) -> bool:
    """Whether any non-zombie process is left in the process group."""
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            return True
    return False


def _stop(proc: subprocess.Popen) -> None:
    for sig, wait_s in ((signal.SIGTERM, 15.0), (signal.SIGKILL, 5.0)):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            pass
        deadline = time.monotonic() + wait_s
        while time.monotonic() < deadline:
            proc.poll()
            if proc.returncode is not None and not _group_alive(proc.pid):
                return
            time.sleep(0.1)


def _start_server(tmp: Path, port: int) -> subprocess.Popen:
    env = {k: v for k, v in os.environ.items() if k != "MLFLOW_TRACKING_URI"}
    env["MLFLOW_SERVER_ENABLE_JOB_EXECUTION"] = "false"
    cmd = [sys.executable, "-m", "mlflow", "server", "--host", "127.0.0.1", "--port", str(port),
           "--workers", "1", "--backend-store-uri", f"sqlite:///{tmp / 'db.sqlite'}",
           "--artifacts-destination", str(tmp / "artifacts")]
    log = open(tmp / "server.log", "w")
    try:
        return subprocess.Popen(cmd, cwd=tmp, env=env, stdout=log, stderr=subprocess.STDOUT,
                                start_new_session=True)
    finally:
        log.close()  # the child holds its own copy


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    """A running ``mlflow server``: (url, its folder); stopped, with its workers, afterwards."""
    server_dir = tmp_path_factory.mktemp("server")
    port = _free_port()
    url = f"http://127.0.0.1:{port}"
    proc = _start_server(server_dir, port)
    try:
        deadline = time.monotonic() + START_TIMEOUT_S
        while not _healthy(url):
            assert proc.poll() is None, (server_dir / "server.log").read_text()[-3000:]
            assert time.monotonic() < deadline, "mlflow server did not answer /health in time"
            time.sleep(0.3)
        yield url, server_dir
    finally:
        _stop(proc)
        mlflow.set_tracking_uri(None)
    assert proc.returncode is not None and not _group_alive(proc.pid)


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
