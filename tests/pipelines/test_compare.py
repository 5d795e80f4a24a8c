"""pipelines.compare: its tables hold exactly the metrics stored in MLflow.

Two kinds of store: one written by a real ``pipelines.run`` on two shipped HERMES files, and
one built by hand with MlflowClient (start times and statuses chosen) for the run selection.
"""

from __future__ import annotations

import math
import shutil

import pandas as pd
import pytest
from mlflow.tracking import MlflowClient

from crowdkit.errors import InputError
from pipelines.compare import PRESETS, compare_table, main, to_markdown
from pipelines.run import run

HERMES = "hermes/corridor_unidirectional"


def _two_datasets(tmp_path, data_dir):
    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    shutil.copyfile(data_dir / HERMES / "uo-050-180-180.txt", a)
    shutil.copyfile(data_dir / HERMES / "uo-065-240-240.txt", b)
    return a, [f"+datasets={{a: {{name: a, format: hermes_txt, path: '{a}', fps: null, unit: "
               f"null}}, b: {{name: b, format: hermes_txt, path: '{b}', fps: null, unit: null}}}}"]


def _stage_metrics(client, experiment: str, parent_id: str) -> dict[str, dict[str, float]]:
    """{dataset: metrics} of the nested runs of one parent, read straight from MLflow."""
    exp = client.get_experiment_by_name(experiment)
    runs = client.search_runs([exp.experiment_id],
                              f"tags.mlflow.parentRunId = '{parent_id}'")
    return {r.data.tags["dataset"]: dict(r.data.metrics) for r in runs}


def _latest_parent(client, experiment: str) -> str:
    exp = client.get_experiment_by_name(experiment)
    runs = client.search_runs([exp.experiment_id], order_by=["attributes.start_time DESC"])
    return next(r.info.run_id for r in runs if "mlflow.parentRunId" not in r.data.tags)


def test_ingest_table_equals_mlflow_and_stage_results(compose, tmp_path, data_dir, mlflow_uri):
    a, override = _two_datasets(tmp_path, data_dir)
    cfg = compose(["experiment_name=test_compare_ingest", "pipeline=[ingest]", *override])
    results = run(cfg)
    client = MlflowClient(mlflow_uri)
    stored = _stage_metrics(client, "test_compare_ingest",
                            _latest_parent(client, "test_compare_ingest"))

    table = compare_table(experiment="test_compare_ingest", table="ingest",
                          tracking_uri=mlflow_uri)
    assert list(table.index) == ["a", "b"] and table.index.name == "dataset"
    assert list(table.columns) == ["runs", *PRESETS["ingest"].metrics]
    assert table["runs"].tolist() == [1, 1]
    for ds in ("a", "b"):
        for m in PRESETS["ingest"].metrics:
            assert table.loc[ds, m] == stored[ds][m] == results[f"ingest/{ds}"].metrics[m]
    assert table.loc["a", "agents"] == 61  # MANIFEST.md: uo-050-180-180 has 61 pedestrians

    # the generic table: every metric the stage logged, as columns in name order
    generic = compare_table(experiment="test_compare_ingest", stage="ingest",
                            tracking_uri=mlflow_uri)
    assert list(generic.columns) == ["runs", *sorted(results["ingest/a"].metrics)]
    for ds in ("a", "b"):
        assert generic.loc[ds].drop("runs").to_dict() == stored[ds]

    # a rerun on a shortened file a: the table shows the latest run only, a's new numbers
    a.write_bytes(b"".join(a.read_bytes().splitlines(keepends=True)[:-200]))
    again = run(cfg)
    assert not again["ingest/a"].cached and again["ingest/b"].cached
    latest = compare_table(experiment="test_compare_ingest", table="ingest",
                           tracking_uri=mlflow_uri)
    assert latest["runs"].tolist() == [1, 1]
    assert latest.loc["a", "rows"] == again["ingest/a"].metrics["rows"] < table.loc["a", "rows"]
    assert latest.loc["b"].equals(table.loc["b"])
    every = compare_table(experiment="test_compare_ingest", table="ingest", all_runs=True,
                          tracking_uri=mlflow_uri)
    assert len(every) == 4 and set(every["status"]) == {"FINISHED"}
    assert sorted(every.loc["a", "rows"]) == sorted([latest.loc["a", "rows"],
                                                      table.loc["a", "rows"]])


# -- run selection on a hand-built store ----------------------------------------------------

def _parent(client, exp_id, *, start_ms, status, seed, children):
    run = client.create_run(exp_id, start_time=start_ms,
                            tags={"experiment": "x", "datasets": "d1,d2", "seed": str(seed)})
    for dataset, metrics in children.items():
        child = client.create_run(exp_id, start_time=start_ms + 1, tags={
            "mlflow.parentRunId": run.info.run_id, "stage": "impute",
            "stage_name": f"impute/{dataset}", "dataset": dataset})
        for k, v in metrics.items():
            client.log_metric(child.info.run_id, k, v, timestamp=start_ms + 2)
        client.set_terminated(child.info.run_id, status, end_time=start_ms + 3)
    client.set_terminated(run.info.run_id, status, end_time=start_ms + 4)
    return run.info.run_id


@pytest.fixture
def hand_store(mlflow_uri):
    """Experiment test_compare_select: seed 0 run three times (the last one failed), seed 1 once."""
    client = MlflowClient(mlflow_uri)
    name = "test_compare_select"
    if client.get_experiment_by_name(name) is None:
        exp_id = client.create_experiment(name)
        m = lambda ours, robot_frames=4.0: {"mse_ours": ours, "mse_pcf": 2 * ours,  # noqa: E731
                                            "mse_vanilla_mot": 3 * ours,
                                            "robot_frames": robot_frames}
        _parent(client, exp_id, start_ms=1_000, status="FINISHED", seed=0,
                children={"d1": m(1.0), "d2": m(10.0)})
        _parent(client, exp_id, start_ms=2_000, status="FINISHED", seed=0,
                children={"d1": m(2.0), "d2": {"robot_frames": 0.0}})
        _parent(client, exp_id, start_ms=3_000, status="FAILED", seed=0,
                children={"d1": m(99.0)})
        _parent(client, exp_id, start_ms=1_500, status="FINISHED", seed=1,
                children={"d1": m(4.0), "d2": m(20.0)})
    return name


def test_latest_finished_run_per_seed_averaged_per_dataset(hand_store, mlflow_uri):
    t = compare_table(experiment=hand_store, table="imputation", tracking_uri=mlflow_uri)
    assert list(t.index) == ["d1", "d2"]
    # d1: seed 0's latest FINISHED run (2.0; the FAILED 99 and the older 1.0 are out), seed 1: 4.0
    assert t.loc["d1", "runs"] == 2 and t.loc["d1", "mse_ours"] == pytest.approx(3.0)
    assert t.loc["d1", "mse_vanilla_mot"] == pytest.approx(9.0)
    # d2: seed 0's latest run logged no MSE (no robot frame): the mean skips it
    assert t.loc["d2", "mse_ours"] == 20.0 and t.loc["d2", "robot_frames"] == 2.0
    assert math.isnan(t.loc["d1", "improvement_ours_over_vanilla"])  # logged by no run

    per_seed = compare_table(experiment=hand_store, table="imputation", by=["dataset", "seed"],
                             tracking_uri=mlflow_uri)
    assert per_seed.loc[("d1", "0"), "mse_ours"] == 2.0
    assert per_seed.loc[("d1", "1"), "mse_ours"] == 4.0
    assert math.isnan(per_seed.loc[("d2", "0"), "mse_ours"])

    only_seed0 = compare_table(experiment=hand_store, table="imputation", tags={"seed": "0"},
                               metrics=["mse_ours"], tracking_uri=mlflow_uri)
    assert list(only_seed0.columns) == ["runs", "mse_ours"]
    assert only_seed0.loc["d1", "mse_ours"] == 2.0 and only_seed0.loc["d1", "runs"] == 1

    every = compare_table(experiment=hand_store, table="imputation", all_runs=True,
                          tracking_uri=mlflow_uri)
    assert sorted(every.loc["d1", "mse_ours"]) == [1.0, 2.0, 4.0, 99.0]
    assert sorted(every["status"]) == ["FAILED"] + ["FINISHED"] * 6


def test_cli_prints_markdown_and_writes_csv_equal_to_the_table(hand_store, mlflow_uri,
                                                                tmp_path, capsys):
    out = tmp_path / "t.csv"
    assert main(["--experiment", hand_store, "--table", "imputation", "--by", "dataset,seed",
                 "--tracking-uri", mlflow_uri, "--out", str(out)]) == 0
    printed = capsys.readouterr().out.splitlines()
    assert printed[0].split("|")[1:4] == [" dataset ", " seed ", " runs "]
    assert printed[2].startswith("| d1      | 0    |    1 |        2 |       4 |")
    back = pd.read_csv(out, index_col=[0, 1], dtype={"seed": str})
    table = compare_table(experiment=hand_store, table="imputation", by=["dataset", "seed"],
                          tracking_uri=mlflow_uri)
    pd.testing.assert_frame_equal(back, table, check_dtype=False)

    md = tmp_path / "t.md"
    assert main(["--experiment", hand_store, "--table", "imputation", "--metrics", "mse_pcf",
                 "--tracking-uri", mlflow_uri, "--out", str(md), "--digits", "3"]) == 0
    assert md.read_text().splitlines()[2] == "| d1      |    2 |       6 |"


def test_markdown_rounds_to_significant_digits_and_blanks_nan():
    frame = pd.DataFrame({"runs": [1, 2], "mse": [0.123456789, math.nan]},
                         index=pd.Index(["eth", "hermes"], name="dataset"))
    assert to_markdown(frame, digits=3).splitlines() == [
        "| dataset | runs |   mse |",
        "|---------|-----:|------:|",
        "| eth     |    1 | 0.123 |",
        "| hermes  |    2 |       |",
    ]


def test_bad_requests_name_what_to_fix(hand_store, mlflow_uri, tmp_path, capsys, monkeypatch):
    with pytest.raises(InputError, match="no MLflow experiment 'nope'"):
        compare_table(experiment="nope", tracking_uri=mlflow_uri)
    with pytest.raises(InputError, match=r"needs a stage kind.*\['impute'\]"):
        compare_table(experiment=hand_store, tracking_uri=mlflow_uri)
    with pytest.raises(InputError, match=r"no 'ingest' stage runs.*\['impute'\]"):
        compare_table(experiment=hand_store, table="ingest", tracking_uri=mlflow_uri)
    with pytest.raises(InputError, match=r"\['ade'\] are logged by no 'impute' run"):
        compare_table(experiment=hand_store, stage="impute", metrics=["ade"],
                      tracking_uri=mlflow_uri)
    with pytest.raises(InputError, match="no FINISHED parent runs with tags"):
        compare_table(experiment=hand_store, stage="impute", tags={"seed": "7"},
                      tracking_uri=mlflow_uri)
    # a missing default store is reported, not created empty
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    missing = tmp_path / "no_outputs"
    assert main(["--experiment", "x", "--output-dir", str(missing)]) == 2
    assert "no MLflow store at" in capsys.readouterr().err
    assert not missing.exists()
