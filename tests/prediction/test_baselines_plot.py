import numpy as np
import pytest
from matplotlib.figure import Figure

from crowdkit.errors import InputError
from crowdkit.prediction.baselines import constant_velocity, constant_velocity_samples, linear_fit
from crowdkit.prediction.plot import plot_predictions

OBS = np.array([[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 1.0]]])


def test_constant_velocity_hand_computed():
    np.testing.assert_allclose(constant_velocity(OBS, n_pred=2), [[[4.0, 2.0], [5.0, 3.0]]])
    # lag 2: ((3, 1) - (1, 0)) / 2 per step.
    np.testing.assert_allclose(constant_velocity(OBS, n_pred=1, lag=2), [[[4.0, 1.5]]])


def test_constant_velocity_samples_keep_speed_and_are_seeded():
    s = constant_velocity_samples(OBS, n_pred=3, k=50, seed=0)
    assert s.shape == (50, 1, 3, 2)
    step = np.linalg.norm(s[:, 0, 0] - OBS[0, -1], axis=-1)
    np.testing.assert_allclose(step, np.sqrt(2.0))
    np.testing.assert_array_equal(s, constant_velocity_samples(OBS, n_pred=3, k=50, seed=0))
    assert not np.array_equal(s, constant_velocity_samples(OBS, n_pred=3, k=50, seed=1))
    np.testing.assert_allclose(constant_velocity_samples(OBS, n_pred=3, k=2, sigma_deg=0.0)[1],
                               constant_velocity(OBS, n_pred=3))


def test_linear_fit_is_exact_on_a_line():
    obs = np.stack([np.arange(8.0) * 0.5, 2.0 - np.arange(8.0) * 0.25], axis=-1)[None]
    fut = linear_fit(obs, n_pred=3)
    np.testing.assert_allclose(fut[0], [[4.0, 0.0], [4.5, -0.25], [5.0, -0.5]], atol=1e-12)


def test_baselines_reject_bad_input():
    with pytest.raises(InputError):
        constant_velocity(OBS[:, :1])
    with pytest.raises(InputError):
        linear_fit(np.full((1, 4, 2), np.nan))


def test_plot_returns_agg_figure():
    truth = constant_velocity(OBS, n_pred=3) + 0.1
    samples = constant_velocity_samples(OBS, n_pred=3, k=128, seed=0)
    fig = plot_predictions(obs=OBS, truth=truth, samples=samples, cv=constant_velocity(OBS, n_pred=3), title="t")
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    assert len(ax.lines) == 3 and len(ax.collections) == 1
    assert len(ax.collections[0].get_offsets()) == 128 * 3
    fig.canvas.draw()
    with pytest.raises(InputError):
        plot_predictions(obs=OBS, truth=truth, samples=samples[0])
