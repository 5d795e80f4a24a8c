"""What the robot knows in each perception setting (crowdkit.imputation.knowledge), on a real
HERMES robot: tracks only in the tracked settings, sightings only for the oracle, unknown ties."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from crowdkit import schema as S
from crowdkit.errors import InputError
from crowdkit.imputation.baselines import PCFParams, learn_pcf_prior
from crowdkit.imputation.evaluation import occupancy_map, occupancy_mse
from crowdkit.imputation.knowledge import (
    TRACK_ID_OFFSET,
    ground_truth_frames,
    oracle_frames,
    tracked_frames,
)
from crowdkit.imputation.protocol import (
    ProtocolParams,
    calibrate,
    communities,
    evaluate_robot_frame,
    robot_schedule,
    settings,
)
from crowdkit.imputation.sampling import ImputationParams
from crowdkit.imputation.territory import TerritoryParams
from crowdkit.io import read_trajectories
from crowdkit.perception.chain import PerceptionParams, perceive_robot
from crowdkit.sensing.robot import LidarSensor, sense_crowd
from crowdkit.ties.communities import strong_pairs_by_frame
from crowdkit.ties.histogram import learn_histograms, training_frames
from crowdkit.ties.ties import TieParams, complete_windows, compute_ties

DATA = Path(__file__).resolve().parents[2] / "datasets"
REALISM = PerceptionParams(range_noise_m=0.02, dropout=0.01)


@pytest.fixture(scope="module")
def case():
    """One test robot of bo-360-090-090, perceived for its first 3 s, imputed at 1 s steps."""
    traj = read_trajectories(DATA / "hermes" / "corridor_bidirectional" / "bo-360-090-090.txt",
                             format="hermes_txt")
    protocol = ProtocolParams(max_robots=1, max_frames_per_robot=3)
    (rid, frames), = robot_schedule(traj, protocol=protocol)
    own = np.sort(traj.loc[traj[S.AGENT_ID] == rid, S.FRAME].to_numpy())
    perceived = own[own <= frames[-1]]
    p = perceive_robot(traj, robot_id=rid, frames=perceived, sensor=LidarSensor().sense_kwargs(),
                       params=REALISM, seed=3)
    return traj, protocol, rid, frames, perceived, p


def test_settings_put_the_chosen_one_first():
    assert settings(ProtocolParams()) == ("tracked", "ground_truth")
    assert settings(ProtocolParams(perception="ground_truth", compare_perception=False)) == (
        "ground_truth",)
    assert settings(ProtocolParams(ablation=True)) == (
        "tracked", "ground_truth", "oracle", "tracked_noise_free")
    with pytest.raises(InputError) as err:
        ProtocolParams(perception="psychic")
    assert err.value.argument == "perception"


def test_tracked_frames_know_only_the_reported_tracks(case):
    traj, protocol, rid, frames, perceived, p = case
    rfs = list(tracked_frames(traj, robot_id=rid, frames=frames, sensor=LidarSensor(),
                              tracks=p.tracks, perceived_frames=perceived,
                              tie_params=TieParams(), realism=REALISM, seed=3))
    assert [rf.frame for rf in rfs] == frames.tolist()
    last = rfs[-1]
    at = p.tracks[(p.tracks[S.FRAME] == last.frame)]
    rep = at[at["reported"]]
    assert len(rep) > 5                              # 2 s in: the crowd is tracked
    assert (~p.tracks["reported"]).any()             # some tracks are kept, not reported
    np.testing.assert_array_equal(last.known_ids, TRACK_ID_OFFSET + rep["track_id"].to_numpy())
    np.testing.assert_allclose(last.known_xy, rep[["x", "y"]].to_numpy())
    assert not set(last.known_ids) & set(traj[S.AGENT_ID])       # no ground-truth identity
    # ties from the internal histories: among kept tracks too, and the robot
    assert len(last.strong_pairs) > 0
    assert np.isin(last.strong_pairs, np.r_[rid, TRACK_ID_OFFSET + at["track_id"]]).all()
    # a track younger than the tie window has unknown ties
    first = p.tracks.groupby("track_id")["t"].min()
    now = p.frames.loc[p.frames[S.FRAME] == last.frame, S.T].iloc[0]
    age = now - first.loc[rep["track_id"]].to_numpy()
    np.testing.assert_array_equal(last.unknown, age < 15 / 16 - 1e-9)
    # the scan the robot reasons with is the perceived one: legs, with noise
    exact = sense_crowd(traj, robot_id=rid, frames=[last.frame], return_scans=True,
                        **LidarSensor().sense_kwargs())[1][last.frame]
    both = (exact.hit_kind >= 0) & (last.scan.hit_kind >= 0)
    assert 0.01 < (last.scan.ranges[both] - exact.ranges[both]).std() < 0.03
    clean = list(tracked_frames(traj, robot_id=rid, frames=frames, sensor=LidarSensor(),
                                tracks=p.tracks, perceived_frames=perceived,
                                tie_params=TieParams()))[-1]
    np.testing.assert_array_equal(clean.scan.ranges, exact.ranges)

    with pytest.raises(InputError, match="not perceived"):
        next(tracked_frames(traj, robot_id=rid, frames=frames, sensor=LidarSensor(),
                            tracks=p.tracks, perceived_frames=perceived[:5],
                            tie_params=TieParams()))


def test_ground_truth_and_oracle_know_the_same_agents_with_other_histories(case):
    traj, protocol, rid, frames, perceived, p = case
    ties = compute_ties(traj, frames=frames)
    done = complete_windows(traj)
    gt = list(ground_truth_frames(
        traj, robot_id=rid, frames=frames, sensor=LidarSensor(),
        strong_pairs=strong_pairs_by_frame(ties),
        complete={int(f): g[S.AGENT_ID].to_numpy() for f, g in done.groupby(S.FRAME)}))
    seen = p.truth.loc[p.truth["visible"], [S.FRAME, S.AGENT_ID]]
    orc = list(oracle_frames(traj, robot_id=rid, frames=frames, sensor=LidarSensor(),
                             seen=seen, tie_params=TieParams()))
    for a, b in zip(gt, orc):
        np.testing.assert_array_equal(a.known_ids, b.known_ids)   # visible = hit by a ray
        np.testing.assert_array_equal(a.known_xy, b.known_xy)     # at their true positions
        np.testing.assert_array_equal(a.truth_xy, b.truth_xy)
        assert rid not in a.known_ids
    # the oracle has seen less of each history: fewer complete windows, no more strong ties
    assert sum(r.unknown.sum() for r in orc) > sum(r.unknown.sum() for r in gt)
    strong = {tuple(x) for r in orc for x in r.strong_pairs}
    assert strong <= {tuple(x) for r in gt for x in r.strong_pairs}


def test_an_agent_with_unknown_ties_joins_the_territory_it_stands_in(case):
    traj, protocol, rid, frames, perceived, p = case
    rf = list(tracked_frames(traj, robot_id=rid, frames=frames, sensor=LidarSensor(),
                             tracks=p.tracks, perceived_frames=perceived,
                             tie_params=TieParams()))[-1]
    assert rf.unknown.any() and (~rf.unknown).any()
    own = communities(rf, rule="own_community", territory=TerritoryParams())
    joined = communities(rf, rule="territory", territory=TerritoryParams())
    np.testing.assert_array_equal(own[0], joined[0])
    established = np.r_[False, ~rf.unknown]
    assert np.unique(joined).size < np.unique(own).size          # no community split off
    assert set(joined[~established][1:]) <= set(joined[established]) | {joined[0]}


def test_a_tracked_robot_frame_is_scored_against_the_truth(case):
    traj, protocol, rid, frames, perceived, p = case
    last = list(tracked_frames(traj, robot_id=rid, frames=frames, sensor=LidarSensor(),
                               tracks=p.tracks, perceived_frames=perceived,
                               tie_params=TieParams(), realism=REALISM, seed=3))[-1]
    train = training_frames(traj[S.FRAME].to_numpy())
    cal = calibrate(traj, train, protocol=protocol, body_radius_m=0.25)
    part = traj[traj[S.FRAME].isin(train)]
    res = evaluate_robot_frame(
        last, calibration=cal, protocol=protocol, algorithm=ImputationParams(n_hypotheses=1),
        histograms=learn_histograms(part, train_fraction=1.0),
        pcf_prior=learn_pcf_prior(
            frames=[g[["x", "y"]].to_numpy() for _, g in part.groupby("frame")]))
    table = pd.DataFrame(res.rows)
    van = table[table["method"] == "vanilla_mot"].iloc[0]
    assert van["n_detected"] == len(last.known_ids)
    # Vanilla-MOT is the tracker's output: the map of the robot and the reported tracks
    grid = res.example.grid
    known = np.vstack([last.robot_xy[None], last.known_xy])
    everyone = np.vstack([last.robot_xy[None], last.truth_xy])
    expect = occupancy_mse(truth=occupancy_map(grid=grid, agents_xy=everyone),
                           predicted=occupancy_map(grid=grid, agents_xy=known))
    assert van["mse"] == pytest.approx(expect)
    # every virtual agent that stands within r_k of a person nobody knows is a hit
    ours = table[table["method"] == "ours"].iloc[0]
    assert 0 <= ours["n_hits"] <= ours["n_imputed"] and van["n_missing"] >= 0


def test_robots_on_two_processes_give_the_same_rows(case):
    traj, protocol, rid, frames, perceived, p = case
    from crowdkit.imputation.protocol import evaluate_robots, prepare_inputs
    from crowdkit.perception.chain import perceive_robots, perception_schedule

    protocol = ProtocolParams(max_robots=2, max_frames_per_robot=2)
    sched = [(r, f[:24]) for r, f in perception_schedule(traj, max_robots=2)]
    runs = perceive_robots(traj, sched, sensor=LidarSensor().sense_kwargs(), params=REALISM)
    train = training_frames(traj[S.FRAME].to_numpy())
    ties = compute_ties(traj[traj[S.FRAME] <= max(f[-1] for _, f in sched)])
    data, robots = prepare_inputs(
        traj, protocol=protocol, algorithm=ImputationParams(n_hypotheses=2), pcf=PCFParams(),
        sensor=LidarSensor(), tie_params=TieParams(), train_frames=train, ties=ties,
        histograms=learn_histograms(traj[traj[S.FRAME].isin(train)], train_fraction=1.0),
        perceived=pd.concat([r.frames for r in runs]),
        tracks={"tracked": pd.concat([r.tracks for r in runs])}, realism=REALISM)
    assert len(robots) == 2
    one = evaluate_robots(robots, data, workers=1)
    two = evaluate_robots(robots, data, workers=2)
    assert [rows for rows, _ in one] == [rows for rows, _ in two]
    assert {r["perception"] for rows, _ in one for r in rows} == {"tracked", "ground_truth"}
