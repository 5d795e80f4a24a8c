import numpy as np
import pytest

from crowdkit.errors import InputError
from crowdkit.grid import Grid
from crowdkit.imputation.territory import TerritoryParams, compute_territories


def _grid():
    return Grid(-4.0, -2.0, 64, 32)


@pytest.mark.parametrize("rule", ["knn", "kernel"])
def test_two_agents_walking_apart_split_the_plane(rule):
    grid = _grid()
    t = compute_territories(grid=grid, agents_xy=[[-1.0, 0.0], [1.0, 0.0]],
                            agents_v=[[-1.0, 0.0], [1.0, 0.0]], community=np.array([3, 7]),
                            params=TerritoryParams(rule=rule))
    X, _ = grid.centers()
    assert np.all(t.labels[X < -0.2] == 3) and np.all(t.labels[X > 0.2] == 7)
    assert np.allclose(t.velocity[X < -0.2], [-1.0, 0.0])
    assert np.allclose(t.velocity[X > 0.2], [1.0, 0.0])
    assert t.communities.tolist() == [3, 7]


def test_mahalanobis_prefers_the_cell_ahead_of_a_fast_walker():
    # x = (2, 0): Euclid puts it nearer B (1.2 m) than A (2 m); with A walking at 2 m/s along +x,
    # d_A = 4 / (0.2*2 + 0.1) = 8 and d_B = 1.44 / 0.1 = 14.4 (B stands: isotropic beta).
    grid = Grid(1.9375, -0.0625, 1, 1)   # one cell centred at (2, 0)
    t = compute_territories(grid=grid, agents_xy=[[0.0, 0.0], [2.0, 1.2]],
                            agents_v=[[2.0, 0.0], [0.0, 0.0]], community=np.array([0, 1]))
    assert t.labels[0, 0] == 0
    # the same agents walking across: d_A = 4 / 0.1 = 40 > 14.4
    t2 = compute_territories(grid=grid, agents_xy=[[0.0, 0.0], [2.0, 1.2]],
                             agents_v=[[0.0, 2.0], [0.0, 0.0]], community=np.array([0, 1]))
    assert t2.labels[0, 0] == 1


def test_knn_vote_with_k3_follows_the_majority():
    grid = Grid(-0.0625, -0.0625, 1, 1)   # one cell at the origin
    xy = [[0.3, 0.0], [0.0, 0.5], [0.0, -0.6], [3.0, 3.0]]
    v = np.zeros((4, 2))
    c = np.array([1, 2, 2, 1])
    assert compute_territories(grid=grid, agents_xy=xy, agents_v=v, community=c,
                               params=TerritoryParams(k=1)).labels[0, 0] == 1
    assert compute_territories(grid=grid, agents_xy=xy, agents_v=v, community=c,
                               params=TerritoryParams(k=3)).labels[0, 0] == 2


def test_community_velocity_is_the_mean_of_members_and_nan_counts_as_standing():
    grid = _grid()
    t = compute_territories(grid=grid, agents_xy=[[-1, 0], [-1, 1]],
                            agents_v=[[1.0, 0.0], [np.nan, np.nan]], community=np.array([0, 0]))
    assert np.allclose(t.community_velocity, [[0.5, 0.0]])
    assert np.allclose(t.velocity, [0.5, 0.0])


def test_bad_input_is_a_crowdkit_error():
    grid = _grid()
    with pytest.raises(InputError, match="community"):
        compute_territories(grid=grid, agents_xy=[[0, 0]], agents_v=[[0, 0]], community=[0, 1])
    with pytest.raises(InputError, match="at least one"):
        compute_territories(grid=grid, agents_xy=np.empty((0, 2)), agents_v=np.empty((0, 2)),
                            community=np.empty(0, int))
    with pytest.raises(InputError, match="non-finite"):
        compute_territories(grid=grid, agents_xy=[[np.nan, 0]], agents_v=[[0, 0]], community=[0])
    with pytest.raises(InputError):
        TerritoryParams(k=0)
