"""Imputation on tracks: the tracked robot-frames know only the tracker's output (D4.3 2.2.6.1)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from crowdkit import schema as S
from crowdkit.errors import InputError
from crowdkit.imputation.baselines import learn_pcf_prior
from crowdkit.imputation.evaluation import occupancy_map, occupancy_mse
from crowdkit.imputation.protocol import (
    TRACK_ID_OFFSET, ProtocolParams, calibrate, evaluate_robot_frame, robot_schedule, settings,
    tracked_robot_frames)
from crowdkit.imputation.sampling import ImputationParams
from crowdkit.io import read_trajectories
from crowdkit.perception.chain import PerceptionParams, perceive_robot
from crowdkit.sensing.robot import LidarSensor, sense_crowd
from crowdkit.ties.histogram import learn_histograms, training_frames
from crowdkit.ties.ties import TieParams

DATA = Path(__file__).resolve().parents[2] / "datasets"


@pytest.fixture(scope="module")
def hermes():
    return read_trajectories(DATA / "hermes" / "corridor_bidirectional" / "bo-360-090-090.txt",
                             format="hermes_txt")


def test_settings_put_the_chosen_one_first():
    assert settings(ProtocolParams()) == ("tracked", "ground_truth")
    assert settings(ProtocolParams(perception="ground_truth", compare_perception=False)) == (
        "ground_truth",)
    with pytest.raises(InputError) as err:
        ProtocolParams(perception="oracle")
    assert err.value.argument == "perception"


def test_tracked_robot_frames_know_only_the_tracks(hermes):
    protocol = ProtocolParams(max_robots=1, max_frames_per_robot=3)
    (rid, frames), = robot_schedule(hermes, protocol=protocol)
    scan = LidarSensor().sense_kwargs()                          # the default: legs at 40 cm
    assert scan["body"] == "legs"
    chain = PerceptionParams(range_noise_m=0.02, dropout=0.01)
    own = np.sort(hermes.loc[hermes[S.AGENT_ID] == rid, S.FRAME].to_numpy())
    perceived = own[own <= frames[-1]]
    p = perceive_robot(hermes, robot_id=rid, frames=perceived, sensor=scan, params=chain, seed=3)
    rfs = list(tracked_robot_frames(hermes, robot_id=rid, frames=frames, tracks=p.tracks,
                                    perceived_frames=perceived, scan=scan, perception=chain,
                                    tie_params=TieParams(), seed=3))
    assert [rf.frame for rf in rfs] == frames.tolist()
    last = rfs[-1]
    at = p.tracks[p.tracks[S.FRAME] == last.frame]
    assert len(at) > 5                                           # 2 s in: the crowd is tracked
    np.testing.assert_array_equal(last.perceived.ids, TRACK_ID_OFFSET + at["track_id"].to_numpy())
    np.testing.assert_allclose(last.perceived.xy, at[["x", "y"]].to_numpy())
    assert not set(last.perceived.ids) & set(hermes[S.AGENT_ID])  # no ground-truth identity
    assert np.isin(last.strong_pairs, np.r_[rid, last.perceived.ids]).all()
    assert len(last.strong_pairs) > 0                            # ties from the track histories
    # the scan the robot reasons with is the perceived one: legs, with noise
    exact = sense_crowd(hermes, robot_id=rid, frames=[last.frame], return_scans=True,
                        **scan)[1][last.frame]
    ret = exact.hit_kind >= 0
    err = last.scan.ranges[ret & (last.scan.hit_kind >= 0)] - exact.ranges[ret & (last.scan.hit_kind >= 0)]
    assert 0.01 < err.std() < 0.03

    train = training_frames(hermes[S.FRAME].to_numpy())
    cal = calibrate(hermes, train, protocol=protocol, body_radius_m=0.25)
    part = hermes[hermes[S.FRAME].isin(train)]
    res = evaluate_robot_frame(
        last, calibration=cal, protocol=protocol, algorithm=ImputationParams(n_hypotheses=1),
        histograms=learn_histograms(part, train_fraction=1.0),
        pcf_prior=learn_pcf_prior(frames=[g[["x", "y"]].to_numpy() for _, g in part.groupby("frame")]))
    table = pd.DataFrame(res.rows)
    van = table[table["method"] == "vanilla_mot"].iloc[0]
    assert van["n_detected"] == len(at)
    # Vanilla-MOT is the tracker's output: the map of the robot and the tracks
    grid = res.example.grid
    known = np.vstack([last.xy[last.is_robot], at[["x", "y"]].to_numpy()])
    expect = occupancy_mse(truth=occupancy_map(grid=grid, agents_xy=last.xy),
                           predicted=occupancy_map(grid=grid, agents_xy=known))
    assert van["mse"] == pytest.approx(expect)

    with pytest.raises(InputError, match="not perceived"):
        next(tracked_robot_frames(hermes, robot_id=rid, frames=frames, tracks=p.tracks,
                                  perceived_frames=perceived[:5], scan=scan, perception=chain,
                                  tie_params=TieParams()))
