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
    ("perception.tracker.report_coast_s=2", "perception.tracker.report_coast_s"),
    ("perception.tracker.motion_model=jerk", "perception.tracker.motion_model"),
    ("perception.tracker.accel_psd_m2_s3=-1", "perception.tracker.accel_psd_m2_s3"),
    ("+perception.detector.jump_cm=10", "perception.detector.jump_cm"),
    ("sensor.swing_m=-0.1", "sensor.swing_m"),
    ("sensor.body=blob", "sensor.body"),
    ("perception.distance_bin_m=0", "perception.distance_bin_m"),
])
def test_a_wrong_value_names_its_key(compose, override, key):
    with pytest.raises(ConfigError) as exc:
        build_stages(compose([*SMOKE, override]))
    assert exc.value.key == key


def test_impute_scores_both_settings_on_the_same_robot_frames(compose):
    both = run(compose(["+experiment=hermes_impute", "+debug=smoke"]))
    res = both["impute/hermes_bo_360_090_090"]
    table = pd.read_parquet(res.out_dir / "results.parquet")
    assert set(table["perception"]) == {"tracked", "ground_truth"}
    frames = {s: set(map(tuple, g[["robot_id", "frame"]].to_numpy()))
              for s, g in table.groupby("perception")}
    assert frames["tracked"] == frames["ground_truth"]
    assert res.metrics["mse_ours"] == res.metrics["tracked.mse_ours"]      # tracked by default
    assert "ground_truth.mse_vanilla_mot" in res.metrics
    # ground_truth alone gives the same numbers as beside the tracked setting
    alone = run(compose(["+experiment=hermes_impute", "+debug=smoke",
                         "impute.perception=ground_truth", "impute.compare_perception=false"]))
    solo = pd.read_parquet(alone["impute/hermes_bo_360_090_090"].out_dir / "results.parquet")
    pd.testing.assert_frame_equal(
        solo.reset_index(drop=True),
        table[table["perception"] == "ground_truth"].reset_index(drop=True))


def test_the_ablation_scores_four_settings_on_the_same_robot_frames(compose):
    res = run(compose(["+experiment=hermes_impute", "+debug=smoke", "impute.ablation=true"]))
    imp = res["impute/hermes_bo_360_090_090"]
    table = pd.read_parquet(imp.out_dir / "results.parquet")
    assert list(dict.fromkeys(table["perception"])) == [
        "tracked", "ground_truth", "oracle", "tracked_noise_free"]
    frames = {s: set(map(tuple, g[["robot_id", "frame"]].to_numpy()))
              for s, g in table.groupby("perception")}
    assert len({frozenset(f) for f in frames.values()}) == 1
    for s in frames:
        m = imp.metrics
        assert m[f"{s}.improvement_ours_over_pcf_lo"] <= m[f"{s}.improvement_ours_over_pcf"] \
            <= m[f"{s}.improvement_ours_over_pcf_hi"]
    assert (res["perception/hermes_bo_360_090_090"].out_dir / "tracks_noise_free.parquet").is_file()
    with pytest.raises(ConfigError) as exc:
        build_stages(compose(["+experiment=hermes_impute", "+debug=smoke", "impute.ablation=true",
                              "perception.noise_free_tracks=false"]))
    assert exc.value.key == "perception.noise_free_tracks"


def test_tracked_imputation_needs_the_perception_stage(compose):
    with pytest.raises(ConfigError) as exc:
        build_stages(compose(["pipeline=[ingest,ties,impute]", "+debug=smoke"]))
    assert exc.value.key == "pipeline"
    stages = build_stages(compose(["pipeline=[ingest,ties,impute]", "+debug=smoke",
                                   "impute.perception=ground_truth",
                                   "impute.compare_perception=false"]))
    assert not any(s.name.startswith("perception/") for s in stages)


@pytest.mark.parametrize("body", ["legs", "circle"])
def test_occlusion_perception_and_both_impute_settings_share_one_sensor(compose, body):
    """The `sensor` group is the only LiDAR and body model: every stage that scans gets it."""
    over = [] if body == "legs" else [f"sensor.body={body}"]           # legs is the default
    stages = build_stages(compose(["+experiment=hermes_impute", "+debug=smoke",
                                   "pipeline=[ingest,perception,ties,impute,occlusion]", *over]))
    sensors = {s.name.split("/")[0]: s.params["sensor"] for s in stages
               if s.name.split("/")[0] in ("perception", "impute", "occlusion")}
    assert set(sensors) == {"perception", "impute", "occlusion"}
    assert all(dict(v) == dict(sensors["impute"]) for v in sensors.values())
    assert sensors["impute"]["body"] == body
    perception = next(s for s in stages if s.name.startswith("perception/"))
    assert "body" not in perception.params and "legs" not in perception.params
