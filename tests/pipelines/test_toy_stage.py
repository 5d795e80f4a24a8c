"""The toy stages through pipelines.run in smoke size: curves in MLflow, files, figures, table."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from mlflow.tracking import MlflowClient

from crowdkit.errors import ConfigError
from pipelines.run import run

OVERRIDES = ["+experiment=toy_modes", "+debug=smoke", "toy.variants=[vanilla_gan,infogan]",
             "toy.seeds=[0,1]",
             "experiment_name=test_toy"]


@pytest.fixture
def one_thread():
    import torch

    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


def test_toy_stages_log_curves_and_write_summary(compose, tmp_path, mlflow_uri, one_thread):
    cfg = compose(OVERRIDES)
    assert cfg.toy.iterations == 4  # +debug=smoke
    results = run(cfg)
    names = {f"toy/{v}-seed{s}" for v in ("vanilla_gan", "infogan") for s in (0, 1)}
    assert set(results) == names | {"toy/summary"}

    res = results["toy/infogan-seed1"]
    curves = pd.read_csv(res.out_dir / "curves.csv")
    assert curves["iteration"].tolist() == [0, 2, 4]  # smoke: 4 iterations, scored every 2
    assert {"nn_acc", "emd", "nn_acc_c5", "emd_c5", "loss_g"} <= set(curves.columns)
    assert np.isfinite(curves[["nn_acc", "emd"]].to_numpy()).all()
    assert res.metrics["emd_mean_euclidean_m"] == pytest.approx(curves["emd"].iloc[-1], rel=1e-5)
    with np.load(res.out_dir / "samples.npz") as z:
        assert z["iterations"].tolist() == [2, 4] and z["it4"].shape == (6, 20, 2, 2)

    client = MlflowClient(mlflow_uri)
    history = client.get_metric_history(_run_id(res), "curve.nn_acc")
    assert sorted(m.step for m in history) == [0, 2, 4]
    assert len(client.get_metric_history(_run_id(res), "curve.emd_mean_euclidean_m")) == 3

    summary = results["toy/summary"]
    table = pd.read_csv(summary.out_dir / "final_table.csv").set_index("variant")
    assert set(table.index) == {"vanilla_gan", "infogan"} and table["seeds"].tolist() == [2, 2]
    finals = [results[f"toy/infogan-seed{s}"].metrics["nn_acc"] for s in (0, 1)]
    assert table.at["infogan", "nn_acc_mean"] == pytest.approx(np.mean(finals), rel=1e-5)
    assert summary.metrics["infogan.nn_acc"] == pytest.approx(np.mean(finals), rel=1e-5)
    reports = tmp_path / "out" / "reports" / "figures" / "toy" / "summary"
    for fig in ("fig09_toy_set.png", "fig12_toy_samples.png", "fig13_toy_metrics.png"):
        assert (reports / fig).is_file()

    exp = client.get_experiment_by_name("test_toy")
    parent = [r for r in client.search_runs([exp.experiment_id])
              if "mlflow.parentRunId" not in r.data.tags]
    assert parent[0].data.metrics["infogan.nn_acc"] == pytest.approx(np.mean(finals), rel=1e-5)
    assert "infogan_minus_vanilla.emd_mean_euclidean_m" in parent[0].data.metrics

    again = run(cfg)
    assert all(r.cached for r in again.values())

    # docs/results.md's toy section: the summary's table, from this cache
    from pipelines.results import markdown, toy_summary
    text = markdown(toy_summary(results)[0])
    assert f"| infogan | {round(table.at['infogan', 'nn_acc_mean'], 3)} |" in text
    assert "at iteration 4, mean and standard deviation over 2 seeds" in text


def _run_id(res) -> str:
    import json

    return json.loads((res.out_dir / "manifest.json").read_text())["mlflow_run_id"]


def test_unknown_variant_is_refused_before_running(compose):
    with pytest.raises(ConfigError, match="unknown toy variant"):
        run(compose([*OVERRIDES, "toy.variants=[vanilla_gan,wgan]"]))
