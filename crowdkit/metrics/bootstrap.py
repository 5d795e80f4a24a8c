"""Cluster bootstrap of means over robot-frames, resampling robots (Efron & Tibshirani 1993, 6).

The robot-frames of one robot are correlated (one walk through one crowd), so the unit of
resampling is the robot: a draw takes R robots with replacement and the mean of method m is
sum of its per-robot sums / sum of the robots' robot-frame counts, the estimator of the point
value (the mean over robot-frames). Methods are resampled together, so a ratio of two means
(a paired improvement) is computed per draw. Intervals are percentile intervals.
"""

from __future__ import annotations

import numpy as np

from crowdkit.errors import InputError

__all__ = ["cluster_bootstrap", "percentile_interval"]


def cluster_bootstrap(sums, counts, *, n_boot: int = 2000, seed: int = 0) -> np.ndarray:
    """(n_boot, M) bootstrap draws of the mean of each of M methods.

    ``sums`` (R, M): per robot, the sum of each method's values over its robot-frames;
    ``counts`` (R,): its number of robot-frames (> 0).
    """
    s = np.asarray(sums, dtype=float)
    c = np.asarray(counts, dtype=float)
    if s.ndim != 2 or c.shape != (s.shape[0],) or s.shape[0] == 0:
        raise InputError(f"sums must be (R, M) and counts (R,) with R >= 1, got {s.shape}, "
                         f"{c.shape}", argument="sums")
    if not (np.isfinite(s).all() and (c > 0).all()):
        raise InputError("sums must be finite and counts > 0", argument="counts")
    if isinstance(n_boot, bool) or not isinstance(n_boot, (int, np.integer)) or n_boot < 1:
        raise InputError(f"n_boot must be an integer >= 1, got {n_boot!r}", argument="n_boot")
    idx = np.random.default_rng(seed).integers(0, s.shape[0], size=(int(n_boot), s.shape[0]))
    return s[idx].sum(axis=1) / c[idx].sum(axis=1)[:, None]


def percentile_interval(draws, *, level: float = 0.95) -> tuple[float, float]:
    """The central ``level`` percentile interval of bootstrap draws (n_boot,)."""
    if not 0.0 < level < 1.0:
        raise InputError(f"level must be in (0, 1), got {level!r}", argument="level")
    lo, hi = np.quantile(np.asarray(draws, dtype=float), [(1 - level) / 2, (1 + level) / 2])
    return float(lo), float(hi)
