"""MLflow failures: an unreachable server and a corrupt store are named at once; a deleted store
is recreated, and no report links to a run it does not hold."""

from __future__ import annotations

import json
import shutil
import sqlite3
import time
from pathlib import Path

import pytest

from pipelines.dag import Stage
from pipelines.run import run
from pipelines.tracking import PROBE_TIMEOUT_S, Tracker, TrackingError

HERMES = "hermes/corridor_unidirectional/uo-050-180-180.txt"


def test_unreachable_server_is_named_within_the_probe_timeout(tmp_path):
    t0 = time.monotonic()
    with pytest.raises(TrackingError, match=r"http://127\.0\.0\.1:1 does not answer"):
        Tracker(tracking_uri="http://127.0.0.1:1", experiment="x", artifact_dir=tmp_path)
    assert time.monotonic() - t0 < 2 * PROBE_TIMEOUT_S


def test_corrupt_sqlite_store_is_named_with_its_path(tmp_path):
    db = tmp_path / "mlflow.db"
    db.write_bytes(bytes(range(256)) * 20)
    with pytest.raises(TrackingError, match=f"MLflow store {db} cannot be opened"):
        Tracker(tracking_uri=f"sqlite:///{db}", experiment="x", artifact_dir=tmp_path)


def test_store_deleted_mid_run_is_recreated_with_its_parent(tmp_path, capsys):
    db = tmp_path / "mlflow.db"
    tracker = Tracker(tracking_uri=f"sqlite:///{db}", experiment="x", artifact_dir=tmp_path / "a")
    stage = Stage("s/one", lambda ctx: {})
    with tracker.parent(run_name="x", tags={"seed": "0"}, params={"a": "1"}, config_yaml="a: 1\n"):
        with tracker.stage(stage, "k1", cached=False) as first:
            first.log({"m": 1.0}, tmp_path)
        db.unlink()
        with tracker.stage(stage, "k2", cached=False) as second:
            second.log({"m": 2.0}, tmp_path)
    assert "vanished during the run: recreated" in capsys.readouterr().err
    with sqlite3.connect(db) as con:  # the new file, as any other process sees it
        assert con.execute("SELECT value FROM metrics WHERE run_uuid = ? AND key = 'm'",
                           (second.run_id,)).fetchall() == [(2.0,)]
        assert (con.execute("SELECT value FROM tags WHERE run_uuid = ? AND key = ?",
                            (second.run_id, "mlflow.parentRunId")).fetchall()
                == [(tracker.parent_id,)])
        assert con.execute("SELECT value FROM params WHERE run_uuid = ? AND key = 'a'",
                           (tracker.parent_id,)).fetchall() == [("1",)]
    assert not tracker.run_exists(first.run_id)


def test_cached_stages_after_a_deleted_store_log_their_figures_again(compose, tmp_path, data_dir,
                                                                    capsys):
    src = tmp_path / "run.txt"
    shutil.copyfile(data_dir / HERMES, src)
    uri = f"sqlite:///{tmp_path / 'own.db'}"
    overrides = [f"dataset.path={src}", "dataset.format=hermes_txt", f"mlflow.tracking_uri={uri}",
                 "experiment_name=test_deleted_store"]
    run(compose(overrides))
    (tmp_path / "own.db").unlink()
    res = run(compose(overrides))["ingest/run"]
    assert res.cached
    assert "is not in the MLflow store" in capsys.readouterr().err
    provenance = json.loads((tmp_path / "out" / "reports" / "figures" / "ingest" / "run" /
                             "trajectories.json").read_text())
    assert provenance["mlflow_run_id"] == res.run_id
    with sqlite3.connect(tmp_path / "own.db") as con:  # the new file, as any other process sees it
        (artifacts,), = con.execute("SELECT artifact_uri FROM runs WHERE run_uuid = ?",
                                    (res.run_id,)).fetchall()
    assert (Path(artifacts.removeprefix("file://")) / "figures" / "trajectories.png").is_file()
