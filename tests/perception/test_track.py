"""The constant-acceleration tracker: occlusion, crossing, birth/death, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from crowdkit.errors import InputError
from crowdkit.perception.track import Tracker, TrackerParams, track_sequence

DT = 1.0 / 16.0  # HERMES frame rate


def test_one_identity_through_a_1_s_occlusion_of_a_straight_walker():
    rng = np.random.default_rng(1)
    t = np.arange(0.0, 6.0, DT)
    walker = np.column_stack((-4.0 + 1.3 * t, 1.0 + 0.0 * t))
    hidden = (t >= 2.5) & (t < 3.5)                       # 16 frames without a detection
    dets = [np.zeros((0, 2)) if h else (p + rng.normal(0, 0.05, 2))[None]
            for p, h in zip(walker, hidden)]
    tracks = track_sequence(np.arange(t.size), t, dets, TrackerParams())
    assert tracks["track_id"].nunique() == 1
    after = tracks[tracks["t"] >= 3.5]
    assert after["frame"].nunique() == (t >= 3.5).sum()   # still reported after the occlusion
    coast = tracks[(tracks["t"] >= 2.5) & (tracks["t"] < 3.5)]
    assert len(coast) == hidden.sum() and not coast["matched"].any()
    gap = np.hypot(coast["x"] - walker[hidden, 0], coast["y"] - walker[hidden, 1])
    assert gap.max() < 0.5                                # the prediction follows the walker
    v = tracks[tracks["t"] > 5.0][["vx", "vy"]].to_numpy()
    np.testing.assert_allclose(v.mean(axis=0), [1.3, 0.0], atol=0.15)


def test_two_crossing_walkers_keep_their_identities():
    t = np.arange(0.0, 5.0, DT)
    a = np.column_stack((-3.0 + 1.2 * t, -3.0 + 1.2 * t))
    b = np.column_stack((-3.0 + 1.2 * t, 3.0 - 1.2 * t))
    tracks = track_sequence(np.arange(t.size), t, [np.vstack([p, q]) for p, q in zip(a, b)])
    assert tracks["track_id"].nunique() == 2
    # each update names its detection: the walker's own row, a's first and b's second
    crossing = np.hypot(*(a - b).T) < 0.6
    own = tracks[~crossing[tracks["frame"]]].groupby("track_id")["detection"].unique()
    assert sorted(own.explode().tolist()) == [0, 1]
    for _, g in tracks.groupby("track_id"):
        start = g.iloc[0][["x", "y"]].to_numpy(float)
        end = g.iloc[-1][["x", "y"]].to_numpy(float)
        # a starts low and ends high; b the other way round: nobody swapped at the crossing
        assert np.sign(start[1]) == -np.sign(end[1])


def test_birth_after_n_hits_and_death_after_m_misses():
    p = TrackerParams(birth_hits=3, death_after_s=4 * DT, report_coast_s=DT)
    tr = Tracker(p)
    seen = [len(tr.step([[1.0, 2.0]], dt=DT).ids) for _ in range(3)]
    assert seen == [0, 0, 1]
    alive = [len(tr.step(np.zeros((0, 2)), dt=DT).ids) for _ in range(5)]
    assert alive == [1, 1, 1, 1, 0]   # kept while it coasted at most 4 steps
    # a single false alarm never becomes a track
    tr = Tracker(p)
    out = [len(tr.step(z, dt=DT).ids) for z in ([[5.0, 5.0]], [], [], [])]
    assert out == [0, 0, 0, 0] and len(tr) == 0


@pytest.mark.parametrize("association, hijacked", [("joint", False), ("confirmed_first", True)])
def test_joint_association_leaves_a_new_persons_detection_to_its_new_track(association, hijacked):
    """A walks at 1 m/s; B appears, standing 0.75 m ahead; then A is unseen and B seen 0.45 m
    ahead of A's prediction: the cascade hands B's detection to A's confirmed track, joint
    assignment to B's nearer new track."""
    tr = Tracker(TrackerParams(association=association))
    for k in range(33):
        tr.step([[k * DT, 0.0]] + ([[k * DT + 0.75, 0.0]] if k == 32 else []), dt=DT)
    out = tr.step([[33 * DT + 0.45, 0.0]], dt=DT)
    a = out.ids == 0
    assert bool(out.matched[a][0]) is hijacked
    assert bool(np.isclose(out.xy[a][0, 0], 33 * DT, atol=0.03)) is not hijacked


@pytest.mark.parametrize("kw, key", [({"birth_hits": 0}, "birth_hits"),
                                     ({"death_after_s": 0.0}, "death_after_s"),
                                     ({"gate_chi2": -1.0}, "gate_chi2"),
                                     ({"measurement_sigma_m": 0.0}, "measurement_sigma_m"),
                                     ({"association": "greedy"}, "association")])
def test_bad_parameters_name_the_key(kw, key):
    with pytest.raises(InputError, match=key) as exc:
        TrackerParams(**kw)
    assert exc.value.argument == key


def test_bad_input_is_refused():
    with pytest.raises(InputError, match="dt"):
        Tracker().step([[0.0, 0.0]], dt=0.0)
    with pytest.raises(InputError, match="NaN"):
        Tracker().step([[np.nan, 0.0]], dt=DT)
    with pytest.raises(InputError, match="increase"):
        track_sequence([0, 1], [0.0, 0.0], [np.zeros((0, 2))] * 2)


def test_a_person_walking_behind_another_keeps_one_identity_and_is_reported_only_within_the_span():
    # The robot at the origin; A walks along y = 1.5, B overtakes it farther away along y = 3.0:
    # B is hidden behind A while their bearings are close (0.8 s here), A is seen throughout.
    p = TrackerParams()
    t = np.arange(0.0, 5.0, DT)
    a = np.column_stack((-3.0 + 1.2 * t, np.full(t.size, 1.5)))
    b = np.column_stack((-4.0 + 1.6 * t, np.full(t.size, 3.0)))
    behind = np.abs(np.arctan2(b[:, 1], b[:, 0]) - np.arctan2(a[:, 1], a[:, 0])) < 0.1
    assert 0.5 < behind.sum() * DT <= p.death_after_s      # hidden for longer than it is reported
    dets = [np.vstack([pa] + ([] if h else [pb])) for pa, pb, h in zip(a, b, behind)]
    tracks = track_sequence(np.arange(t.size), t, dets, p)
    assert tracks["track_id"].nunique() == 2                # no new track when B reappears
    nearest_b = tracks.assign(gap=np.hypot(tracks["x"] - b[tracks["frame"], 0],
                                           tracks["y"] - b[tracks["frame"], 1]))
    tb = nearest_b[nearest_b["gap"] < 0.5]
    tb = tb[tb["track_id"] == tb["track_id"].mode()[0]]
    hidden = tb[behind[tb["frame"]]]
    assert len(hidden) == behind.sum()                      # kept all through the occlusion ...
    coast_s = DT * (tb["frame"].to_numpy() - np.flatnonzero(behind)[0] + 1)
    in_span = behind[tb["frame"]] & (coast_s <= p.report_coast_s + 1e-9)
    np.testing.assert_array_equal(hidden["reported"], in_span[behind[tb["frame"]]])
    assert tb.loc[~behind[tb["frame"]], "reported"].all()   # ... reported again once seen


def test_a_coasting_duplicate_of_a_tracked_person_is_deleted():
    # two detections per frame of one walker (no birth separation: both become tracks); when
    # the second stops, its coasting track lies on the first and is deleted at once (merge_m),
    # where without the merge it is reported for report_coast_s.
    t = np.arange(0.0, 2.0, DT)
    walker = np.column_stack((1.0 * t, np.zeros(t.size)))
    dets = [np.vstack([w, w + [0.08, 0.0]]) if k < 16 else w[None] for k, w in enumerate(walker)]

    def reported_per_frame(merge_m):
        p = TrackerParams(birth_separation_m=0.0, merge_m=merge_m, birth_hits=3)
        tr = track_sequence(np.arange(t.size), t, dets, p)
        return tr[tr["reported"]].groupby("frame").size().reindex(range(t.size), fill_value=0)

    merged, kept = reported_per_frame(TrackerParams().merge_m), reported_per_frame(0.0)
    assert (merged.iloc[2:16] == 2).all() and (merged.iloc[16:] == 1).all()
    assert (kept.iloc[16:20] == 2).all()                    # the duplicate, reported while coasting


def test_update_positions_move_the_estimate_but_not_the_association():
    # two walkers 1 m apart; each is detected 0.2 m off its path, and the update is told the
    # true positions: the tracks follow the truth, and each keeps its own detection
    t = np.arange(0.0, 3.0, DT)
    a = np.column_stack((1.2 * t, 0.0 * t))
    b = np.column_stack((1.2 * t, 1.0 + 0.0 * t))
    dets = [np.vstack([p + [0.0, 0.2], q - [0.0, 0.2]]) for p, q in zip(a, b)]
    truth = [np.vstack([p, q]) for p, q in zip(a, b)]
    plain = track_sequence(np.arange(t.size), t, dets)
    told = track_sequence(np.arange(t.size), t, dets, update_xy=truth)
    np.testing.assert_array_equal(told["detection"], plain["detection"])
    late = told[told["t"] > 2.0]
    want = np.where(late["detection"].to_numpy() == 0, 0.0, 1.0)
    np.testing.assert_allclose(late["y"], want, atol=0.02)
    assert np.abs(plain[plain["t"] > 2.0]["y"].to_numpy() - want).min() > 0.15
    with pytest.raises(InputError, match="NaN"):
        Tracker().step([[0.0, 0.0]], dt=DT, update_xy=[[np.nan, 0.0]])
    with pytest.raises(InputError, match="one position per detection"):
        Tracker().step([[0.0, 0.0]], dt=DT, update_xy=np.zeros((2, 2)))


def test_labels_keep_a_track_from_a_neighbours_detection():
    # walker a is lost for 0.5 s while a newcomer b appears 0.3 m beside its predicted path:
    # unlabelled, a's coasting track takes b's detection; told whose detection it is, it coasts
    t = np.arange(0.0, 3.0, DT)
    a = np.column_stack((1.0 * t, 0.0 * t))
    hidden = (t >= 1.5) & (t < 2.0)
    dets, labels = [], []
    for k in range(t.size):
        z, lab = ([] if hidden[k] else [a[k]]), ([] if hidden[k] else [0])
        if t[k] >= 1.5:
            z, lab = z + [a[k] + [0.0, 0.3]], lab + [1]
        dets.append(np.reshape(z, (-1, 2)))
        labels.append(np.array(lab))
    at = int(np.flatnonzero(hidden)[0])
    plain = track_sequence(np.arange(t.size), t, dets)
    told = track_sequence(np.arange(t.size), t, dets, labels=labels)
    first = lambda tr: tr[tr["track_id"] == tr["track_id"].min()].set_index("frame")  # noqa: E731
    assert first(plain).loc[at, "detection"] == 0               # the hand-over
    assert not first(told).loc[hidden.nonzero()[0], "matched"].any()
    assert (first(told).loc[np.flatnonzero(t >= 2.0), "detection"] == 0).all()  # a's own again
    with pytest.raises(InputError, match="one person per detection"):
        Tracker().step([[0.0, 0.0]], dt=DT, labels=[0, 1])
    with pytest.raises(InputError, match="one flag per detection"):
        Tracker().step([[0.0, 0.0]], dt=DT, single=[True, False])
