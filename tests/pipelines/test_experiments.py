"""Every experiment preset runs end to end in its +debug=smoke size, on the shipped data."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from mlflow.tracking import MlflowClient

from pipelines.config import CONF_DIR
from pipelines.dag import FIGURES, output_hashes
from pipelines.report import _table_html
from pipelines.run import run
from pipelines.stages.challenge import OUTCOME_RATES, RANKING

EXPERIMENTS = sorted(p.stem for p in (CONF_DIR / "experiment").glob("*.yaml"))


@pytest.fixture(scope="module")
def shared_out(tmp_path_factory) -> Path:
    """One output folder for the module, so presets share their ingest cache."""
    return tmp_path_factory.mktemp("experiments")


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_experiment_runs_in_smoke_mode(name, compose, shared_out, mlflow_uri, capsys):
    cfg = compose([f"+experiment={name}", "+debug=smoke"], out=shared_out)
    results = run(cfg)
    assert results, f"{name} ran no stage"
    printed = capsys.readouterr().out.rstrip().splitlines()
    assert printed[-2].startswith("runs:") and any(set(line) == {"-"} for line in printed), \
        f"{name} printed no headline table"
    client = MlflowClient(mlflow_uri)
    exp = client.get_experiment_by_name(cfg.experiment_name)
    runs = client.search_runs([exp.experiment_id], "tags.debug = 'smoke'",
                              order_by=["attributes.start_time DESC"])
    parent = [r for r in runs if "stage" not in r.data.tags][0]  # stage runs carry a stage tag
    assert parent.info.status == "FINISHED"
    assert parent.data.tags["experiment"] == cfg.experiment_name
    assert "config.yaml" in [a.path for a in client.list_artifacts(parent.info.run_id)]


def test_hermes_impute_smoke_compares_three_methods(compose, shared_out):
    cfg = compose(["+experiment=hermes_impute", "+debug=smoke"], out=shared_out)
    res = run(cfg)["impute/hermes_bo_360_090_090"]
    table = pd.read_parquet(res.out_dir / "results.parquet")
    assert set(table["method"]) == {"ours", "pcf", "vanilla_mot"}
    assert table["mse"].ge(0).all() and table["density"].gt(0).all()
    # Vanilla-MOT imputes nothing; ours has one row per hypothesis.
    assert table.loc[table["method"] == "vanilla_mot", "n_imputed"].eq(0).all()
    n_frames = len(table[["robot_id", "frame"]].drop_duplicates())
    # both perception settings (tracked, ground_truth) on the same robot-frames
    assert table["perception"].value_counts().nunique() == 1 and table["perception"].nunique() == 2
    assert (table["method"] == "ours").sum() == 2 * n_frames * cfg.impute.algorithm.n_hypotheses
    assert res.metrics["robot_frames"] == n_frames
    for fig in ("fig23_mse_vs_density.png", "fig24_imputation_frames.png"):
        assert (res.out_dir / "figures" / fig).is_file()


def test_same_seed_same_numbers(compose, shared_out, tmp_path):
    overrides = ["+experiment=hermes_impute", "+debug=smoke"]
    first = run(compose(overrides, out=shared_out))["impute/hermes_bo_360_090_090"]
    again = run(compose([*overrides, "force=true"], out=tmp_path / "fresh"))
    second = again["impute/hermes_bo_360_090_090"]
    assert output_hashes(first.out_dir) == output_hashes(second.out_dir)
    assert json.loads((first.out_dir / "manifest.json").read_text())["metrics"] == second.metrics


def test_hermes_is_more_occluded_than_eth(compose, shared_out):
    cfg = compose(["+experiment=occlusion_severity", "+debug=smoke"], out=shared_out)
    res = run(cfg)
    eth = res["occlusion/eth_univ"].metrics
    hermes = res["occlusion/hermes_bo_360_090_090"].metrics
    assert hermes["fraction_fully_occluded"] > 2 * eth["fraction_fully_occluded"]
    assert hermes["detected_fraction"] < eth["detected_fraction"]


def test_hermes_impute_runs_on_any_hermes_file(compose, data_dir, tmp_path):
    src = tmp_path / "my-corridor-run.txt"
    shutil.copyfile(data_dir / "hermes/corridor_bidirectional/bo-360-050-050.txt", src)
    cfg = compose(["+experiment=hermes_impute", "+debug=smoke", f"dataset.path={src}",
                   "dataset.format=hermes_txt", "dataset.name=my_run"])
    res = run(cfg)["impute/my_run"]
    assert res.metrics["robot_frames"] > 0
    assert res.metrics["mse_vanilla_mot"] > 0


def test_main_job_ends_with_its_mse_table(compose, shared_out, capsys, mlflow_uri):
    cfg = compose(["+experiment=hermes_impute", "+debug=smoke"], out=shared_out)
    res = run(cfg)["impute/hermes_bo_360_090_090"].metrics
    lines = capsys.readouterr().out.rstrip().splitlines()
    runs = next(i for i, line in enumerate(lines) if line.startswith("runs:"))
    assert lines[runs].endswith(f"mlflow ui --backend-store-uri {mlflow_uri}")
    assert lines[runs + 1].startswith("         then open http://")
    figures = next(i for i, line in enumerate(lines) if line.startswith("figures:"))
    assert str(shared_out / "reports" / "figures" / "impute" / "hermes_bo_360_090_090") in \
        "\n".join(lines[figures:runs])
    table = lines[:runs]
    title = max(i for i, line in enumerate(table)
                if line.startswith("impute/hermes_bo_360_090_090"))
    assert f"{int(res['robots'])} robots, {int(res['robot_frames'])} robot-frames" in table[title]
    # one row per setting: "MSE [lo, hi]" of ours, PCF, Vanilla-MOT, then "+x % [lo, hi]" gains
    rows = {line.split()[0]: line.split() for line in table[title + 3:title + 5]}
    assert sorted(rows) == ["ground_truth", "tracked"]
    cells = rows["tracked"]
    assert float(cells[1]) == pytest.approx(res["mse_ours"], rel=1e-3)
    assert float(cells[7]) == pytest.approx(res["mse_vanilla_mot"], rel=1e-3)
    assert float(cells[14]) == pytest.approx(100 * res["improvement_pcf_over_vanilla"], abs=0.06)


def test_challenge_lidar_uses_the_shared_sensor_group(compose, shared_out):
    cfg = compose(["+experiment=umans_challenge", "+debug=smoke", "challenge.lidar_every=10",
                   "challenge.controllers=[straight]", "sensor.n_rays=90",
                   "sensor.range_max_m=5.0"],
                  out=shared_out)
    res = next(r for n, r in run(cfg).items() if n.startswith("challenge/"))
    scans = sorted((res.out_dir / "episodes").glob("*.lidar.npz"))
    assert scans
    with np.load(scans[0]) as z:
        assert z["ranges"].shape[1] == 90 and z["ranges"].max() <= 5.0 + 1e-6
    # the protocol record names every controller's parameters, as run
    proto = json.loads((res.out_dir / "protocol.json").read_text())
    assert proto["controllers"]["straight"] == {
        "class": "crowdkit.challenge.controllers.straight:StraightToGoal", "name": "straight"}
    assert proto["robot"]["max_speed_mps"] == 1.0 and proto["seeds"] == [0]


def test_challenge_ranking_beside_figure_35_lists_every_controller(compose, shared_out):
    cfg = compose(["+experiment=umans_challenge", "+debug=smoke"], out=shared_out)
    res = next(r for n, r in run(cfg).items() if n.startswith("challenge/"))
    rates = pd.read_csv(res.out_dir / OUTCOME_RATES, index_col=0)
    table = pd.read_csv(res.out_dir / FIGURES / RANKING, index_col="controller")
    assert sorted(table.index) == sorted(rates.index) == ["dwa", "straight"]
    assert rates.loc[table.index, "success"].is_monotonic_decreasing  # best success first
    for c in table.index:
        r = rates.loc[c]
        assert table.loc[c, "collision"] == \
            f"{r['collision']:.2f} [{r['collision_lo']:.2f}, {r['collision_hi']:.2f}]"
        assert table.loc[c, "episodes"] == r["n"]
    html = _table_html(res.out_dir / FIGURES / RANKING)
    assert html.count("<tr>") == 1 + len(table) and "<th>obstacle_collision</th>" in html


def _docs_controller(tmp_path):
    """The example controller of docs/challenge.md ("Your own controller"), as module mynav."""
    text = (Path(__file__).resolve().parents[2] / "docs" / "challenge.md").read_text()
    code = text.split("## Your own controller", 1)[1].split("```python\n", 1)[1].split("```", 1)[0]
    assert len(code.strip().splitlines()) <= 30
    (tmp_path / "mynav.py").write_text(code)
    return code


def test_the_docs_controller_runs_through_the_pipeline_and_is_animated(compose, shared_out,
                                                                      tmp_path, monkeypatch):
    from pipelines import report

    _docs_controller(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    cfg = compose(["+experiment=umans_challenge", "+debug=smoke", "challenge.animate=2",
                   "challenge.seeds=[0,1]",
                   "challenge.controllers=[straight,mynav:Yielding]"], out=shared_out)
    results = run(cfg)
    res = next(r for n, r in results.items() if n.startswith("challenge/"))
    assert {"yielding/success_rate", "straight/success_rate"} <= set(res.metrics)
    gifs = sorted(p.name for p in (res.out_dir / FIGURES).glob("anim_*.gif"))
    assert gifs == ["anim_straight_best_1.gif", "anim_straight_worst_1.gif",
                    "anim_yielding_best_1.gif", "anim_yielding_worst_1.gif"]
    reports = tmp_path / "reports"
    report.publish_figures({res.name: res}, {}, reports_dir=reports, experiment_id=None,
                           git_revision="test")
    page = report.write_index({res.name: res}, reports_dir=reports, title="t", ui_url="u",
                              experiment_id=None).read_text()
    assert all(f"{res.name}/{g}" in page for g in gifs)


def test_results_md_is_written_from_the_cache(compose, shared_out, tmp_path, monkeypatch, capsys):
    from pipelines import results as results_md

    cfg = compose(["+experiment=hermes_impute", "+debug=smoke"], out=shared_out)
    res = run(cfg)["impute/hermes_bo_360_090_090"].metrics
    monkeypatch.setitem(results_md.SECTIONS, "imputation",
                        results_md.Section("hermes_impute", "dataset", ("hermes_bo_360_090_090",),
                                           ("+debug=smoke",),
                                           tables=results_md.imputation_diagnostics))
    doc = tmp_path / "results.md"
    extra = [f"paths.output_dir={shared_out}"]
    results_md.write_section("imputation", extra, doc)
    text = doc.read_text()
    assert "python -m pipelines.run -m +experiment=hermes_impute dataset=hermes_bo_360_090_090 " \
           "+debug=smoke" in text and str(shared_out) not in text
    ours = next(line for line in text.splitlines() if line.startswith("| tracked |"))
    assert ours.split(" | ")[1].startswith(f"{res['mse_ours']:.4g} [")
    assert "what each method did" in text
    results_md.write_section("imputation", extra, doc)             # rewritten, not appended
    assert doc.read_text().count("<!-- results.imputation: begin -->") == 1
    # nothing typed: no cache, no table
    with pytest.raises(SystemExit, match="not in the cache"):
        results_md.write_section("imputation", [f"paths.output_dir={tmp_path / 'empty'}"], doc)
    # a run with report.results_md (paper_figures sets it) rewrites the sections it finds cached
    cfg = compose(["+experiment=hermes_impute", "+debug=smoke", f"report.results_md={doc}"],
                  out=shared_out)
    doc.write_text("# Results\n\n<!-- results.imputation: begin -->\nstale\n"
                   "<!-- results.imputation: end -->\n")
    run(cfg)
    out = capsys.readouterr().out
    assert "stale" not in doc.read_text() and "what each method did" in doc.read_text()
    assert "section imputation rewritten from the cache" in out
    assert "section occlusion kept as it is" in out and "results.occlusion" not in doc.read_text()
