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
    fig = plot_predictions(obs=OBS, truth=truth, samples=samples,
                           cv=constant_velocity(OBS, n_pred=3), title="t")
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    assert len(ax.lines) == 3 and len(ax.collections) == 1
    assert len(ax.collections[0].get_offsets()) == 128 * 3
    fig.canvas.draw()
    with pytest.raises(InputError):
        plot_predictions(obs=OBS, truth=truth, samples=samples[0])


def test_anchors_are_fitted_in_the_heading_frame_and_reproduce_a_turn():
    from crowdkit.prediction import fit_anchors

    # Training: agents at 1 m/step along random headings; half turn left
    # by a fixed offset, half right.
    rng = np.random.default_rng(0)
    n = 400
    theta = rng.uniform(0, 2 * np.pi, n)
    d = np.stack([np.cos(theta), np.sin(theta)], -1)
    left = np.stack([-d[:, 1], d[:, 0]], -1) * np.where(rng.random(n) < 0.5, 1.0, -1.0)[:, None]
    obs = d[:, None] * np.arange(-7, 1)[None, :, None]
    fut = (d[:, None] * np.arange(1, 13)[None, :, None]
           + 0.1 * left[:, None] * np.arange(1, 13)[None, :, None])
    anchors = fit_anchors(obs, fut, k=2, n_bins=1, seed=0)
    # A new heading: the two anchors are the left and right turns, rotated to that heading.
    test_obs = np.array([[[0.0, -7.0 + i] for i in range(8)]])  # walking +y, last at (0, 0)
    pred = anchors.predict(test_obs)  # (2, 1, 12, 2)
    x_end = np.sort(pred[:, 0, -1, 0])
    np.testing.assert_allclose(x_end, [-1.2, 1.2], atol=1e-6)
    np.testing.assert_allclose(pred[:, 0, -1, 1], [12.0, 12.0], atol=1e-6)


def test_anchors_reject_too_few_windows():
    from crowdkit.prediction import fit_anchors

    obs = np.zeros((5, 8, 2))  # 10 with the mirror images
    obs[:, :, 0] = np.arange(8)
    with pytest.raises(InputError, match="fewer than k"):
        fit_anchors(obs, np.zeros((5, 12, 2)), k=20, n_bins=1)


def test_turning_agent_is_the_walker_that_turns_most():
    from crowdkit.prediction import windows_from_arrays
    from crowdkit.prediction.plot import turning_agent

    t_obs, t_fut = np.arange(8.0)[:, None], np.arange(1.0, 13.0)[:, None]
    straight = (np.hstack([t_obs, 0 * t_obs]) * 0.5, np.hstack([t_fut + 7, 0 * t_fut]) * 0.5)
    turning = (straight[0], np.hstack([0 * t_fut + 3.5, t_fut * 0.5]))  # 90 deg to the left
    standing = (np.zeros((8, 2)), np.zeros((12, 2)) + [0.0, 0.01])  # would "turn" most, but stands
    obs, fut = (np.stack([a[i] for a in (straight, turning, standing)]) for i in (0, 1))
    assert turning_agent(windows_from_arrays(obs, fut, dt_s=0.4)) == 1
