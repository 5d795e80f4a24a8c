"""The perception/<dataset> stage: outputs, cache, MLflow metrics, config errors naming the key."""

from __future__ import annotations

import pandas as pd
import pytest

from crowdkit.errors import ConfigError
from pipelines.run import build_stages, run

SMOKE = ["pipeline=[ingest,perception]", "+debug=smoke"]


def test_perception_stage_runs_and_is_cached(compose):
    cfg = compose(SMOKE)
    res = run(cfg)["perception/hermes_bo_360_090_090"]
    assert not res.cached
    tracks = pd.read_parquet(res.out_dir / "tracks.parquet")
    assert {"robot_id", "frame", "track_id", "x", "y", "vx", "vy", "matched"} <= set(tracks)
    mot = pd.read_csv(res.out_dir / "mot.csv")
    assert mot["scope"].iloc[0] == "overall" and len(mot) > 1      # overall + density bins
    det = pd.read_csv(res.out_dir / "detector.csv")
    assert det["bin"].iloc[-1] == "overall" and det["precision"].notna().any()
    for k in ("mota", "motp_m", "idf1", "id_switches", "fragmentations", "detector_recall"):
        assert k in res.metrics
    assert -1.0 <= res.metrics["mota"] <= 1.0
    again = run(compose(SMOKE))["perception/hermes_bo_360_090_090"]
    assert again.cached and again.key == res.key


@pytest.mark.parametrize("override, key", [
    ("perception.range_noise_m=-0.1", "perception.range_noise_m"),
    ("perception.dropout=1.5", "perception.dropout"),
    ("perception.detector.jump_m=0", "perception.detector.jump_m"),
    ("perception.tracker.birth_hits=0", "perception.tracker.birth_hits"),
    ("perception.tracker.death_after_s=-1", "perception.tracker.death_after_s"),
    ("perception.eval_gt=all", "perception.eval_gt"),
    ("+perception.detector.jump_cm=10", "perception.detector.jump_cm"),
    ("perception.legs.swing_m=-0.1", "perception.legs"),
    ("perception.body=blob", "perception.body"),
    ("perception.distance_bin_m=0", "perception.distance_bin_m"),
])
def test_a_wrong_value_names_its_key(compose, override, key):
    with pytest.raises(ConfigError) as exc:
        build_stages(compose([*SMOKE, override]))
    assert exc.value.key == key
