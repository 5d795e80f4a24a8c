"""Normalised entropy of a polar tie histogram (D4.3 2.2.6.4.2, Figure 22)."""

from __future__ import annotations

import math

import numpy as np

from crowdkit.errors import InputError


def normalised_entropy(*, counts, rho_edges, theta_edges) -> float:
    """H-bar(p) = -sum_{r,theta} p^{r,theta} log(p^{r,theta} / A^{r,theta}) / H_max.

    p^{r,theta} = counts normalised to sum 1 over the bins (empty bins add 0, as p log p -> 0);
    A^{r,theta} = (theta_2 - theta_1)/2 * (r_2^2 - r_1^2) is the area of the annular sector in
    m^2; H_max = log(A^{R,2pi}) = log(pi R^2) is the entropy of the uniform density on the whole
    disk of radius R = rho_edges[-1] (5 m: log 78.5 = 4.36 nats). Natural logs; the ratio does
    not depend on the base.

    The numerator is the differential entropy (nats) of the piecewise-uniform density p/A, so a
    density uniform over the disk (p proportional to A) gives exactly 1 and more concentrated
    patterns give less. It is not bounded below by 0: log(p/A) = log p - log A, and every bin of
    the D4.3 grid has A < 1 m^2 (largest 0.21 m^2), so mass concentrated on less than 1 m^2
    gives a negative value; e.g. a single occupied bin gives log(A_k) / log(pi R^2) < 0.
    Returns NaN for an empty histogram (no ties). Needs R > 1/sqrt(pi) m so that H_max > 0.
    """
    n = np.asarray(counts, dtype=float)
    r = np.asarray(rho_edges, dtype=float)
    t = np.asarray(theta_edges, dtype=float)
    if r.ndim != 1 or t.ndim != 1 or n.shape != (r.size - 1, t.size - 1):
        raise InputError(f"counts shape {n.shape} does not match the edges "
                         f"({r.size - 1} rho x {t.size - 1} theta bins)")
    if not np.all(np.isfinite(n)) or np.any(n < 0):
        raise InputError("counts must be finite and >= 0")
    if np.any(np.diff(r) <= 0) or np.any(np.diff(t) <= 0) or r[0] < 0:
        raise InputError("rho_edges and theta_edges must be increasing (rho >= 0)")
    if not math.isclose(t[-1] - t[0], 2 * math.pi, abs_tol=1e-9):
        raise InputError("theta_edges must cover one full turn (2 pi rad)")
    area = 0.5 * np.outer(np.diff(r ** 2), np.diff(t))
    h_max = math.log(math.pi * r[-1] ** 2)
    if h_max <= 0:
        raise InputError(f"outer radius {r[-1]} m gives H_max = log(pi R^2) <= 0")
    total = n.sum()
    if not total > 0:
        return float("nan")
    p = n / total
    m = p > 0
    return float(-np.sum(p[m] * np.log(p[m] / area[m])) / h_max)
