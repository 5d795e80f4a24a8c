"""Hydra multiruns: parallel jobs on one SQLite store, nesting under the sweep, resume, failures."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from mlflow.tracking import MlflowClient

ROOT = Path(__file__).resolve().parents[2]
FILES = ["uo-050-180-180.txt", "uo-065-240-240.txt", "uo-100-300-300.txt", "uo-100-180-180.txt"]


def _copies(tmp_path, data_dir) -> list[str]:
    paths = []
    for name in FILES:
        dst = tmp_path / name
        shutil.copyfile(data_dir / "hermes" / "corridor_unidirectional" / name, dst)
        paths.append(str(dst))
    return paths


def _sweep_cmd(out: Path, uri: str, paths: list[str], *extra: str) -> list[str]:
    return [sys.executable, "-m", "pipelines.run", "-m", f"paths.output_dir={out}",
            f"paths.reports_dir={out / 'reports'}", f"mlflow.tracking_uri={uri}",
            "experiment_name=test_sweep", "dataset.format=hermes_txt",
            f"dataset.path={','.join(paths)}", *extra]


def _env() -> dict[str, str]:
    return {k: v for k, v in os.environ.items() if k != "MLFLOW_TRACKING_URI"}


def test_four_parallel_jobs_log_every_run_under_the_sweep(tmp_path, data_dir):
    uri = f"sqlite:///{tmp_path / 'store.db'}"
    cmd = _sweep_cmd(tmp_path / "out", uri, _copies(tmp_path, data_dir),
                     "hydra/launcher=joblib", "hydra.launcher.n_jobs=4")
    done = subprocess.run(cmd, cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]

    client = MlflowClient(uri)
    runs = client.search_runs([client.get_experiment_by_name("test_sweep").experiment_id])
    sweep = [r for r in runs if r.data.tags.get("sweep") == "true"]
    assert len(sweep) == 1 and sweep[0].info.status == "FINISHED"
    jobs = [r for r in runs if r.data.tags.get("mlflow.parentRunId") == sweep[0].info.run_id]
    stages = [r for r in runs if r.data.tags.get("mlflow.parentRunId") in
              {j.info.run_id for j in jobs}]
    assert len(jobs) == 4 and len(stages) == 4
    assert all(r.info.status == "FINISHED" for r in runs)
    agents = sorted(int(r.data.metrics["agents"]) for r in stages)
    assert agents == [61, 70, 100, 121]  # MANIFEST.md pedestrian counts of the four files


def _entries(out: Path) -> dict[str, dict]:
    """Committed cache entries: {stage/key: output hashes}."""
    found = {}
    for manifest in (out / "cache").rglob("manifest.json"):
        m = json.loads(manifest.read_text())
        found[f"{m['stage']}/{m['key']}"] = m["outputs"]
    return found


def test_killed_sweep_resumes_with_fewer_stage_runs_and_same_results(tmp_path, data_dir):
    paths = _copies(tmp_path, data_dir)
    uri = f"sqlite:///{tmp_path / 'store.db'}"
    ref = subprocess.run(_sweep_cmd(tmp_path / "ref", uri, paths), cwd=ROOT, env=_env(),
                         capture_output=True, text=True, timeout=300)
    assert ref.returncode == 0, ref.stderr[-3000:]

    out = tmp_path / "out"
    proc = subprocess.Popen(_sweep_cmd(out, uri, paths), cwd=ROOT, env=_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    deadline = time.time() + 240
    while len(_entries(out)) < 2 if (out / "cache").exists() else True:
        assert proc.poll() is None, "the sweep ended before it could be interrupted"
        assert time.time() < deadline
        time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert 2 <= len(_entries(out)) < 4

    rerun = subprocess.run(_sweep_cmd(out, uri, paths), cwd=ROOT, env=_env(),
                           capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr[-3000:]
    executed = rerun.stdout.count("[run]")
    assert rerun.stdout.count("[cached]") >= 2 and executed <= 2
    assert _entries(out) == _entries(tmp_path / "ref")


def test_failing_job_is_listed_and_the_sweep_goes_on_unless_fail_fast(tmp_path, data_dir):
    bad = tmp_path / "bad.txt"
    bad.write_bytes(b"1 1 abc 2 3\r\n")
    good = _copies(tmp_path, data_dir)[0]
    uri = f"sqlite:///{tmp_path / 'store.db'}"
    went_on = subprocess.run(_sweep_cmd(tmp_path / "a", uri, [str(bad), good]), cwd=ROOT,
                             env=_env(), capture_output=True, text=True, timeout=300)
    assert went_on.returncode == 1
    assert "failed jobs" in went_on.stderr and f"{bad}:1: non-numeric field" in went_on.stderr
    assert "done: 1 stages" in went_on.stdout  # the good job still ran

    stopped = subprocess.run(_sweep_cmd(tmp_path / "b", uri, [str(bad), good],
                                        "sweep.fail_fast=true"),
                             cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=300)
    assert stopped.returncode == 2 and "done:" not in stopped.stdout
    assert f"error: {bad}:1: non-numeric field" in stopped.stderr
