"""pipelines.run end to end on small real files: config, cache, bad input, tracking."""

from __future__ import annotations

import shutil

import mlflow
import pytest
from mlflow.tracking import MlflowClient

from crowdkit.errors import ConfigError, CrowdkitError
from pipelines.dag import output_hashes
from pipelines.run import run

HERMES = "hermes/corridor_unidirectional/uo-050-180-180.txt"


def _two_datasets(tmp_path, data_dir):
    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    shutil.copyfile(data_dir / HERMES, a)
    shutil.copyfile(data_dir / "hermes/corridor_unidirectional/uo-065-240-240.txt", b)
    return a, b, [f"+datasets={{a: {{name: a, format: hermes_txt, path: '{a}', fps: null, unit: "
                  f"null}}, b: {{name: b, format: hermes_txt, path: '{b}', fps: null, unit: "
                  f"null}}}}"]


def test_any_file_ingests_through_dataset_path(compose, tmp_path, data_dir, mlflow_uri):
    src = tmp_path / "elsewhere.txt"
    shutil.copyfile(data_dir / HERMES, src)
    cfg = compose([f"dataset.path={src}", "dataset.format=hermes_txt", "dataset.name=mine",
                   "experiment_name=test_any_file"])
    results = run(cfg)
    res = results["ingest/mine"]
    assert res.metrics["agents"] == 61  # MANIFEST.md: uo-050-180-180 has 61 pedestrians
    assert (res.out_dir / "trajectories.parquet").is_file()
    assert (tmp_path / "out" / "reports" / "figures" / "ingest" / "mine"
            / "trajectories.png").is_file()

    client = MlflowClient(mlflow_uri)
    exp = client.get_experiment_by_name("test_any_file")
    runs = client.search_runs([exp.experiment_id])
    parent = [r for r in runs if "mlflow.parentRunId" not in r.data.tags]
    child = [r for r in runs if r.data.tags.get("mlflow.parentRunId") == parent[0].info.run_id]
    assert len(parent) == 1 and len(child) == 1
    assert parent[0].data.tags["experiment"] == "test_any_file"
    assert parent[0].data.params["dataset.format"] == "hermes_txt"
    assert child[0].data.metrics["agents"] == 61
    assert child[0].data.tags["dataset"] == "mine"


def test_dataset_path_without_name_is_named_after_the_file(compose, tmp_path, data_dir, mlflow_uri):
    (tmp_path / "x").mkdir()
    (tmp_path / "y").mkdir()
    a, b = tmp_path / "x" / "myrun.txt", tmp_path / "y" / "myrun.txt"
    shutil.copyfile(data_dir / HERMES, a)
    shutil.copyfile(data_dir / "hermes/corridor_unidirectional/uo-065-240-240.txt", b)
    first = run(compose([f"dataset.path={a}", "dataset.format=hermes_txt",
                         "experiment_name=test_stem"]))
    second = run(compose([f"dataset.path={b}", "dataset.format=hermes_txt",
                          "experiment_name=test_stem"]))
    assert list(first) == ["ingest/myrun"] and list(second) == ["ingest/myrun"]
    assert first["ingest/myrun"].out_dir != second["ingest/myrun"].out_dir  # two cache entries
    client = MlflowClient(mlflow_uri)
    exp = client.get_experiment_by_name("test_stem")
    runs = client.search_runs([exp.experiment_id])
    stage_runs = [r for r in runs if "mlflow.parentRunId" in r.data.tags]
    parents = [r for r in runs if "mlflow.parentRunId" not in r.data.tags]
    assert {r.data.tags["dataset"] for r in stage_runs} == {"myrun"}
    assert {r.data.tags["datasets"] for r in parents} == {"myrun"}
    assert {r.data.params["dataset.name"] for r in parents} == {"myrun"}
    assert len({r.data.tags["dataset_sha256"] for r in stage_runs}) == 2


def test_shipped_dataset_and_explicit_names_are_kept(compose, tmp_path, data_dir):
    from pipelines.config import name_datasets_after_their_files

    cfg = name_datasets_after_their_files(compose(["dataset=eth_univ"]))
    assert cfg.dataset.name == "eth_univ"
    moved = name_datasets_after_their_files(compose([f"dataset.path={tmp_path}/runs/*.txt"]))
    assert moved.dataset.name == "runs"
    mine = name_datasets_after_their_files(compose([f"dataset.path={tmp_path}/a.txt",
                                                    "dataset.name=mine"]))
    assert mine.dataset.name == "mine"


def test_second_run_is_cached_and_one_changed_file_reruns_only_it(compose, tmp_path, data_dir):
    a, b, override = _two_datasets(tmp_path, data_dir)
    cfg = compose(["experiment_name=test_cache", *override])
    first = run(cfg)
    assert sorted(first) == ["ingest/a", "ingest/b"] and not any(r.cached for r in first.values())
    assert all(r.cached for r in run(cfg).values())
    a.write_bytes(b"".join(a.read_bytes().splitlines(keepends=True)[:-100]))
    third = run(cfg)
    assert not third["ingest/a"].cached and third["ingest/b"].cached


def test_dry_run_prints_plan_and_writes_nothing(compose, tmp_path, capsys):
    cfg = compose(["dag.dry_run=true", "experiment_name=test_dry"])
    assert run(cfg) == {}
    out = capsys.readouterr().out
    assert "ingest/hermes_bo_360_090_090" in out and "to run" in out
    assert not (tmp_path / "out" / "cache").exists()


@pytest.mark.parametrize("override, key", [
    ("~dataset.format", "dataset.format"),
    ("~dataset.path", "dataset.path"),
    ("dataset.format=nosuchformat", "dataset.format"),
    ("pipeline=[nosuchstage]", "pipeline"),
])
def test_missing_or_wrong_config_key_is_named(compose, override, key):
    cfg = compose([override, "experiment_name=test_keys"])
    with pytest.raises(ConfigError) as err:
        run(cfg)
    assert err.value.key == key


def test_bad_file_leaves_no_output_and_keeps_earlier_entries(compose, tmp_path, data_dir):
    a, b, override = _two_datasets(tmp_path, data_dir)
    cfg = compose(["experiment_name=test_bad", *override])
    good = run(cfg)
    before = {k: output_hashes(r.out_dir) for k, r in good.items()}
    lines = b.read_bytes().splitlines(keepends=True)
    lines[10] = b"11 57 abc 774.009 183.02\r\n"
    b.write_bytes(b"".join(lines))
    with pytest.raises(CrowdkitError) as err:
        run(cfg)
    assert str(b) in str(err.value) and ":11" in str(err.value)
    entries = [p.name for p in (tmp_path / "out" / "cache" / "ingest" / "b").iterdir()]
    assert entries == [good["ingest/b"].key]  # only the old, valid entry; no new one
    assert {k: output_hashes(r.out_dir) for k, r in good.items()} == before


def test_output_dir_moves_cache_and_default_store(tmp_path, data_dir, monkeypatch):
    from hydra import compose as hydra_compose, initialize_config_dir

    from pipelines.config import CONF_DIR

    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    out = tmp_path / "moved"
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = hydra_compose("config", overrides=[
            f"paths.output_dir={out}", f"paths.reports_dir={out}/reports",
            f"dataset.path={data_dir / HERMES}", "dataset.name=moved",
            "experiment_name=test_moved"])
    run(cfg)
    assert (out / "mlflow.db").is_file()
    assert any((out / "cache" / "ingest" / "moved").iterdir())
    mlflow.set_tracking_uri(None)


def test_smoke_run_writes_its_figures_under_its_output_dir_not_into_reports(tmp_path, data_dir,
                                                                            mlflow_uri):
    from hydra import compose, initialize_config_dir

    from pipelines.config import CONF_DIR, PROJECT_ROOT

    committed = PROJECT_ROOT / "reports"
    before = {p: p.stat().st_mtime_ns for p in committed.rglob("*")}
    src = tmp_path / "run.txt"
    shutil.copyfile(data_dir / HERMES, src)
    out = tmp_path / "out"
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose("config", overrides=[  # paths.reports_dir not given
            f"paths.output_dir={out}", f"mlflow.tracking_uri={mlflow_uri}", "+debug=smoke",
            f"dataset.path={src}", "dataset.format=hermes_txt", "dataset.name=smoke_check"])
    try:
        run(cfg)
    finally:
        after = {p: p.stat().st_mtime_ns for p in committed.rglob("*")}
        for p in sorted(set(after) - set(before), reverse=True):  # leave the repository clean
            p.unlink() if p.is_file() else p.rmdir()
    assert after == before
    assert (out / "reports" / "figures" / "ingest" / "smoke_check" / "trajectories.png").is_file()


@pytest.mark.parametrize("pipeline", ["[ingest,occlusion]", "[ingest,perception]", "[ingest,ties]"])
def test_a_recording_too_small_for_a_stage_is_named_before_it_runs(compose, tmp_path, data_dir,
                                                                  pipeline):
    from crowdkit.errors import InputError

    src = tmp_path / "lone.txt"  # one pedestrian, three samples
    src.write_bytes(b"".join((data_dir / HERMES).read_bytes().splitlines(keepends=True)[:3]))
    with pytest.raises(InputError, match=f"{src}: 3 rows of 1 agents; .* needs at least 2 agents"):
        run(compose([f"pipeline={pipeline}", f"dataset.path={src}", "dataset.format=hermes_txt",
                     "+debug=smoke"]))
