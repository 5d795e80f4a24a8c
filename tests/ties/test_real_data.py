"""Ties on the shipped recordings: what a crowd researcher expects to see (D4.3
2.2.5, 2.2.6.4.2)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from crowdkit.io import read_trajectories
from crowdkit.ties import TieParams, compute_ties, learn_histograms, wrap_angle

DATA = Path(__file__).resolve().parents[2] / "datasets"


def _heading(traj, frames, ids):
    m = traj.set_index(["frame", "agent_id"])
    th = np.arctan2(m["vy"], m["vx"])
    return th.reindex(list(zip(frames, ids))).to_numpy()


@pytest.fixture(scope="module")
def uni():
    traj = read_trajectories(DATA / "hermes/corridor_unidirectional/uo-050-180-180.txt",
                             format="hermes_txt")
    return traj, compute_ties(traj)


def test_unidirectional_corridor_is_mostly_strong_lines(uni):
    traj, ties = uni
    assert 1 / traj.attrs["dt_s"] == 16.0
    strong = ties[ties.tie == "strong"]
    # Everybody walks the same way at a steady distance: most ties are strong ...
    assert (ties.tie == "strong").mean() > 0.8
    # ... and they form lines: mostly in front of or behind the agent (|phi| < 45 or > 135 deg).
    assert (np.abs(np.cos(strong.phi_rad)) > np.cos(np.pi / 4)).mean() > 0.7
    # The lateral offset of a strong tie is bounded by the corridor width.
    width = traj.x.max() - traj.x.min()
    assert np.quantile(np.abs(strong.dy), 0.95) < width
    assert (ties.rho_m < 5.0).all()


def test_bidirectional_corridor_has_absent_counterflow_ties(uni):
    traj = read_trajectories(DATA / "hermes/corridor_bidirectional/bo-360-050-050.txt",
                             format="hermes_txt")
    ties = compute_ties(traj)
    absent = ties[ties.tie == "absent"]
    assert (ties.tie == "absent").mean() > 3 * (uni[1].tie == "absent").mean()
    # Absent ties are mostly between people walking in opposite directions.
    ti = _heading(traj, absent.frame, absent.i)
    tj = _heading(traj, absent.frame, absent.j)
    assert (np.abs(wrap_angle(ti - tj)) > np.pi / 2).mean() > 0.8


@pytest.mark.parametrize("rel", ["eth/seq_eth/obsmat.txt", "ucy/zara01/obsmat.txt"])
def test_eth_ucy_at_2_5_hz_strong_more_structured_than_absent(rel):
    traj = read_trajectories(DATA / rel, format="eth_obsmat")
    assert TieParams().lag_samples(1 / traj.attrs["dt_s"]) == 2  # 3 samples = 0.8 s
    h = learn_histograms(traj)
    assert h.n_strong > 500 and h.n_absent > 500
    # D4.3 Fig. 22: the strong-tie pattern has the lower entropy.
    assert h.entropy("strong") < h.entropy("absent") < 1.0
