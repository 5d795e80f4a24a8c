"""Bad values through the command line: exit status 2, one line on stderr naming a key that
exists in the composed config, no traceback.

The library raises InputError naming its argument or field; pipelines.config turns it into a
ConfigError naming the config key the value came from (conf names are the library's names).
Every case runs through ``python -m pipelines.run``, all of them in one interpreter
(``_cli_cases``), so the suite pays the imports once.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from omegaconf import OmegaConf

ROOT = Path(__file__).resolve().parents[2]
DRY = "dag.dry_run=true"
IMPUTE = "+experiment=hermes_impute"
CHALLENGE = "+experiment=umans_challenge"
WORKERS = 2  # CI's cores

CASES = [  # (overrides, the key the error must name); {tmp}: a scratch folder
    (["pipeline=[ingest,occlusion]", "sensor.n_rays=0", DRY], "sensor.n_rays"),
    ([IMPUTE, "impute.algorithm.n_hypotheses=0", DRY], "impute.algorithm.n_hypotheses"),
    ([IMPUTE, "impute.algorithm.n_hypotheses=2.5", DRY], "impute.algorithm.n_hypotheses"),
    ([IMPUTE, "impute.algorithm.territory.rule=voronoi", DRY], "impute.algorithm.territory.rule"),
    ([IMPUTE, "impute.stop_rule=sometimes", DRY], "impute.stop_rule"),
    ([IMPUTE, "impute.pcf.region=everywhere", DRY], "impute.pcf.region"),
    ([IMPUTE, "impute.max_robots=abc", DRY], "impute.max_robots"),
    ([IMPUTE, "impute.every_s=abc", DRY], "impute.every_s"),
    (["+experiment=tie_patterns", "ties.eps_l_m=-1", DRY], "ties.eps_l_m"),
    (["+experiment=occlusion_severity", "datasets.zara01.format=nosuch", DRY],
     "datasets.zara01.format"),
    (["+experiment=eth_socialways", "+prediction.model_overrides.batch_size=0", DRY],
     "prediction.model_overrides.batch_size"),
    (["+experiment=eth_socialways", "prediction.time=video", DRY], "prediction.time"),
    (["+experiment=eth_socialways", "prediction.split=temporal", "prediction.benchmark=biwi_hotel",
      "prediction.time=physical", DRY], "prediction.time"),
    (["+experiment=toy_modes", "+toy.model.batch_size=0", DRY], "toy.model.batch_size"),
    (["+experiment=toy_modes", "+debug=smoke", "toy.device=tpu"], "toy.device"),
    (["+experiment=toy_modes", "toy.data.noise_deg=[2.0]", DRY], "toy.data.noise_deg"),
    (["+experiment=eth_socialways", "+debug=smoke", "prediction.device=tpu"], "prediction.device"),
    (["pipeline=[ingest,occlusion]", "+debug=smoke", "occlusion.robots=some"], "occlusion.robots"),
    ([CHALLENGE, "challenge.workers=-1", DRY], "challenge.workers"),
    ([CHALLENGE, "challenge.n_seeds=-1", DRY], "challenge.n_seeds"),
    ([CHALLENGE, "challenge.densities=[-1]", DRY], "challenge.densities"),
    ([CHALLENGE, "challenge.controllers=[foo]", DRY], "challenge.controllers"),
    (["dataset.outliers=sometimes", DRY], "dataset.outliers"),
    (["dataset.path=/nonexistent/run.txt", DRY], "dataset.path"),
    (["dataset.path={tmp}", DRY], "dataset.path"),
    (["seed=abc", DRY], "seed"),
    (["+experiment=umans_scenario", "sim.max_steps=abc", DRY], "sim.max_steps"),
    (["paths.output_dir={tmp}/a_file/out", DRY], "paths.output_dir"),
    ([CHALLENGE, "+challenge.crowd_visible=true", DRY], "challenge.crowd_visible"),
    ([CHALLENGE, "challenge.robot.max_speed_mps=0", DRY], "challenge.robot.max_speed_mps"),
    ([CHALLENGE, "challenge.controllers=[nosuch.nav:Planner]", DRY], "challenge.controllers"),
    ([CHALLENGE, "challenge.controllers=[crowdkit.challenge:run_grid]", DRY],
     "challenge.controllers"),
    ([CHALLENGE, "challenge.animate=-1", DRY], "challenge.animate"),
]
OTHER_CASES = [  # (overrides, how the one line starts): stores that cannot be used
    (["mlflow.tracking_uri=http://127.0.0.1:1"],
     "error: MLflow tracking server http://127.0.0.1:1 does not answer within"),
    (["mlflow.tracking_uri=sqlite:///{tmp}/a_file"],
     "error: MLflow store {tmp}/a_file cannot be opened"),
]
ALL = [(o, f"error: config key '{k}': ") for o, k in CASES] + OTHER_CASES


def _compose(overrides):
    from hydra import compose, initialize_config_dir

    from pipelines.config import CONF_DIR

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose("config", overrides=overrides)


def _args(overrides: list[str], tmp: Path) -> list[str]:
    args = [o.format(tmp=tmp) for o in overrides]
    if not any(a.startswith("paths.output_dir=") for a in args):
        args.append(f"paths.output_dir={tmp}/out")
    return [*args, f"paths.reports_dir={tmp}/reports"]


@pytest.fixture(scope="module")
def cli_results(tmp_path_factory) -> tuple[Path, list[dict]]:
    """The scratch folder, and every case of ALL through the command line."""
    tmp = tmp_path_factory.mktemp("cli")
    (tmp / "a_file").write_text("not a folder\n")
    env = {**os.environ, "OMP_NUM_THREADS": "1", "CROWDKIT_PROGRESS": "0"}
    env.pop("MLFLOW_TRACKING_URI", None)
    jobs = []
    for k in range(WORKERS):  # every WORKERS-th case, in parallel interpreters
        cases, results = tmp / f"cases{k}.json", tmp / f"results{k}.json"
        cases.write_text(json.dumps([_args(o, tmp) for o, _ in ALL[k::WORKERS]]))
        jobs.append((results, subprocess.Popen(
            [sys.executable, "-m", "tests.pipelines._cli_cases", str(cases), str(results)],
            cwd=ROOT, env=env)))
    out: list = [None] * len(ALL)
    for k, (results, job) in enumerate(jobs):
        assert job.wait(timeout=600) == 0
        out[k::WORKERS] = json.loads(results.read_text())
    return tmp, out


def _one_line(result: dict) -> str:
    code, stderr = result["code"], result["stderr"]
    assert "Traceback" not in stderr, stderr[-3000:]
    assert code == 2, stderr[-3000:]
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr[-3000:]
    return lines[0]


@pytest.mark.parametrize("i", range(len(CASES)), ids=[k for _, k in CASES])
def test_cli_error_is_one_line_naming_a_key_of_the_composed_config(i, cli_results):
    overrides, key = CASES[i]
    assert _one_line(cli_results[1][i]).startswith(f"error: config key '{key}': ")
    cfg = _compose([o.format(tmp="/tmp") for o in overrides])
    assert OmegaConf.select(cfg, key, default="<absent>") != "<absent>", f"{key} not in the config"


@pytest.mark.parametrize("i", range(len(OTHER_CASES)), ids=[o[-1] for o, _ in OTHER_CASES])
def test_unusable_mlflow_store_is_one_line_naming_it(i, cli_results):
    tmp, results = cli_results
    start = OTHER_CASES[i][1].format(tmp=tmp)
    assert _one_line(results[len(CASES) + i]).startswith(start)
