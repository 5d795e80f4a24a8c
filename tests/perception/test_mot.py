"""count_mot against motmetrics 1.4.0 (mot_counts of a MOTAccumulator): hand-made sequences
with every kind of event, seeded random ones with ties, and a perceived HERMES robot."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.optimize import linear_sum_assignment

from crowdkit import schema as S
from crowdkit.errors import InputError
from crowdkit.io import read_trajectories
from crowdkit.perception.chain import PerceptionParams, mot_sequences, perceive_robot
from crowdkit.perception.evaluation import mot_accumulator, mot_counts
from crowdkit.perception.mot import _scipy_lsap, count_mot

DATA = Path(__file__).resolve().parents[2] / "datasets"


def _reference(seq, match_m=0.5):
    return mot_counts(mot_accumulator(*seq, match_m=match_m))


def _same_as_motmetrics(seq, groups=None, match_m=0.5) -> dict[str, float]:
    """count_mot's counts, asserted equal to motmetrics' (per group: the group's frames alone)."""
    if groups is None:
        ours = count_mot(*seq, match_m=match_m)
    else:
        ours, per = count_mot(*seq, match_m=match_m, frame_groups=groups)
        groups = np.asarray(groups)
        assert sorted(per) == sorted(set(groups.tolist()))
        for g, counts in per.items():
            keep = np.flatnonzero(groups == g)
            assert counts == _reference([[x[k] for k in keep] for x in seq], match_m), g
    assert ours == _reference(seq, match_m)
    return ours


def _seq(frames):
    """Per frame {id: (x, y)} for ground truth and hypotheses -> the four per-frame lists."""
    out = ([], [], [], [])
    for gt, hyp in frames:
        for k, d in ((0, gt), (2, hyp)):
            out[k].append(np.array(list(d), np.int64))
            out[k + 1].append(np.array(list(d.values()), float).reshape(-1, 2))
    return out


def test_a_switch_a_fragmentation_and_a_gap_re_established():
    frames = [({1: (0, 0), 2: (5, 0)}, {10: (0.1, 0), 20: (5.1, 0)}) for _ in range(4)]
    frames += [({1: (0, 0), 2: (5, 0)}, {11: (0.1, 0), 20: (5.1, 0)})]   # 1: track 10 -> 11
    frames += [({1: (0, 0), 2: (5, 0)}, {11: (0.1, 0)})] * 2             # 2 missed twice
    frames += [({1: (0, 0), 2: (5, 0)}, {11: (0.1, 0), 20: (5.2, 0)})]   # 20 is back on 2
    c = _same_as_motmetrics(_seq(frames))
    assert (c["num_switches"], c["num_fragmentations"], c["num_misses"]) == (1, 1, 2)


def test_the_previous_partner_is_kept_over_a_closer_hypothesis():
    frames = [({1: (0, 0)}, {10: (0.1, 0)})]
    frames += [({1: (0, 0)}, {10: (0.45, 0), 11: (0.05, 0)})] * 3        # 11 is closer
    c = _same_as_motmetrics(_seq(frames))
    assert (c["num_switches"], c["num_false_positives"], c["num_matches"]) == (0, 3, 4)


def test_two_persons_last_paired_with_one_track_in_the_frame_order():
    # 10 follows person 1, then person 2; then both are near 10 and near 11
    frames = [({1: (0, 0), 2: (2, 0)}, {10: (0.1, 0)}), ({1: (0, 0), 2: (2, 0)}, {10: (1.9, 0)})]
    both = {10: (1.0, 0.3), 11: (1.0, -0.3)}
    after = ({1: (0, 0), 2: (2, 0)}, {11: (0.1, 0), 10: (1.9, 0)})   # 11 on 1, 10 on 2
    first_1 = _seq(frames + [({1: (0.8, 0), 2: (1.2, 0)}, both), after])
    first_2 = _seq(frames + [({2: (1.2, 0), 1: (0.8, 0)}, both), after])
    # the person listed first keeps 10, the other switches to 11; with 1 first, both switch back
    assert [_same_as_motmetrics(q)["num_switches"] for q in (first_1, first_2)] == [3, 1]


def test_ties_in_the_assignment_are_broken_as_motmetrics_does():
    # two identical tracks on one person (wide matrix), then only the second one stays
    wide = [({1: (0, 0)}, {10: (0.25, 0), 11: (0.25, 0)}), ({1: (0, 0)}, {11: (0.25, 0)})]
    # two persons equally far from one track (tall matrix), then each person with its own
    tall = [({1: (0, 0.25), 2: (0, -0.25)}, {10: (0, 0)}),
            ({1: (0, 0.25), 2: (0, -0.25)}, {11: (0, 0.35), 10: (0, -0.35)})]
    # a 2 x 2 square of equal costs both ways, then the persons swap the tracks
    square = [({1: (0, 0), 2: (0.5, 0)}, {10: (0.25, 0.25), 11: (0.25, -0.25)}),
              ({1: (0, 0), 2: (0.5, 0)}, {10: (0.25, -0.25), 11: (0.25, 0.25)})]
    switches = [_same_as_motmetrics(_seq(f))["num_switches"] for f in (wide, tall, square)]
    assert switches == [1, 1, 0]        # scipy gave the first column: track 10, person 1


def test_a_pair_at_exactly_match_m_counts():
    c = _same_as_motmetrics(_seq([({1: (0, 0)}, {10: (0.5, 0)}), ({1: (0, 0)}, {10: (0, 0.75)})]))
    assert (c["num_matches"], c["num_misses"], c["sum_distance_m"]) == (1, 1, 0.5)


def test_empty_frames_of_every_kind():
    frames = [({}, {}), ({1: (0, 0)}, {}), ({}, {10: (0, 0)}), ({1: (0, 0)}, {10: (0.1, 0)}),
              ({}, {}), ({1: (0, 0)}, {10: (0.2, 0)})]
    c = _same_as_motmetrics(_seq(frames), groups=[0, 1, 0, 1, 0, 2])
    assert (c["num_frames"], c["num_misses"], c["num_false_positives"]) == (6, 1, 1)
    nothing = count_mot([], [], [], [], match_m=0.5)
    assert nothing == _reference(([], [], [], [])) and nothing["num_frames"] == 0


def test_a_track_that_jumps_between_two_persons():
    far, near = {1: (0, 0), 2: (3, 0)}, [(0.1, 0), (3.1, 0)]
    frames = [(far, {10: near[k % 2], 11: near[1 - k % 2]}) for k in range(6)]
    c = _same_as_motmetrics(_seq(frames))
    assert c["num_switches"] == 10 and c["idtp"] == 6


def test_mostly_tracked_and_mostly_lost_at_their_boundaries():
    # object k is tracked in the first tracked[k] of its present[k] frames
    present = {1: 5, 2: 4, 3: 5, 4: 10, 5: 3}
    tracked = {1: 4, 2: 3, 3: 1, 4: 2, 5: 0}             # ratios 0.8, 0.75, 0.2, 0.2, 0
    frames = []
    for f in range(10):
        gt = {o: (3.0 * o, 0) for o in present if f < present[o]}
        frames.append((gt, {10 + o: (3.0 * o + 0.1, 0) for o in gt if f < tracked[o]}))
    c = _same_as_motmetrics(_seq(frames))
    assert (c["mostly_tracked"], c["mostly_lost"]) == (1, 1)


def _random_sequence(rng, n_frames):
    """Persons and tracks on a 0.25 m grid (exact ties, pairs at exactly 0.5 m) that come and go,
    tracks that drift off, swap and duplicate."""
    gt_ids, gt_xy, hyp_ids, hyp_xy = [], [], [], []
    pos = rng.integers(0, 6, (5, 2)) * 0.25
    for _ in range(n_frames):
        pos = pos + rng.integers(-1, 2, pos.shape) * 0.25
        g = rng.permutation(np.flatnonzero(rng.random(5) < 0.8))
        h = rng.permutation(8)[:rng.integers(0, 7)]
        hxy = np.where((h < 5)[:, None], pos[h % 5], rng.integers(0, 6, (h.size, 2)) * 0.25)
        hxy = hxy + rng.integers(-2, 3, hxy.shape) * 0.25
        gt_ids.append(g + 100)
        gt_xy.append(pos[g])
        hyp_ids.append(h)
        hyp_xy.append(hxy)
    return gt_ids, gt_xy, hyp_ids, hyp_xy


def test_seeded_random_sequences_with_groups():
    rng = np.random.default_rng(7)
    totals = np.zeros(3)
    for n in (1, 5, 40, 40):
        c = _same_as_motmetrics(_random_sequence(rng, n), groups=rng.integers(-1, 2, n))
        totals += (c["num_switches"], c["num_fragmentations"], c["mostly_lost"])
    assert (totals > 0).all()                  # the draws do exercise switches and fragments


@settings(max_examples=10, deadline=None, derandomize=True, database=None)
@given(seed=st.integers(0, 2**32 - 1), n_frames=st.integers(0, 30),
       match_m=st.sampled_from([0.25, 0.5, 1.0]))
def test_property_equal_to_motmetrics(seed, n_frames, match_m):
    rng = np.random.default_rng(seed)
    _same_as_motmetrics(_random_sequence(rng, n_frames), match_m=match_m,
                        groups=rng.integers(0, 2, n_frames))


def test_the_solver_breaks_ties_as_scipy():
    import motmetrics

    assert motmetrics.lap.default_solver == "scipy"      # the solver count_mot reproduces
    rng = np.random.default_rng(3)
    for _ in range(2000):
        n, m = rng.integers(1, 7, 2)
        cost = rng.integers(0, 3, (n, m)) * 0.25
        cost[rng.random((n, m)) < 0.3] = 2 * min(n, m) * 1.5 + 1       # expensive edges
        r, c = linear_sum_assignment(cost)
        ref = np.full(n, -1)
        ref[r] = c
        assert (_scipy_lsap(cost) == ref).all()


@pytest.fixture(scope="module")
def robot():
    """The longest-tracked pedestrian of bo-360-090-090 as the robot, its whole track (234
    frames at 16 Hz), perceived as the perception stage does by default."""
    traj = read_trajectories(DATA / "hermes" / "corridor_bidirectional" / "bo-360-090-090.txt",
                             format="hermes_txt")
    rid = int(traj[S.AGENT_ID].value_counts().idxmax())
    frames = np.sort(traj.loc[traj[S.AGENT_ID] == rid, S.FRAME].to_numpy())
    return perceive_robot(traj, robot_id=rid, frames=frames, sensor={"body": "legs"},
                          params=PerceptionParams(range_noise_m=0.02, dropout=0.01), seed=0)


@pytest.mark.parametrize("counting", ["in_range", "dontcare"])
def test_a_perceived_hermes_robot_per_density_bin(robot, counting):
    assert len(robot.frames) == 234
    bins = np.digitize(robot.frames["density"].to_numpy(), [0.0, 0.25, 0.5, 0.75, 1.0, 4.0]) - 1
    c = _same_as_motmetrics(mot_sequences(robot, counting=counting, match_m=0.5), groups=bins)
    assert c["num_switches"] > 3 and c["num_fragmentations"] > 3


@pytest.mark.parametrize("bad, argument", [
    (dict(match_m=0.0), "match_m"),
    (dict(gt_ids=[np.array([1, 1])], gt_xy=[np.zeros((2, 2))]), "gt_ids"),
    (dict(hyp_xy=[np.array([[np.nan, 0.0]])]), "hyp_xy"),
    (dict(hyp_ids=[np.array([0.5])]), "hyp_ids"),
    (dict(gt_xy=[np.zeros((2, 2))]), "gt_xy"),
    (dict(gt_ids=[]), "gt_xy"),
    (dict(frame_groups=[0, 1]), "frame_groups"),
])
def test_bad_input_names_the_argument(bad, argument):
    args = dict(gt_ids=[np.array([1])], gt_xy=[np.zeros((1, 2))], hyp_ids=[np.array([0])],
                hyp_xy=[np.zeros((1, 2))], match_m=0.5) | bad
    with pytest.raises(InputError, match=argument) as err:
        count_mot(**args)
    assert err.value.argument == argument
