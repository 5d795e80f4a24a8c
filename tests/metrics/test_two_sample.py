import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from crowdkit.errors import InputError
from crowdkit.metrics import (
    OptimalTransportError,
    by_condition,
    emd,
    nn_two_sample_accuracy,
    pairwise_distances,
)


def _sets(rng, n, shift=0.0, t=12):
    return rng.normal(size=(n, t, 2)), rng.normal(size=(n, t, 2)) + shift


def test_pairwise_distance_is_mean_pointwise_euclidean():
    a = np.array([[[0.0, 0], [0, 0]]])
    b = np.array([[[3.0, 4], [0, 1]]])  # distances 5 and 1 -> mean 3; flat norm sqrt(26)
    assert pairwise_distances(a, b)[0, 0] == pytest.approx(3.0)
    assert pairwise_distances(a, b, metric="flat_euclidean")[0, 0] == pytest.approx(np.sqrt(26))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_emd_equals_linear_sum_assignment_on_equal_sizes(seed):
    rng = np.random.default_rng(seed)
    real, fake = _sets(rng, 15)
    cost = pairwise_distances(real, fake)
    r, c = linear_sum_assignment(cost)
    result = emd(real, fake)
    assert result.value == pytest.approx(cost[r, c].mean(), rel=1e-9)
    assert result.metric == "mean_euclidean_m"
    assert (result.n_real, result.n_fake) == (15, 15)


def test_emd_of_a_set_with_itself_is_zero_and_shift_is_exact():
    rng = np.random.default_rng(3)
    real, _ = _sets(rng, 30)
    assert emd(real, real).value == pytest.approx(0.0, abs=1e-12)
    # Translating every trajectory by (3, 4) m costs exactly 5 m per trajectory.
    assert emd(real, real + np.array([3.0, 4.0])).value == pytest.approx(5.0)


def test_emd_non_convergence_is_an_error():
    rng = np.random.default_rng(4)
    real, fake = _sets(rng, 60)
    with pytest.raises(OptimalTransportError, match="numItermax"):
        emd(real, fake, num_iter_max=2)


def test_nn_accuracy_same_distribution_is_near_half():
    # Under H0 the overall accuracy over 2n = 800 points has sd ~ 1/sqrt(4n) ~ 0.018 (plus a small
    # dependence between neighbours); 0.5 +- 0.08 is > 4 sd.
    rng = np.random.default_rng(5)
    real, fake = _sets(rng, 400)
    acc = nn_two_sample_accuracy(real, fake)
    assert abs(acc.overall - 0.5) < 0.08
    assert acc.overall == pytest.approx((acc.real + acc.fake) / 2)
    flat = nn_two_sample_accuracy(real, fake, metric="flat_euclidean")
    assert abs(flat.overall - 0.5) < 0.08 and flat.metric == "flat_euclidean_m"


def test_nn_accuracy_separated_sets_is_near_one_and_copies_near_zero():
    rng = np.random.default_rng(6)
    real, fake = _sets(rng, 100, shift=10.0)
    acc = nn_two_sample_accuracy(real, fake)
    assert acc.overall == 1.0 and acc.real == 1.0 and acc.fake == 1.0
    # Exact copies: every point's nearest other point is its copy of the other label.
    copy = nn_two_sample_accuracy(real, real.copy())
    assert copy.overall < 0.05


def test_kdtree_and_matrix_paths_agree_for_flat_metric():
    rng = np.random.default_rng(7)
    real, fake = _sets(rng, 50, shift=0.3)
    d = pairwise_distances(np.concatenate([real, fake]), np.concatenate([real, fake]),
                           metric="flat_euclidean")
    np.fill_diagonal(d, np.inf)
    nn = d.argmin(axis=1)
    expected = ((nn[:50] < 50).sum() + (nn[50:] >= 50).sum()) / 100
    assert nn_two_sample_accuracy(real, fake,
                                  metric="flat_euclidean").overall == pytest.approx(expected)


def test_by_condition_averages_per_condition():
    rng = np.random.default_rng(8)
    real, fake = _sets(rng, 40)
    cond = np.repeat([0, 1], 20)
    per, mean = by_condition(emd, real, fake + np.where(cond == 1, 5.0, 0.0)[:, None, None],
                             real_condition=cond, fake_condition=cond)
    assert set(per) == {0, 1}
    assert mean == pytest.approx((per[0].value + per[1].value) / 2)
    assert per[1].value > per[0].value + 3.0


def test_bad_inputs():
    with pytest.raises(InputError):
        emd(np.zeros((3, 12)), np.zeros((3, 12, 2)))
    with pytest.raises(InputError):
        emd(np.zeros((3, 12, 2)), np.zeros((3, 10, 2)))
    with pytest.raises(InputError):
        nn_two_sample_accuracy(np.zeros((3, 12, 2)), np.zeros((3, 12, 2)), metric="sqeuclidean")
