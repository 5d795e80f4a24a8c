"""Occupancy-map evaluation of imputation (D4.3 section 2.2.6.4.3).

- ``occupancy_map``: pi(x) = sum_a N(x; x_a, sigma^2 I), sigma = 0.5 m, at the cell centres. By
  default a proper 2D Gaussian density (normaliser 1 / (2 pi sigma^2)): on a grid that covers the
  agents with margin, pi sums to the number of agents times 1 / cell area.
  ``normaliser="1d"`` is the reference code's 1 / (sqrt(2 pi) sigma), which is not a unit-mass
  2D density. The kernel is separable, so the map is one (ny, n) x (n, nx) matrix product.
- ``occupancy_mse``: the mean over cells of (pi_true - pi_pred)^2.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from crowdkit.errors import InputError
from crowdkit.geometry import as_points
from crowdkit.grid import Grid

__all__ = ["occupancy_map", "occupancy_mse"]


def occupancy_map(*, grid: Grid, agents_xy, sigma_m: float = 0.5,
                  normaliser: Literal["2d", "1d"] = "2d") -> np.ndarray:
    """pi(x) at the cell centres, shape (ny, nx), from agent positions (n, 2) in metres."""
    if not sigma_m > 0:
        raise InputError(f"sigma_m must be > 0, got {sigma_m}")
    if normaliser not in ("2d", "1d"):
        raise InputError(f"normaliser must be '2d' or '1d', got {normaliser!r}")
    p = as_points(agents_xy, "agents_xy")
    xs = grid.x_min_m + (np.arange(grid.nx) + 0.5) * grid.cell_m
    ys = grid.y_min_m + (np.arange(grid.ny) + 0.5) * grid.cell_m
    gx = np.exp(-((xs[None, :] - p[:, 0, None]) ** 2) / (2 * sigma_m ** 2))   # (n, nx)
    gy = np.exp(-((ys[None, :] - p[:, 1, None]) ** 2) / (2 * sigma_m ** 2))   # (n, ny)
    norm = (1.0 / (2 * np.pi * sigma_m ** 2) if normaliser == "2d"
            else 1.0 / (np.sqrt(2 * np.pi) * sigma_m))
    return norm * (gy.T @ gx)


def occupancy_mse(*, truth: np.ndarray, predicted: np.ndarray) -> float:
    """Mean over cells of (pi_true - pi_pred)^2."""
    t, p = np.asarray(truth, dtype=float), np.asarray(predicted, dtype=float)
    if t.shape != p.shape or t.size == 0:
        raise InputError(f"truth and predicted must be non-empty maps of one shape, "
                         f"got {t.shape} and {p.shape}")
    return float(np.mean((t - p) ** 2))
