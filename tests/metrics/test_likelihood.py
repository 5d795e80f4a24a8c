import numpy as np
import pytest
from scipy.stats import gaussian_kde

from crowdkit.errors import InputError
from crowdkit.metrics import kde_log_pdf, kde_nll


def test_log_pdf_matches_scipy_gaussian_kde():
    rng = np.random.default_rng(0)
    samples = rng.normal([1.0, -2.0], [0.3, 0.7], size=(20, 2))
    points = rng.normal([1.0, -2.0], 1.0, size=(5, 2))
    ours = np.array([kde_log_pdf(samples, p) for p in points])
    np.testing.assert_allclose(ours, gaussian_kde(samples.T).logpdf(points.T), rtol=1e-10)


def test_nll_is_trajectron_mean_over_steps_and_agents_with_clip():
    rng = np.random.default_rng(1)
    pred = rng.normal(0.0, 0.5, size=(20, 3, 4, 2))
    truth = rng.normal(0.0, 0.5, size=(3, 4, 2))
    truth[2, 1] = 50.0  # far outside: log-pdf clipped at -20
    expected = np.zeros((3, 4))
    for i in range(3):
        for t in range(4):
            expected[i, t] = max(gaussian_kde(pred[:, i, t].T).logpdf(truth[i, t])[0], -20.0)
    res = kde_nll(pred, truth, scene=np.array(["a", "a", "b"]))
    assert res.value == pytest.approx(-expected.mean(), rel=1e-9)
    np.testing.assert_allclose(res.per_agent, -expected.mean(axis=1), rtol=1e-9)
    assert res.per_scene["b"] == pytest.approx(-expected[2].mean(), rel=1e-9)
    assert expected[2, 1] == -20.0


def test_degenerate_samples_are_finite_and_reward_a_correct_point():
    pred = np.zeros((20, 1, 2, 2))  # a standing agent predicted standing: scipy would raise
    near = kde_nll(pred, np.full((1, 2, 2), 1e-4))
    far = kde_nll(pred, np.full((1, 2, 2), 1.0))
    assert np.isfinite(near.value) and near.value < 0 < far.value == pytest.approx(20.0)


def test_needs_two_samples():
    with pytest.raises(InputError):
        kde_nll(np.zeros((1, 2, 3, 2)), np.zeros((2, 3, 2)))
