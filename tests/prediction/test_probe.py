"""The history probes learn what the observation does tell (so "the probe gains nothing" on
ETH/UCY is a finding about the data, not a probe that cannot learn)."""

import numpy as np
import pytest

from crowdkit.errors import InputError
from crowdkit.metrics import ade_fde
from crowdkit.prediction import constant_velocity, fit_anchors, windows_from_arrays
from crowdkit.prediction.probe import ProbeParams, fit_probe


def turning_walkers(n: int, seed: int):
    """Agents on circular arcs (speed 0.8-1.6 m/s, turn rate -0.4..0.4 rad/s, random heading):
    the observation tells the turn, constant velocity ignores it."""
    rng = np.random.default_rng(seed)
    speed = rng.uniform(0.8, 1.6, n)
    omega = rng.uniform(-0.4, 0.4, n)
    heading = rng.uniform(-np.pi, np.pi, n)
    t = np.arange(20) * 0.4
    theta = heading[:, None] + omega[:, None] * t
    step = 0.4 * speed[:, None, None] * np.stack([np.cos(theta), np.sin(theta)], -1)
    pos = np.cumsum(step, axis=1) + rng.normal(0.0, 0.01, (n, 20, 2))
    return windows_from_arrays(pos[:, :8], pos[:, 8:], dt_s=0.4)


def test_the_mean_probe_learns_a_turn_that_constant_velocity_misses():
    train, val = turning_walkers(1500, 0), turning_walkers(400, 1)
    probe, history = fit_probe(train, val, None, ProbeParams(hidden=64, epochs=8, batch_size=64))
    cv = ade_fde(constant_velocity(val.obs)[None], val.fut).ade
    assert history[0] == pytest.approx(cv, rel=1e-5)  # untrained: constant velocity
    assert ade_fde(probe.predict(val.obs), val.fut).ade < 0.5 * cv


def test_the_anchor_probe_refines_the_anchors_where_the_history_tells():
    train, val = turning_walkers(1500, 0), turning_walkers(400, 1)
    anchors = fit_anchors(train.obs, train.fut, k=5, n_bins=2, seed=0)
    probe, history = fit_probe(train, val, anchors, ProbeParams(hidden=64, epochs=8, batch_size=64))
    base = ade_fde(anchors.predict(val.obs), val.fut).ade  # best of 5 per agent
    assert history[0] == pytest.approx(base, rel=1e-5)
    assert probe.predict(val.obs).shape == (5, len(val), 12, 2)
    assert ade_fde(probe.predict(val.obs), val.fut).ade < 0.7 * base


def test_probe_parameters_out_of_range_are_refused():
    with pytest.raises(InputError, match="epochs"):
        ProbeParams(epochs=0)
    with pytest.raises(InputError, match="lr"):
        ProbeParams(lr=0.0)
