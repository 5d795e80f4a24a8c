"""KDE negative log-likelihood of the ground truth under K sampled futures (Trajectron++).

For pedestrian i and future step t, the K predicted positions x_t^{i,k} (m) define a Gaussian
kernel density estimate with Scott's bandwidth, as ``scipy.stats.gaussian_kde``: kernel
covariance H = K^(-2/(d+4)) * Sigma, d = 2, Sigma the sample covariance (ddof = 1). Then

    NLL_i = -(1/T) sum_t max(log p_KDE(x_t^i), -20)

and the reported value is the mean over pedestrians (Trajectron++ ``compute_kde_nll``: log-pdf
clipped below at -20, averaged over steps and agents). Lower is better; the unit is nats of a
density in m^-2, so values depend on the metre scale. One difference: where the K samples are
(numerically) degenerate, e.g. all identical for a standing agent, scipy raises LinAlgError and
Trajectron++ reports NaN; here a ridge of (1 mm)^2 is added to H when det(H) < (1 mm)^4, which
keeps such clouds finite (and, with the clip, bounded).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from crowdkit.errors import InputError
from crowdkit.metrics.displacement import _as_samples

LOG_PDF_LOWER_BOUND = -20.0
RIDGE_M = 1e-3


@dataclass(frozen=True)
class KdeNll:
    """Mean KDE-NLL over pedestrians (nats), per pedestrian and per scene."""

    value: float
    per_agent: np.ndarray
    per_scene: dict[str, float]


def kde_log_pdf(samples: np.ndarray, points: np.ndarray) -> np.ndarray:
    """log p_KDE(points) of 2-d Gaussian KDEs, batched: samples (K, ..., 2), points (..., 2)."""
    samples = np.asarray(samples, dtype=np.float64)
    k = samples.shape[0]
    if k < 2:
        raise InputError(f"a KDE needs at least 2 samples, got K={k}")
    mu = samples.mean(axis=0)
    d = samples - mu
    cov = np.einsum("k...i,k...j->...ij", d, d) / (k - 1)
    h = cov * k ** (-2.0 / 6.0)  # Scott's factor n^(-1/(d+4)), squared, d = 2
    det = h[..., 0, 0] * h[..., 1, 1] - h[..., 0, 1] * h[..., 1, 0]
    flat = det < RIDGE_M ** 4
    h = h + flat[..., None, None] * (RIDGE_M ** 2) * np.eye(2)
    det = h[..., 0, 0] * h[..., 1, 1] - h[..., 0, 1] * h[..., 1, 0]
    inv = np.stack([np.stack([h[..., 1, 1], -h[..., 0, 1]], -1),
                    np.stack([-h[..., 1, 0], h[..., 0, 0]], -1)], -2) / det[..., None, None]
    r = np.asarray(points, dtype=np.float64)[None] - samples  # (K, ..., 2)
    maha = np.einsum("k...i,...ij,k...j->k...", r, inv, r)
    m = (-0.5 * maha).max(axis=0)
    lse = m + np.log(np.exp(-0.5 * maha - m).sum(axis=0))
    return lse - np.log(k) - np.log(2.0 * np.pi) - 0.5 * np.log(det)


def kde_nll(pred: np.ndarray, truth: np.ndarray, *, scene: np.ndarray | None = None,
            lower_bound: float = LOG_PDF_LOWER_BOUND) -> KdeNll:
    """KDE-NLL of ``truth`` (N, T, 2) under the samples ``pred`` (K, N, T, 2), K >= 2."""
    pred, truth = _as_samples(pred, truth)
    logp = np.maximum(kde_log_pdf(pred, truth), lower_bound)  # (N, T)
    per_agent = -logp.mean(axis=-1)
    per_scene: dict[str, float] = {}
    if scene is not None:
        scene = np.asarray(scene)
        if scene.shape != (truth.shape[0],):
            raise InputError(f"scene must have shape ({truth.shape[0]},), got {scene.shape}")
        per_scene = {str(s): float(per_agent[scene == s].mean()) for s in np.unique(scene)}
    return KdeNll(value=float(per_agent.mean()), per_agent=per_agent, per_scene=per_scene)
