"""Non-learned baselines: constant velocity (deterministic and sampled) and a linear fit.

All take observed positions obs (N, n_obs, 2) in metres and return world positions.

- ``constant_velocity``: v = (p_0 - p_{-lag}) / lag per step (the last observed position p_0);
  ``lag=1`` (default) uses the last displacement (Schoeller et al.'s CVM), ``lag=2`` is the
  Social-Ways code's ``predict_cv`` ((p_{-1} - p_{-3}) / 2 in its indexing).
- ``constant_velocity_samples``: K draws of the same model with the heading rotated by
  theta ~ N(0, sigma^2), sigma = 25 deg by default (the CVM "OUR-S" variant), seeded.
- ``linear_fit``: least-squares straight line p(t) = a + b t over the whole observation,
  extrapolated from the fitted position at the last observed time.
"""

from __future__ import annotations

import numpy as np

from crowdkit.errors import InputError


def _check_obs(obs: np.ndarray, n_pred: int, min_obs: int) -> np.ndarray:
    obs = np.asarray(obs, dtype=np.float64)
    if obs.ndim != 3 or obs.shape[-1] != 2 or obs.shape[1] < min_obs:
        raise InputError(f"obs must have shape (N, n_obs>={min_obs}, 2), got {obs.shape}")
    if n_pred < 1:
        raise InputError(f"n_pred={n_pred} must be >= 1")
    if not np.isfinite(obs).all():
        raise InputError("obs contains NaN or inf")
    return obs


def constant_velocity(obs: np.ndarray, *, n_pred: int = 12, lag: int = 1) -> np.ndarray:
    """Deterministic constant-velocity extrapolation, (N, n_pred, 2)."""
    if lag < 1:
        raise InputError(f"lag={lag} must be >= 1")
    obs = _check_obs(obs, n_pred, lag + 1)
    step = (obs[:, -1] - obs[:, -1 - lag]) / lag
    return obs[:, -1, None] + step[:, None] * np.arange(1, n_pred + 1)[None, :, None]


def constant_velocity_samples(obs: np.ndarray, *, n_pred: int = 12, k: int = 20, sigma_deg: float = 25.0,
                              lag: int = 1, seed: int = 0) -> np.ndarray:
    """K constant-velocity samples with Gaussian heading noise, (K, N, n_pred, 2)."""
    if k < 1 or sigma_deg < 0:
        raise InputError(f"need k >= 1 and sigma_deg >= 0, got k={k}, sigma_deg={sigma_deg}")
    obs = _check_obs(obs, n_pred, lag + 1)
    step = (obs[:, -1] - obs[:, -1 - lag]) / lag  # (N, 2)
    theta = np.deg2rad(sigma_deg) * np.random.default_rng(seed).standard_normal((k, obs.shape[0]))
    cos, sin = np.cos(theta), np.sin(theta)
    rot = np.stack([cos * step[:, 0] - sin * step[:, 1], sin * step[:, 0] + cos * step[:, 1]], axis=-1)
    return obs[None, :, -1, None] + rot[:, :, None] * np.arange(1, n_pred + 1)[None, None, :, None]


def linear_fit(obs: np.ndarray, *, n_pred: int = 12) -> np.ndarray:
    """Least-squares line through the observed positions, extrapolated, (N, n_pred, 2)."""
    obs = _check_obs(obs, n_pred, 2)
    n_obs = obs.shape[1]
    t = np.arange(n_obs, dtype=np.float64) - (n_obs - 1)  # last observation at t = 0
    design = np.stack([np.ones(n_obs), t], axis=1)  # (n_obs, 2)
    coef, *_ = np.linalg.lstsq(design, obs.transpose(1, 0, 2).reshape(n_obs, -1), rcond=None)
    a, b = coef.reshape(2, obs.shape[0], 2)
    tf = np.arange(1, n_pred + 1, dtype=np.float64)
    return a[:, None] + b[:, None] * tf[None, :, None]
