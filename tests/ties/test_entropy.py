"""Normalised entropy H-bar of D4.3 2.2.6.4.2 on hand-computed histograms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from crowdkit.errors import InputError
from crowdkit.ties import RHO_EDGES_M, THETA_EDGES_RAD, bin_areas, normalised_entropy

A = bin_areas(rho_edges=RHO_EDGES_M, theta_edges=THETA_EDGES_RAD)
H_MAX = math.log(math.pi * 25.0)


def _h(c, r=RHO_EDGES_M, t=THETA_EDGES_RAD):
    return normalised_entropy(counts=c, rho_edges=r, theta_edges=t)


def test_uniform_density_is_exactly_one():
    assert math.isclose(_h(A * 123.0), 1.0, rel_tol=1e-12)
    # Uniform *counts* per bin are not uniform in space (inner bins are small): below 1.
    assert _h(np.ones_like(A)) < 1.0


def test_single_bin_is_log_area_over_h_max_and_negative():
    for k in [(0, 0), (19, 35), (10, 3)]:
        c = np.zeros_like(A)
        c[k] = 7
        assert math.isclose(_h(c), math.log(A[k]) / H_MAX, rel_tol=1e-12)
        assert _h(c) < 0  # every D4.3 bin has A < 1 m^2
    # one 10-degree sector, uniform inside: log(A_disk / 36) / log(A_disk)
    sector = A * (np.arange(36) == 0)[None, :]
    assert math.isclose(_h(sector), 1 - math.log(36) / H_MAX, rel_tol=1e-12)


def test_half_disk_and_scale_invariance():
    half = A * (THETA_EDGES_RAD[:-1] >= 0)[None, :]
    assert math.isclose(_h(half), 1 - math.log(2) / H_MAX, rel_tol=1e-12)
    assert math.isclose(_h(half * 1e6), _h(half), rel_tol=1e-12)


def test_sign_follows_log_of_occupied_area():
    # 4 quadrant sectors; inner sector area (pi/2)/2 * r^2 = 1 m^2 at r = 2/sqrt(pi).
    r = np.array([0.0, 2 / math.sqrt(math.pi), 5.0])
    t = np.linspace(-math.pi, math.pi, 5)
    c = np.zeros((2, 4))
    c[0, 0] = 1
    assert abs(_h(c, r, t)) < 1e-12  # log 1 = 0
    c = np.zeros((2, 4))
    c[1, 0] = 1  # outer sector: area (pi/4)(25 - 4/pi) > 1 m^2 -> positive
    assert _h(c, r, t) > 0


def test_empty_and_bad_input():
    assert math.isnan(_h(np.zeros_like(A)))
    with pytest.raises(InputError, match="shape"):
        _h(np.ones((36, 20)))
    with pytest.raises(InputError, match=">= 0"):
        _h(-A)
    with pytest.raises(InputError, match="H_max"):
        _h(np.ones((1, 4)), np.array([0.0, 0.5]), np.linspace(-math.pi, math.pi, 5))
