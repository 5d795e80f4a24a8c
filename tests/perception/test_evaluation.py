"""CLEAR-MOT through motmetrics on hand-counted sequences, and the chain on a real HERMES run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from crowdkit import schema as S
from crowdkit.errors import InputError
from crowdkit.io import read_trajectories
from crowdkit.perception.chain import PerceptionParams, mot_sequences, perceive_robot
from crowdkit.perception.evaluation import (
    COUNTINGS,
    clear_mot,
    match_points,
    mot_accumulator,
    mot_counts,
    summarize_detections,
)

DATA = Path(__file__).resolve().parents[2] / "datasets"


def _walkers(n_frames=20):
    t = np.arange(n_frames)
    return [np.array([[0.1 * k, 0.0], [0.1 * k, 2.0]]) for k in t]


def test_a_perfect_tracker_scores_mota_1():
    xy = _walkers()
    ids = [np.array([7, 9])] * len(xy)
    res = clear_mot(mot_counts(mot_accumulator(ids, xy, [np.array([0, 1])] * len(xy), xy,
                                               match_m=0.5)))
    assert res["mota"] == 1.0 and res["idf1"] == 1.0 and res["motp_m"] == 0.0
    assert res["id_switches"] == 0 and res["fragmentations"] == 0


def test_hand_counted_switch_miss_and_false_positive():
    xy = _walkers(10)
    gt_ids = [np.array([7, 9])] * 10
    hyp_ids, hyp_xy = [], []
    for k, p in enumerate(xy):
        h = np.array([0, 1]) if k < 5 else np.array([2, 1])   # track of 7 replaced at frame 5
        q = p + [0.1, 0.0]
        if k == 3:                                             # frame 3: 9 missed, a ghost far away
            h, q = np.array([0, 5]), np.vstack([q[0], [10.0, 10.0]])
        hyp_ids.append(h)
        hyp_xy.append(q)
    res = clear_mot(mot_counts(mot_accumulator(gt_ids, xy, hyp_ids, hyp_xy, match_m=0.5)))
    assert (res["misses"], res["false_positives"], res["id_switches"]) == (1, 1, 1)
    assert res["mota"] == pytest.approx(1 - 3 / 20)
    assert res["motp_m"] == pytest.approx(0.1)
    # IDF1: 7 is best identified with track 0 (5 frames) or 2 (5 frames), 9 with 1 (9 frames)
    assert res["idf1"] == pytest.approx(2 * 14 / (2 * 14 + 6 + 6))


def test_pooled_counts_equal_one_long_sequence():
    xy = _walkers(8)
    ids = [np.array([1, 2])] * 8
    a = mot_counts(mot_accumulator(ids[:4], xy[:4], [np.array([0])] * 4,
                                   [p[:1] for p in xy[:4]], match_m=0.5))
    b = mot_counts(mot_accumulator(ids[4:], xy[4:], [np.array([0, 1])] * 4, xy[4:], match_m=0.5))
    res = clear_mot([a, b])
    assert res["gt_objects"] == 16 and res["misses"] == 4
    assert res["mota"] == pytest.approx(1 - 4 / 16)


def test_match_points_respects_the_radius():
    i, j, d = match_points([[0, 0], [5, 5]], [[0.3, 0], [5, 5.6]], match_m=0.5)
    assert i.tolist() == [0] and j.tolist() == [0] and d[0] == pytest.approx(0.3)


@pytest.fixture(scope="module")
def hermes():
    return read_trajectories(DATA / "hermes" / "corridor_bidirectional" / "bo-360-090-090.txt",
                             format="hermes_txt")


def test_chain_on_a_real_hermes_robot(hermes):
    rid = int(hermes[S.AGENT_ID].value_counts().idxmax())
    frames = np.sort(hermes.loc[hermes[S.AGENT_ID] == rid, S.FRAME].to_numpy())[:64]
    params = PerceptionParams(range_noise_m=0.02, dropout=0.01)
    p = perceive_robot(hermes, robot_id=rid, frames=frames, sensor={"body": "legs"},
                       params=params, seed=0)
    again = perceive_robot(hermes, robot_id=rid, frames=frames, sensor={"body": "legs"},
                           params=params, seed=0)
    assert p.tracks.equals(again.tracks)                          # seeded
    table = summarize_detections(p.truth, p.detections, distance_bin_m=2.0, range_max_m=8.0)
    overall = table.set_index("bin").loc["overall"]
    assert overall["recall_visible"] > 0.9 and overall["precision"] > 0.9
    assert overall["centre_error_m"] < 0.15
    near = table.set_index("bin").loc["0-2"]
    assert near["recall"] > overall["recall"]                     # occlusion grows with distance
    res = {c: clear_mot(mot_counts(mot_accumulator(
        *mot_sequences(p, counting=c, match_m=0.5), match_m=0.5))) for c in COUNTINGS}
    assert 0.3 < res["in_range"]["mota"] < 1.0 and res["in_range"]["idf1"] > 0.5
    # occluded persons: misses when counted, false positives' partners when not, neither when
    # they do not count
    assert res["dontcare"]["mota"] > max(res["visible"]["mota"], res["in_range"]["mota"])
    assert res["dontcare"]["gt_objects"] == res["visible"]["gt_objects"]
    assert res["dontcare"]["false_positives"] < res["visible"]["false_positives"]
    assert set(p.tracks.columns) >= {"robot_id", "frame", "track_id", "x", "y", "vx", "vy",
                                     "reported"}
    assert not set(p.tracks["track_id"]) & {-1}


def test_bad_chain_parameters_name_the_key():
    with pytest.raises(InputError, match="dropout"):
        PerceptionParams(dropout=-0.1)
    with pytest.raises(InputError, match="counting"):
        mot_sequences(None, counting="everyone", match_m=0.5)


def test_vectorised_fragmentations_equal_motmetrics():
    import motmetrics as mm

    from crowdkit.perception.evaluation import fragmentations

    rng = np.random.default_rng(4)
    n = 60
    gt = [np.array([1, 2, 3])] * n
    xy = [np.array([[0.0, 0.0], [3.0, 0.0], [6.0, 0.0]]) + 0.01 * k for k in range(n)]
    hid, hxy = [], []
    for k in range(n):
        keep = rng.random(3) > 0.3                      # tracks drop out and come back
        ids = np.array([10, 20, 30 + (k > 30)])[keep]   # and one identity changes
        hid.append(ids)
        hxy.append(xy[k][keep])
    acc = mot_accumulator(gt, xy, hid, hxy, match_m=0.5)
    ref = mm.metrics.create().compute(acc, metrics=["num_fragmentations"]).iloc[0, 0]
    assert ref > 5 and fragmentations(acc.mot_events) == ref


def test_dontcare_counting_equals_motmetrics_on_a_hand_made_case():
    """Three frames: A visible throughout; B visible, then hidden (don't-care) in frame 2, then
    visible; track 1 on A, track 2 on B throughout (it coasts behind the occluder), track 3 a
    false positive. Don't-care drops track 2's frame-2 position and B's; the counts are then
    motmetrics' on the sequence written out by hand."""
    import motmetrics as mm

    from crowdkit.perception.chain import RobotPerception

    a = [[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]]
    b = [[2.0, 0.0], [2.1, 0.0], [2.2, 0.0]]
    truth = pd.DataFrame({S.FRAME: [0, 0, 1, 1, 2, 2], S.AGENT_ID: [1, 2] * 3,
                          S.X: [p[0] for q in zip(a, b) for p in q], S.Y: 0.0,
                          "visible": [True, True, True, False, True, True]})
    tracks = pd.DataFrame({S.FRAME: [0, 0, 1, 1, 1, 2, 2], "track_id": [1, 2, 1, 2, 3, 1, 2],
                           S.X: [0.05, 2.05, 0.15, 2.15, 5.0, 0.25, 2.25], S.Y: 0.0,
                           "reported": True})
    p = RobotPerception(robot_id=0, frames=pd.DataFrame({S.FRAME: [0, 1, 2]}), detections=None,
                        tracks=tracks, truth=truth)
    ours = {c: mot_counts(mot_accumulator(*mot_sequences(p, counting=c, match_m=0.5),
                                          match_m=0.5)) for c in ("visible", "dontcare")}
    acc = mm.MOTAccumulator(auto_id=False)
    for f, (gid, gx, hid, hx) in enumerate([([1, 2], [0, 2], [1, 2], [0.05, 2.05]),
                                            ([1], [0.1], [1, 3], [0.15, 5.0]),
                                            ([1, 2], [0.2, 2.2], [1, 2], [0.25, 2.25])]):
        d = np.abs(np.subtract.outer(gx, hx))
        acc.update(gid, hid, np.where(d <= 0.5, d, np.nan), frameid=f)
    assert ours["dontcare"] == mot_counts(acc)
    assert ours["dontcare"]["num_false_positives"] == 1 and ours["dontcare"]["num_misses"] == 0
    assert ours["visible"]["num_false_positives"] == 2               # the coasting track counts
