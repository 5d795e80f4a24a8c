"""Non-learned baselines: constant velocity (deterministic and sampled) and a linear fit.

All take observed positions obs (N, n_obs, 2) in metres and return world positions.

- ``constant_velocity``: v = (p_0 - p_{-lag}) / lag per step (the last observed position p_0);
  ``lag=1`` (default) uses the last displacement (Schoeller et al.'s CVM), ``lag=2`` is the
  Social-Ways code's ``predict_cv`` ((p_{-1} - p_{-3}) / 2 in its indexing).
- ``constant_velocity_samples``: K draws of the same model with the heading rotated by
  theta ~ N(0, sigma^2), sigma = 25 deg by default (the CVM "OUR-S" variant), seeded.
- ``linear_fit``: least-squares straight line p(t) = a + b t over the whole observation,
  extrapolated from the fitted position at the last observed time.
- ``fit_anchors`` / ``ResidualAnchors`` (``anchors_k20``): a non-learned set of K residual
  futures. In each agent's heading frame (origin at p_0, +x along p_0 - p_{-1}) the future minus
  the constant-velocity one is a (n_pred x 2) residual; the training windows (and their mirror
  images y -> -y) are split into ``n_bins`` speed bins at the quantiles of |p_0 - p_{-1}|, and
  k-means (K centres, seeded) in each bin gives the anchors, ordered by cluster size (anchor 0 is
  the bin's most common future, so sample k has the same rank for every agent of a window). A
  test agent gets constant velocity plus the K anchors of its speed bin, turned back to the world.
  Fitted on the training split only, it measures how far a well-spread guess goes under best-of-K.
"""

from __future__ import annotations

from dataclasses import dataclass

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


def constant_velocity_samples(obs: np.ndarray, *, n_pred: int = 12, k: int = 20,
                              sigma_deg: float = 25.0, lag: int = 1, seed: int = 0) -> np.ndarray:
    """K constant-velocity samples with Gaussian heading noise, (K, N, n_pred, 2)."""
    if k < 1 or sigma_deg < 0:
        raise InputError(f"need k >= 1 and sigma_deg >= 0, got k={k}, sigma_deg={sigma_deg}")
    obs = _check_obs(obs, n_pred, lag + 1)
    step = (obs[:, -1] - obs[:, -1 - lag]) / lag  # (N, 2)
    theta = np.deg2rad(sigma_deg) * np.random.default_rng(seed).standard_normal((k, obs.shape[0]))
    cos, sin = np.cos(theta), np.sin(theta)
    rot = np.stack([cos * step[:, 0] - sin * step[:, 1], sin * step[:, 0] + cos * step[:, 1]], axis=
                   -1)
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


def heading_frame(obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(origin (N, 2), rot (N, 2, 2)) with local = (p - origin) @ rot: origin p_0, +x along
    p_0 - p_{-1} (identity for a standing agent)."""
    d = obs[:, -1] - obs[:, -2]
    theta = np.arctan2(d[:, 1], d[:, 0])
    cos, sin = np.cos(theta), np.sin(theta)
    return obs[:, -1], np.stack([np.stack([cos, -sin], -1), np.stack([sin, cos], -1)], -2)


def _residuals(obs: np.ndarray, fut: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    origin, rot = heading_frame(obs)
    local = (fut - origin[:, None]) @ rot
    speed = np.linalg.norm(obs[:, -1] - obs[:, -2], axis=-1)
    cv = speed[:, None, None] * np.stack([np.arange(1, fut.shape[1] + 1),
                                          np.zeros(fut.shape[1])], -1)
    return local - cv, speed


@dataclass(frozen=True, eq=False)
class ResidualAnchors:
    """K residual futures per speed bin: ``edges`` (n_bins - 1,) in m per step, ``anchors``
    (n_bins, K, n_pred, 2) in m (heading frame), ``counts`` (n_bins, K) the training windows
    (mirror images included) of each anchor's cluster."""

    edges: np.ndarray
    anchors: np.ndarray
    counts: np.ndarray

    def predict(self, obs: np.ndarray) -> np.ndarray:
        """(K, N, n_pred, 2) world positions: constant velocity plus each anchor of the bin."""
        n_pred = self.anchors.shape[2]
        obs = _check_obs(obs, n_pred, 2)
        origin, rot = heading_frame(obs)
        speed = np.linalg.norm(obs[:, -1] - obs[:, -2], axis=-1)
        cv = speed[:, None, None] * np.stack([np.arange(1, n_pred + 1), np.zeros(n_pred)], -1)
        local = cv[None] + np.swapaxes(self.anchors[np.searchsorted(self.edges, speed)], 0, 1)
        return local @ np.swapaxes(rot, -1, -2) + origin[None, :, None]


def fit_anchors(obs: np.ndarray, fut: np.ndarray, *, k: int = 20, n_bins: int = 6,
                seed: int = 0) -> ResidualAnchors:
    """The ``anchors_k20`` baseline (module docstring), fitted on training windows obs/fut."""
    from sklearn.cluster import KMeans

    obs = _check_obs(obs, 1, 2)
    fut = np.asarray(fut, dtype=np.float64)
    if fut.ndim != 3 or fut.shape[0] != obs.shape[0] or not np.isfinite(fut).all():
        raise InputError(f"fut must be finite with shape ({obs.shape[0]}, n_pred, 2), got "
                         f"{fut.shape}")
    if k < 1 or n_bins < 1:
        raise InputError(f"need k >= 1 and n_bins >= 1, got k={k}, n_bins={n_bins}")
    res, speed = _residuals(obs, fut)
    res = np.concatenate([res, res * np.array([1.0, -1.0])])  # and the mirror images
    speed = np.concatenate([speed, speed])
    edges = np.quantile(speed, np.arange(1, n_bins) / n_bins)
    which = np.searchsorted(edges, speed)
    anchors, counts = [], []
    for b in range(n_bins):
        x = res[which == b].reshape(int((which == b).sum()), -1)
        if len(x) < k:
            raise InputError(f"speed bin {b} has {len(x)} training windows, fewer than k={k}")
        km = KMeans(n_clusters=k, n_init=3, random_state=seed).fit(x)
        size = np.bincount(km.labels_, minlength=k)
        by_size = np.argsort(-size, kind="stable")
        anchors.append(km.cluster_centers_[by_size].reshape(k, *fut.shape[1:]))
        counts.append(size[by_size])
    return ResidualAnchors(edges=edges, anchors=np.stack(anchors), counts=np.stack(counts))
