"""Polar histograms p(delta|tau, H): binning, normalisation, lookup, storage, training split."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from crowdkit.errors import InputError
from crowdkit.ties import (
    RHO_EDGES_M,
    THETA_EDGES_RAD,
    TieHistograms,
    bin_areas,
    compute_ties,
    histogram_ties,
    learn_histograms,
    training_frames,
)
from tests.ties._synth import make_traj, walker


def _ties(rho, phi, tie, frame=None):
    n = len(rho)
    return pd.DataFrame({"frame": np.arange(n) if frame is None else frame,
                         "rho_m": np.asarray(rho, float), "phi_rad": np.asarray(phi, float),
                         "tie": pd.Categorical(tie, categories=["strong", "absent"])})


def test_grid_is_d43():
    assert RHO_EDGES_M.size == 21 and RHO_EDGES_M[-1] == 5.0
    np.testing.assert_allclose(np.diff(RHO_EDGES_M), 0.25)
    assert THETA_EDGES_RAD.size == 37
    np.testing.assert_allclose(np.rad2deg(THETA_EDGES_RAD[[0, -1]]), [-180, 180])
    a = bin_areas(rho_edges=RHO_EDGES_M, theta_edges=THETA_EDGES_RAD)
    assert a.shape == (20, 36)
    assert math.isclose(a.sum(), math.pi * 25)
    assert math.isclose(a[0, 0], 0.5 * math.radians(10) * 0.25 ** 2)


def test_binning_of_known_ties():
    h = histogram_ties(_ties([1.1, 1.1, 4.99, 0.0, 5.0, 7.0],
                             [math.pi / 2, math.pi, -math.pi, 0.0, 0.0, 0.0],
                             ["strong", "strong", "absent", "absent", "absent", "absent"]))
    s, a = h.strong_counts, h.absent_counts
    assert s[4, 27] == 1  # 1.1 m in [1.0, 1.25); +90 deg in [90, 100)
    assert s[4, 0] == 1  # +180 deg wraps to -180 deg: first angular bin
    assert a[19, 0] == 1 and a[0, 18] == 1  # 0 deg in [0, 10)
    assert s.sum() == 2 and a.sum() == 2  # rho = 5 m and 7 m are outside (padding)
    assert (h.n_strong, h.n_absent) == (2, 2)


def test_d43_pdf_uniform_is_one_and_mean_over_disk_is_one():
    a = bin_areas(rho_edges=RHO_EDGES_M, theta_edges=THETA_EDGES_RAD)
    h = TieHistograms(RHO_EDGES_M, THETA_EDGES_RAD, a * 1000, np.zeros_like(a))
    np.testing.assert_allclose(h.strong_pdf, 1.0, rtol=1e-12)
    rng = np.random.default_rng(0)
    h2 = TieHistograms(RHO_EDGES_M, THETA_EDGES_RAD, rng.integers(0, 9, a.shape), a)
    assert math.isclose((h2.strong_pdf * a).sum() / a.sum(), 1.0, rel_tol=1e-12)
    # density per m^2: one tie in bin (0, 0) -> p = A_disk / A_00
    one = np.zeros_like(a)
    one[0, 0] = 1
    h3 = TieHistograms(RHO_EDGES_M, THETA_EDGES_RAD, one, one)
    assert math.isclose(h3.absent_pdf[0, 0], a.sum() / a[0, 0])
    assert h3.absent_pdf[5, 5] == 0


def test_lookup_and_padding():
    c = np.zeros((20, 36))
    c[8, 9] = 5.0  # rho [2, 2.25), phi [-90, -80) deg: 2 m to the right
    h = TieHistograms(RHO_EDGES_M, THETA_EDGES_RAD, c, c)
    p = h.pdf("strong")
    ang = math.radians(-85)
    assert h.lookup("strong", 2.1 * math.cos(ang), 2.1 * math.sin(ang)) == p[8, 9]
    assert h.lookup("strong", 0.0, 2.1) == 0.0  # on the left: no tie seen there
    assert h.lookup("strong", 6.0, 0.0) == 1.0  # outside 0-5 m: padding p = 1
    gx, gy = np.meshgrid(np.linspace(-7, 7, 29), np.linspace(-7, 7, 31))
    grid = h.lookup("absent", gx, gy)
    assert grid.shape == (31, 29)
    assert np.all(grid[np.hypot(gx, gy) >= 5] == 1.0)
    # world frame: agent at (1, 1) heading +y; "2.1 m to its right" is world (3.1, 1)
    ang = math.radians(-85)
    wx = 1 + 2.1 * math.sin(-ang)
    wy = 1 + 2.1 * math.cos(ang)
    assert h.lookup_world("strong", agent_xy=(1, 1), heading_rad=math.pi / 2, x=wx, y=wy) == p[8, 9]
    assert h.lookup_world("strong", agent_xy=(1, 1), heading_rad=0.0, x=wx, y=wy) == 0.0
    with pytest.raises(InputError):
        h.lookup("weak", 1, 1)
    with pytest.raises(InputError):
        h.lookup("strong", np.zeros(3), np.zeros(4))


def test_empty_kind_is_uninformative():
    c = np.zeros((20, 36))
    c[3, 3] = 2
    h = TieHistograms(RHO_EDGES_M, THETA_EDGES_RAD, np.zeros((20, 36)), c)
    assert h.is_empty("strong") and not h.is_empty("absent")
    np.testing.assert_array_equal(h.strong_pdf, 1.0)
    np.testing.assert_array_equal(h.pdf("strong", "reference"), 1.0)
    assert h.lookup("strong", 1.0, 0.0) == 1.0
    assert math.isnan(h.entropy("strong"))
    assert h.entropy("absent") < 0  # a single bin of area < 1 m^2
    e = histogram_ties(_ties([], [], []))
    assert e.is_empty("strong") and e.is_empty("absent")


def test_reference_style():
    a = bin_areas(rho_edges=RHO_EDGES_M, theta_edges=THETA_EDGES_RAD)
    rng = np.random.default_rng(1)
    c = rng.poisson(a * 200)
    h = TieHistograms(RHO_EDGES_M, THETA_EDGES_RAD, c, c)
    p = h.pdf("strong", "reference")
    assert p.shape == (20, 36)
    assert p.min() >= 0 and p.max() <= 1.05
    # rho < 0.5 m is zeroed before smoothing: the innermost ring stays lowest.
    assert p[0].mean() < p[5].mean()
    with pytest.raises(InputError, match="style"):
        h.pdf("strong", "smooth")


def test_npz_round_trip_without_pickle(tmp_path):
    rng = np.random.default_rng(3)
    h = TieHistograms(RHO_EDGES_M, THETA_EDGES_RAD, rng.integers(0, 50, (20, 36)),
                      rng.integers(0, 50, (20, 36)))
    path = tmp_path / "ties.npz"
    h.to_npz(path, meta={"dataset": "hermes", "n_frames": 12})
    back = TieHistograms.from_npz(path)
    for k in ("rho_edges", "theta_edges", "strong_counts", "absent_counts"):
        np.testing.assert_array_equal(getattr(back, k), getattr(h, k))
    np.testing.assert_array_equal(back.strong_pdf, h.strong_pdf)
    assert TieHistograms.read_meta(path) == {"dataset": "hermes", "n_frames": 12}
    with np.load(path, allow_pickle=False) as z:
        assert all(z[k].dtype != object for k in z.files)
    np.savez(tmp_path / "bad.npz", rho_edges=RHO_EDGES_M)
    with pytest.raises(InputError, match="lacks keys"):
        TieHistograms.from_npz(tmp_path / "bad.npz")
    with pytest.raises(InputError, match="not found"):
        TieHistograms.from_npz(tmp_path / "missing.npz")
    (tmp_path / "junk.npz").write_bytes(b"not an npz")
    with pytest.raises(InputError, match="not a readable"):
        TieHistograms.from_npz(tmp_path / "junk.npz")
    np.save(tmp_path / "one.npy", np.zeros(3))
    with pytest.raises(InputError, match="single"):
        TieHistograms.from_npz(tmp_path / "one.npy")
    np.savez(tmp_path / "obj.npz", rho_edges=np.array([{}], dtype=object), theta_edges=RHO_EDGES_M,
             strong_counts=RHO_EDGES_M, absent_counts=RHO_EDGES_M)
    with pytest.raises(InputError, match="not a readable"):
        TieHistograms.from_npz(tmp_path / "obj.npz")


def test_histograms_are_read_only_and_validated():
    c = np.zeros((20, 36))
    h = TieHistograms(RHO_EDGES_M, THETA_EDGES_RAD, c, c)
    c[0, 0] = 1  # the histogram owns a copy
    assert h.strong_counts[0, 0] == 0
    with pytest.raises(ValueError):
        h.strong_counts[0, 0] = 3
    with pytest.raises(InputError, match="shape"):
        TieHistograms(RHO_EDGES_M, THETA_EDGES_RAD, np.zeros((20, 35)), c)
    with pytest.raises(InputError, match=">= 0"):
        TieHistograms(RHO_EDGES_M, THETA_EDGES_RAD, -np.ones((20, 36)), c)
    with pytest.raises(InputError, match="one turn"):
        TieHistograms(RHO_EDGES_M, THETA_EDGES_RAD[:-1], c[:, :-1], c[:, :-1])


def test_training_split_on_ties_table():
    assert (training_frames(np.arange(100, 110), train_fraction=0.7).tolist()
            == list(range(100, 107)))
    frame = np.arange(100)
    tie = np.where(frame < 70, "strong", "absent")
    h = learn_histograms(_ties(np.full(100, 1.0), np.zeros(100), tie, frame=frame))
    assert (h.n_strong, h.n_absent) == (70, 0)
    h = learn_histograms(_ties(np.full(100, 1.0), np.zeros(100), tie, frame=frame),
                         train_fraction=1.0)
    assert (h.n_strong, h.n_absent) == (70, 30)
    h = learn_histograms(_ties(np.full(100, 1.0), np.zeros(100), tie, frame=frame),
                         train_frames=np.arange(60, 80))
    assert (h.n_strong, h.n_absent) == (10, 10)
    with pytest.raises(InputError, match="train_fraction"):
        learn_histograms(_ties([1.0], [0.0], ["strong"]), train_fraction=0.0)


def test_learn_from_trajectories_uses_first_70_percent():
    n = 100
    traj = make_traj({1: walker(n, x0=0, y0=0, vx=1, vy=0, rate_hz=16),
                      2: walker(n, x0=0, y0=1, vx=1, vy=0, rate_hz=16)})
    h = learn_histograms(traj)
    # frames 0..69 are the training split; ties from sample 15 on: 2 x 55 strong ties.
    assert (h.n_strong, h.n_absent) == (110, 0)
    ref = histogram_ties(compute_ties(traj, frames=np.arange(70)))
    np.testing.assert_array_equal(h.strong_counts, ref.strong_counts)
    assert h.strong_counts[4, 27] == 55 and h.strong_counts[4, 9] == 55  # 1 m at +-90 deg
    # No strong tie in training: uninformative strong pdf, no crash.
    solo = make_traj({1: walker(n, x0=0, y0=0, vx=1, vy=0, rate_hz=16)})
    e = learn_histograms(solo)
    assert e.is_empty("strong") and e.is_empty("absent")
    np.testing.assert_array_equal(e.strong_pdf, 1.0)
