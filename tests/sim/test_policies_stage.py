"""The Figure 27 stage: whole trajectories per policy and the behaviour table beside them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pipelines.dag import FIGURES, StageContext
from pipelines.report import _table_html
from pipelines.stages.simulate import build, run_policies

SCENARIOS = Path(__file__).resolve().parents[2] / "crowdkit" / "sim" / "scenarios"

POLICIES = ["Dutra", "ORCA", "SocialForces"]


@pytest.mark.parametrize("umans_bugs", [True, False])
def test_policies_stage_writes_behaviour_table_and_metrics(tmp_path, umans_bugs):
    files = tuple(SCENARIOS / f"1to1-180Degrees-{p}.xml" for p in POLICIES)
    ctx = StageContext(name="policies/1to1-180Degrees", out_dir=tmp_path, input_dirs={},
                       files=files,
                       params={"base": "1to1-180Degrees", "policies": POLICIES, "seed": 0,
                               "end_time_s": 20.0, "max_steps": None, "umans_bugs": umans_bugs})
    metrics = run_policies(ctx)
    table = pd.read_csv(tmp_path / FIGURES / "fig27_policy_comparison.csv", index_col="policy")
    assert list(table.index) == POLICIES
    assert list(table.columns) == ["agents", "reached_goal", "last_arrival_s", "travel_speed_mps",
                                   "min_clearance_m", "overlap_events"]
    # Dutra and ORCA pass each other; SocialForces stops face to face in UMANS's mode (UMANS's
    # standstill) and passes in the default mode (the symmetry-breaking draw; home at 9.1 s)
    assert table.loc["Dutra", "reached_goal"] == 2 and table.loc["ORCA", "reached_goal"] == 2
    if not umans_bugs:
        assert table.loc["SocialForces", "reached_goal"] == 2
        assert table.loc["SocialForces", "last_arrival_s"] < 10.0
        return
    assert table.loc["SocialForces", "reached_goal"] == 0
    assert np.isnan(table.loc["SocialForces", "last_arrival_s"])
    assert table.loc["SocialForces", "min_clearance_m"] < 0 < table.loc["ORCA", "min_clearance_m"]
    assert 1.0 < table.loc["ORCA", "travel_speed_mps"] <= 1.3 + 0.01
    for p in POLICIES:
        assert metrics[f"{p}.reached_goal"] == table.loc[p, "reached_goal"]
        assert metrics[f"{p}.steps"] == 200
    assert (tmp_path / FIGURES / "fig27_policy_comparison.png").stat().st_size > 10_000
    html = _table_html(tmp_path / FIGURES / "fig27_policy_comparison.csv")
    assert html.count("<tr>") == 1 + len(POLICIES) and "<th>min_clearance_m</th>" in html


def test_umans_bugs_key_reaches_both_stages(tmp_path):
    from hydra import compose, initialize_config_dir

    from pipelines.config import CONF_DIR

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose("config", overrides=["+experiment=umans_scenario", "sim.umans_bugs=true",
                                           f"paths.output_dir={tmp_path}"])
    stages = build(cfg)
    assert [s.name.split("/")[0] for s in stages] == ["simulate"] + ["policies"] * 4
    assert all(s.params["umans_bugs"] is True for s in stages)
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose("config", overrides=["+experiment=umans_scenario",
                                           f"paths.output_dir={tmp_path}"])
    assert all(s.params["umans_bugs"] is False for s in build(cfg))
