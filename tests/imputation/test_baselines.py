import numpy as np
import pytest

from crowdkit.errors import InputError
from crowdkit.grid import Grid
from crowdkit.imputation.baselines import (
    PCF_RADII_M,
    PCFParams,
    annulus_area,
    impute_pcf,
    impute_vanilla_mot,
    learn_pcf_prior,
    pair_correlation,
)


def _k(u, s=0.25):
    return np.exp(-u ** 2 / s ** 2) / (np.sqrt(np.pi) * s)


def test_pcf_of_a_square_lattice():
    pts = np.array([[i, j] for i in range(3) for j in range(3)], float)   # 3 x 3, 1 m spacing
    # unordered pair distances of the 3x3 lattice, counted by hand
    pairs = {1.0: 12, np.sqrt(2): 8, 2.0: 6, np.sqrt(5): 8, np.sqrt(8): 2}
    assert sum(pairs.values()) == 36
    r = np.array([0.5, 1.0, 1.4, 2.0, 3.0])
    expected = (np.array([2 * sum(n * _k(d - x) for d, n in pairs.items()) for x in r])
                / annulus_area(r))
    assert np.allclose(pair_correlation(points=pts, radii_m=r), expected)
    g = pair_correlation(points=pts)
    assert PCF_RADII_M.size == 48 and PCF_RADII_M[0] == 0.2 and PCF_RADII_M[-1] == 4.9
    assert g[np.argmin(np.abs(PCF_RADII_M - 1.0))] > g[np.argmin(np.abs(PCF_RADII_M - 0.5))]
    assert annulus_area(np.array([0.2, 1.0])).tolist() == pytest.approx([np.pi * 0.49, 2 * np.pi])
    assert np.all(pair_correlation(points=[[0, 0]]) == 0)


def test_learned_target_is_the_mean_pcf_of_the_frames():
    rng = np.random.default_rng(0)
    frames = [rng.uniform(0, 8, size=(n, 2)) for n in (5, 12, 20, 1)]
    prior = learn_pcf_prior(frames=frames)
    exact = np.mean([pair_correlation(points=f) for f in frames], axis=0)
    assert np.allclose(prior.target, exact, rtol=1e-3, atol=1e-3 * exact.max())
    assert prior.counts.tolist() == [5, 12, 20, 1]
    with pytest.raises(InputError):
        learn_pcf_prior(frames=[])


def _scene():
    grid = Grid(-6.0, -3.0, 96, 48)
    X, Y = grid.centers()
    blind = (X > 1.0) | (np.hypot(X, Y) > 5)
    known = np.array([[0.0, 0.0], [0.8, 0.4], [-1.0, -1.0]])
    rng = np.random.default_rng(1)
    frames = [np.column_stack([rng.uniform(-6, 6, 30), rng.uniform(-3, 3, 30)]) for _ in range(20)]
    return grid, blind, known, learn_pcf_prior(frames=frames)


def test_pcf_synthesis_stays_in_blind_cells_and_under_the_target():
    grid, blind, known, prior = _scene()
    for seed in range(5):
        v = impute_pcf(grid=grid, blind=blind, known_xy=known, prior=prior, seed=seed)
        assert 0 < len(v) <= 30 - len(known)
        iy, ix, inside = grid.cell_of(v)
        assert inside.all() and blind[iy, ix].all()
        bound = np.maximum(prior.target, pair_correlation(points=known)) + 0.04
        assert np.all(pair_correlation(points=np.vstack([known, v])) <= bound + 1e-12)
    a = impute_pcf(grid=grid, blind=blind, known_xy=known, prior=prior, seed=3)
    b = impute_pcf(grid=grid, blind=blind, known_xy=known, prior=prior, seed=3)
    c = impute_pcf(grid=grid, blind=blind, known_xy=known, prior=prior, seed=4)
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_pcf_reference_options():
    grid, blind, known, prior = _scene()
    vis = 0
    for seed in range(5):
        v = impute_pcf(grid=grid, blind=blind, known_xy=known, prior=prior, seed=seed,
                       params=PCFParams(region="bbox"))
        iy, ix, _ = grid.cell_of(v)
        vis += int((~blind[iy, ix]).sum())
    assert vis > 0   # the whole box, visible cells included
    d = impute_pcf(grid=grid, blind=blind, known_xy=known, prior=prior, seed=0,
                   params=PCFParams(double_count_detections=True))
    assert np.array_equal(d[:3], known)
    nothing = impute_pcf(grid=grid, blind=np.zeros(grid.shape, bool), known_xy=known, prior=prior)
    assert nothing.shape == (0, 2)


def test_vanilla_mot_adds_nobody():
    assert impute_vanilla_mot(agents_xy=[[0, 0], [1, 1]]).shape == (0, 2)
