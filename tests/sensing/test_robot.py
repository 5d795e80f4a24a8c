"""Robot replacement and crowd sensing on shipped HERMES and ETH recordings."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from crowdkit import schema
from crowdkit.errors import InputError
from crowdkit.io import read_trajectories
from crowdkit.sensing import (
    headings_from_velocity,
    lidar_scan,
    occlusion_table,
    replace_with_robot,
    sense_crowd,
    sense_crowd_each,
    summarize_occlusion,
    walked_distance,
)

DATA = Path(__file__).resolve().parents[2] / "datasets"
HERMES_BO = DATA / "hermes" / "corridor_bidirectional" / "bo-360-050-050.txt"
ETH = DATA / "eth" / "seq_eth" / "obsmat.txt"


@pytest.fixture(scope="module")
def hermes() -> pd.DataFrame:
    return read_trajectories(HERMES_BO, format="hermes_txt")


@pytest.fixture(scope="module")
def robot_id(hermes) -> int:
    # the agent present in the most frames of the run
    return int(hermes[schema.AGENT_ID].value_counts().idxmax())


def test_replace_with_robot_splits_the_recording(hermes, robot_id):
    rep = replace_with_robot(hermes, robot_id=robot_id)
    own = hermes[hermes[schema.AGENT_ID] == robot_id].sort_values(schema.FRAME)
    assert rep.robot[schema.FRAME].tolist() == own[schema.FRAME].tolist()
    np.testing.assert_array_equal(rep.robot[[schema.X, schema.Y]], own[[schema.X, schema.Y]])
    assert robot_id not in set(rep.others[schema.AGENT_ID])
    assert len(rep.others) == len(hermes) - len(own)
    speed = np.hypot(own[schema.VX], own[schema.VY]).to_numpy()
    moving = np.isfinite(speed) & (speed > 0.05)
    np.testing.assert_allclose(rep.robot["heading"].to_numpy()[moving],
                               np.arctan2(own[schema.VY], own[schema.VX]).to_numpy()[moving])
    # the first sample has no velocity: it takes the first valid heading
    assert np.isnan(speed[0])
    first_valid = np.flatnonzero(moving)[0]
    assert rep.robot["heading"].iloc[0] == rep.robot["heading"].iloc[first_valid]


def test_standing_samples_keep_the_last_heading(hermes, robot_id):
    t = hermes.copy()
    rows = t.index[t[schema.AGENT_ID] == robot_id][10:15]
    t.loc[rows, [schema.VX, schema.VY]] = 0.0
    h = replace_with_robot(t, robot_id=robot_id).robot["heading"].to_numpy()
    assert (h[10:15] == h[9]).all()


def test_sense_crowd_agrees_with_single_scans(hermes, robot_id):
    out, scans = sense_crowd(hermes, robot_id=robot_id, return_scans=True)
    rep = replace_with_robot(hermes, robot_id=robot_id)
    others_per_frame = rep.others.groupby(schema.FRAME).size()
    per_frame = out.groupby(schema.FRAME).size()
    common = rep.robot[schema.FRAME][rep.robot[schema.FRAME].isin(others_per_frame.index)]
    assert per_frame.index.tolist() == common.tolist()
    np.testing.assert_array_equal(per_frame.to_numpy(), others_per_frame.loc[common].to_numpy())
    assert (out["hits"] <= out["alone_hits"]).all()
    assert (out["in_range"] == (out["alone_hits"] > 0)).all()
    assert (out["occlusion"].isna() == ~out["in_range"]).all()
    assert out["detected"].any() and (out["occlusion"] > 0.5).any()
    assert out[schema.DATASET].astype(str).unique().tolist() == ["hermes"]
    assert (out["robot_id"] == robot_id).all()
    # three frames against lidar_scan + occlusion_table on the same inputs
    for frame in common.iloc[[0, len(common) // 2, -1]]:
        r = rep.robot[rep.robot[schema.FRAME] == frame].iloc[0]
        o = rep.others[rep.others[schema.FRAME] == frame].sort_values(schema.AGENT_ID)
        xy = o[[schema.X, schema.Y]].to_numpy()
        s = lidar_scan(origin=(r[schema.X], r[schema.Y]), heading=r["heading"], centers=xy)
        ref = occlusion_table(scan=s, body_xy=xy, body_ids=o[schema.AGENT_ID].to_numpy())
        got = out[out[schema.FRAME] == frame].sort_values(schema.AGENT_ID)
        assert got[schema.AGENT_ID].tolist() == ref["body_id"].tolist()
        for c in ("hits", "alone_hits", "in_range", "detected"):
            assert got[c].tolist() == ref[c].tolist()
        np.testing.assert_allclose(got["distance_m"], ref["distance_m"])
        sc = scans[int(frame)]
        np.testing.assert_array_equal(sc.ranges, s.ranges)
        assert sc.body_ids.tolist() == ref["body_id"].tolist()
        assert sc.hits.tolist() == ref["hits"].tolist()


def test_sense_each_is_the_concatenation_of_single_robots(hermes):
    ids = sorted(hermes[schema.AGENT_ID].unique())[:3]
    each = sense_crowd_each(hermes, robot_ids=ids)
    one = pd.concat([sense_crowd(hermes, robot_id=i) for i in ids], ignore_index=True)
    pd.testing.assert_frame_equal(each, one)
    kept = sense_crowd_each(hermes, robot_ids=ids, only_in_range=True)
    assert len(kept) == int(each["in_range"].sum()) and kept["in_range"].all()
    sub = sense_crowd_each(hermes, robot_ids=ids, frames=range(0, 10**6, 4))
    assert (sub[schema.FRAME] % 4 == 0).all() and 0 < len(sub) < len(each)


def test_legs_body_model_runs_and_sees_thinner_bodies(hermes, robot_id):
    circ = sense_crowd(hermes, robot_id=robot_id)
    legs = sense_crowd(hermes, robot_id=robot_id, body="legs")
    key = ["frame", "agent_id"]
    assert legs[key].equals(circ[key])
    near = circ["distance_m"] < 6.0
    assert legs.loc[near, "alone_hits"].mean() < circ.loc[near, "alone_hits"].mean()
    assert (legs["hits"] <= legs["alone_hits"]).all()


@pytest.mark.parametrize("body", ["legs", "circle"])  # D4.3's finding holds for either body model
def test_hermes_is_far_more_occluded_than_eth(hermes, body):
    eth = read_trajectories(ETH, format="eth_obsmat")
    tab = pd.concat([sense_crowd_each(t, body=body).astype({"dataset": "string", "scene": "string"})
                     for t in (hermes, eth)])
    s = summarize_occlusion(tab, by=["scene"])
    ov = s[s["scope"] == "overall"].set_index("scene")
    h, e = ov.loc["bo-360-050-050"], ov.loc[str(eth[schema.SCENE].iloc[0])]
    assert h["fully_occluded"] > 2 * e["fully_occluded"]
    assert h["fully_visible"] < e["fully_visible"]
    assert h["detected_fraction"] < e["detected_fraction"]


# --------------------------------------------------------------------------- bad input


def test_unknown_robot_id_is_named(hermes):
    with pytest.raises(InputError, match="robot_id 987654"):
        sense_crowd(hermes, robot_id=987654)
    with pytest.raises(InputError, match="robot_id 987654"):
        replace_with_robot(hermes, robot_id=987654)
    with pytest.raises(InputError, match="integers"):
        sense_crowd(hermes, robot_id="7")


def test_single_sample_robot_gives_one_scan(hermes, robot_id):
    own = hermes.index[hermes[schema.AGENT_ID] == robot_id]
    t = hermes.drop(index=own[1:])
    rep = replace_with_robot(t, robot_id=robot_id)
    assert len(rep.robot) == 1 and rep.robot["heading"].iloc[0] == 0.0  # NaN velocity
    out, scans = sense_crowd(t, robot_id=robot_id, return_scans=True)
    frame = int(rep.robot[schema.FRAME].iloc[0])
    assert list(scans) == [frame] and out[schema.FRAME].unique().tolist() == [frame]
    assert len(out) == int((t[schema.FRAME] == frame).sum()) - 1


def test_frames_without_other_pedestrians_give_no_rows(hermes):
    a, b = sorted(hermes[schema.AGENT_ID].unique())[:2]
    ta = hermes[hermes[schema.AGENT_ID] == a]
    tb = hermes[(hermes[schema.AGENT_ID] == b) & ~hermes[schema.FRAME].isin(ta[schema.FRAME])]
    t = pd.concat([ta, tb])
    out, scans = sense_crowd(t, robot_id=a, return_scans=True)
    assert len(out) == 0 and list(out.columns)[:3] == ["dataset", "scene", "robot_id"]
    assert len(scans) == len(ta) and all(s.n_bodies == 0 for s in scans.values())
    assert len(sense_crowd(hermes, robot_id=a, frames=[-5])) == 0


def test_nan_positions_and_mixed_recordings_are_refused(hermes, robot_id):
    t = hermes.copy()
    i = t.index[5]
    t.loc[i, schema.X] = np.nan
    who = f"agent_id {int(t.loc[i, schema.AGENT_ID])} at frame {int(t.loc[i, schema.FRAME])}"
    with pytest.raises(InputError, match=who):
        sense_crowd(t, robot_id=robot_id)
    two = pd.concat([hermes, hermes.assign(scene=pd.array(["other"] * len(hermes),
                                                          dtype="string"))])
    with pytest.raises(InputError, match="several scenes"):
        sense_crowd(two, robot_id=robot_id)
    with pytest.raises(InputError, match="body"):
        sense_crowd(hermes, robot_id=robot_id, body="blob")
    with pytest.raises(InputError, match="lacks columns"):
        sense_crowd(hermes.drop(columns=[schema.VX]), robot_id=robot_id)


def _table(rows):
    """A small canonical table from (agent_id, frame, x, y, vx, vy) tuples, at 10 fps."""
    a = np.array(rows, dtype=float)
    t = pd.DataFrame({
        schema.DATASET: pd.array(["toy"] * len(a), dtype="string"),
        schema.SCENE: pd.array(["s"] * len(a), dtype="string"),
        schema.FRAME: a[:, 1].astype(np.int64), schema.T: a[:, 1] / 10.0,
        schema.AGENT_ID: a[:, 0].astype(np.int64), schema.X: a[:, 2], schema.Y: a[:, 3],
        schema.VX: a[:, 4], schema.VY: a[:, 5]})
    t.attrs.update({"fps": 10.0, "dt_s": 0.1})
    return t


def test_heading_and_walked_distance_hand_case():
    nan = np.nan
    t = _table([(1, 2, 0.0, 0.0, nan, nan), (1, 3, 0.3, 0.4, 3.0, 4.0),
                (1, 4, 0.3, 0.4, 0.0, 0.01), (1, 5, 0.3, 1.4, 0.0, 10.0),
                (2, 3, 5.0, 0.0, nan, nan), (2, 4, 5.0, 0.0, 0.0, 0.0)])
    t = t.iloc[[3, 0, 5, 2, 4, 1]]  # any row order
    h = pd.Series(headings_from_velocity(t), index=t.index)
    w = pd.Series(walked_distance(t), index=t.index)
    a = np.arctan2(4.0, 3.0)
    # agent 1: NaN first sample -> first valid; slow sample -> last valid; then north
    assert h.loc[[0, 1, 2, 3]].tolist() == pytest.approx([a, a, a, np.pi / 2])
    assert w.loc[[0, 1, 2, 3]].tolist() == pytest.approx([0.0, 0.5, 0.5, 1.5])
    # agent 2 never moves: heading 0, nothing walked
    assert h.loc[[4, 5]].tolist() == [0.0, 0.0] and w.loc[[4, 5]].tolist() == [0.0, 0.0]
    # the robot (agent 1) sees agent 2, 5 m east of it at frames 3 and 4, unoccluded
    out = sense_crowd(t, robot_id=1)
    assert out[schema.FRAME].tolist() == [3, 4] and (out[schema.AGENT_ID] == 2).all()
    assert out["distance_m"].tolist() == pytest.approx([np.hypot(4.7, 0.4)] * 2)
    assert (out["occlusion"] == 0.0).all() and out["detected"].all()
