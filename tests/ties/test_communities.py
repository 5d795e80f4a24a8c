"""Communities = connected components of strong ties; community velocity = mean of members."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from crowdkit.errors import InputError
from crowdkit.ties import community_velocities, compute_ties, find_communities, strong_pairs
from tests.ties._synth import make_traj, walker


def test_hand_built_graph():
    ids = [50, 10, 20, 30, 40, 60]
    pairs = [(10, 20), (30, 20), (40, 50)]  # directed; 20-30 only one way: weak connectivity
    labels = find_communities(agent_ids=ids, strong_pairs=pairs)
    # numbered by first appearance in agent_ids: 50 -> 0, 10 -> 1, 60 alone -> 2
    assert labels.tolist() == [0, 1, 1, 1, 0, 2]
    assert labels.dtype == np.int64


def test_no_ties_each_agent_alone_and_empty():
    assert find_communities(agent_ids=[3, 1, 2],
                            strong_pairs=np.empty((0, 2))).tolist() == [0, 1, 2]
    assert find_communities(agent_ids=[], strong_pairs=[]).size == 0


def test_bad_pairs():
    with pytest.raises(InputError, match="not in agent_ids"):
        find_communities(agent_ids=[1, 2], strong_pairs=[(1, 9)])
    with pytest.raises(InputError, match="shape"):
        find_communities(agent_ids=[1, 2], strong_pairs=[(1, 2, 3)])
    with pytest.raises(InputError, match="duplicates"):
        find_communities(agent_ids=[1, 1], strong_pairs=[])


def test_community_velocities():
    labels = np.array([0, 0, 1, 1, 2])
    v = np.array([[1.0, 0.0], [0.0, 1.0], [2.0, 2.0], [np.nan, np.nan], [np.nan, 0.0]])
    vk = community_velocities(labels=labels, velocities=v)
    np.testing.assert_allclose(vk[:2], [[0.5, 0.5], [2.0, 2.0]])
    assert np.all(np.isnan(vk[2]))
    with pytest.raises(InputError, match="shape"):
        community_velocities(labels=labels, velocities=v[:3])


def test_communities_from_ties_two_groups():
    n = 30
    traj = make_traj({1: walker(n, x0=0, y0=0, vx=1, vy=0, rate_hz=16),
                      2: walker(n, x0=0, y0=0.8, vx=1, vy=0, rate_hz=16),
                      3: walker(n, x0=4, y0=-1, vx=-1, vy=0, rate_hz=16),
                      4: walker(n, x0=4, y0=-1.7, vx=-1, vy=0, rate_hz=16)})
    ties = compute_ties(traj)
    pairs = strong_pairs(ties, frame=20)
    assert {tuple(p) for p in pairs} == {(1, 2), (2, 1), (3, 4), (4, 3)}
    labels = find_communities(agent_ids=[1, 2, 3, 4], strong_pairs=pairs)
    assert labels.tolist() == [0, 0, 1, 1]
    at = traj[traj.frame == 20]
    vk = community_velocities(labels=labels, velocities=at[["vx", "vy"]].to_numpy())
    np.testing.assert_allclose(vk, [[1, 0], [-1, 0]], atol=1e-9)
    with pytest.raises(InputError, match="lacks columns"):
        strong_pairs(pd.DataFrame({"frame": [1]}), frame=1)


def test_strong_pairs_by_frame_matches_strong_pairs_of_each_frame(data_dir):
    from crowdkit.io import read_trajectories
    from crowdkit.ties import strong_pairs_by_frame

    traj = read_trajectories(data_dir / "hermes" / "corridor_bidirectional" / "bo-360-050-050.txt",
                             format="hermes_txt")
    traj = traj[traj["frame"] < traj["frame"].min() + 80]
    ties = compute_ties(traj)
    by_frame = strong_pairs_by_frame(ties)
    assert by_frame and all(p.shape[1] == 2 and p.dtype == np.int64 for p in by_frame.values())
    for f in ties["frame"].unique():
        want = strong_pairs(ties, frame=int(f))
        got = by_frame.get(int(f), np.empty((0, 2), np.int64))
        assert sorted(map(tuple, got)) == sorted(map(tuple, want))
    with pytest.raises(InputError) as err:
        strong_pairs_by_frame(pd.DataFrame({"frame": [0]}))
    assert err.value.argument == "ties"
