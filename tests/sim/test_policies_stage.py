"""The Figure 27 stage: whole trajectories per policy and the behaviour table beside them."""

from __future__ import annotations

import numpy as np
import pandas as pd

from pipelines.dag import FIGURES, StageContext
from pipelines.report import _table_html
from pipelines.stages.simulate import SCENARIOS, run_policies

POLICIES = ["Dutra", "ORCA", "SocialForces"]


def test_policies_stage_writes_behaviour_table_and_metrics(tmp_path):
    files = tuple(SCENARIOS / f"1to1-180Degrees-{p}.xml" for p in POLICIES)
    ctx = StageContext(name="policies/1to1-180Degrees", out_dir=tmp_path, input_dirs={}, files=files,
                       params={"base": "1to1-180Degrees", "policies": POLICIES, "seed": 0,
                               "end_time_s": 20.0, "max_steps": None})
    metrics = run_policies(ctx)
    table = pd.read_csv(tmp_path / FIGURES / "fig27_policy_comparison.csv", index_col="policy")
    assert list(table.index) == POLICIES
    assert list(table.columns) == ["agents", "reached_goal", "last_arrival_s", "travel_speed_mps",
                                   "min_clearance_m", "overlap_events"]
    # Dutra and ORCA pass each other; SocialForces stops face to face (UMANS's standstill)
    assert table.loc["Dutra", "reached_goal"] == 2 and table.loc["ORCA", "reached_goal"] == 2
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
