import numpy as np
import pytest

from crowdkit.errors import InputError
from crowdkit.grid import Grid
from crowdkit.imputation.evaluation import occupancy_map, occupancy_mse
from crowdkit.metrics.density import local_density


def test_kde_of_one_agent_integrates_to_one():
    grid = Grid(-6.0, -6.0, 96, 96)
    pi = occupancy_map(grid=grid, agents_xy=[[0.3, -0.7]])
    assert pi.sum() * grid.cell_m ** 2 == pytest.approx(1.0, abs=1e-3)
    three = occupancy_map(grid=grid, agents_xy=[[0.3, -0.7], [1, 1], [-2, 0.5]])
    assert three.sum() * grid.cell_m ** 2 == pytest.approx(3.0, abs=3e-3)
    # the reference's 1D-style normaliser scales the same map by sqrt(2 pi) sigma
    ref = occupancy_map(grid=grid, agents_xy=[[0.3, -0.7]], normaliser="1d")
    assert np.allclose(ref, pi * np.sqrt(2 * np.pi) * 0.5)


def test_kde_values_at_cell_centres():
    grid = Grid(0.0, 0.0, 16, 8)
    pi = occupancy_map(grid=grid, agents_xy=[[0.0625, 0.0625]], sigma_m=0.5)
    assert pi[0, 0] == pytest.approx(1 / (2 * np.pi * 0.25))
    # cell (iy=0, ix=8) is 1 m away along x
    assert pi[0, 8] == pytest.approx(np.exp(-1 / 0.5) / (2 * np.pi * 0.25))
    assert np.all(occupancy_map(grid=grid, agents_xy=np.empty((0, 2))) == 0)


def test_mse():
    grid = Grid(-3.0, -3.0, 48, 48)
    truth = occupancy_map(grid=grid, agents_xy=[[0, 0], [1, 0.5]])
    assert occupancy_mse(truth=truth, predicted=truth) == 0.0
    assert occupancy_mse(truth=np.zeros((2, 2)), predicted=np.array([[1.0, 0], [0, 3]])) == 2.5
    with pytest.raises(InputError, match="shape"):
        occupancy_mse(truth=truth, predicted=truth[:3])


def test_local_density_hand_case():
    # agents 1 m apart, query 3 m above the first: both have d_nn = 1 m
    rho = local_density(at_xy=[0.0, 3.0], agents_xy=[[0.0, 0.0], [1.0, 0.0]])
    assert rho == pytest.approx((np.exp(-9 / 2) + np.exp(-10 / 2)) / (2 * np.pi))
    # the query point can be the nearest neighbour: agent at 0.5 m from it, others far
    rho2 = local_density(at_xy=[0.0, 0.0], agents_xy=[[0.5, 0.0], [10.0, 0.0], [12.0, 0.0]])
    expected = (np.exp(-0.5) / 0.25 + np.exp(-100 / 8) / 4 + np.exp(-144 / 8) / 4) / (2 * np.pi)
    assert rho2 == pytest.approx(expected)
    assert local_density(at_xy=[0, 0], agents_xy=np.empty((0, 2))) == 0.0
    assert local_density(at_xy=[[0, 3], [0, 0]], agents_xy=[[0, 0], [1, 0]]).shape == (2,)
